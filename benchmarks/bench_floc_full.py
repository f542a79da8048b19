"""The shipped flocculation scenes run to their full length at the step they ship with.

    python benchmarks/run.py --only floc_full [--quick]

Each of ``inputs/floc_*.toml`` (implicit contacts, tol 1e-4, dt 2e-3: 750,000 steps to
strain 1500) runs as ``pyfiberlmp run`` on one rank into ``OUT/floc_full/NAME``; a folder
that already holds the finished run of the same scene (its ``summary.json``, and its
``scene.toml`` parsing to the same scene) is reported as it is, one cut off is continued
with ``--resume``, so the benchmark can be run across sittings.  From each run: wall time
(the run's own, ``summary.json``), steps per second, the implicit steps that fell back to
the stuck step (fix fiber/stokes' count in the log), whether it stopped, and the steady
eta_sp, N1 and clusters of its summary.  The report states the headline against the
target of 30 minutes for ``floc_helix`` and where the time goes (docs/performance.md, "The
implicit step on one rank").  ``--quick``: every scene to strain 2 (1000 steps), into
``OUT/floc_full_quick``.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

from pyfiberlmp.scenes import load_scene

INPUTS = Path(__file__).resolve().parents[1] / "inputs"
SCENES = ("floc_helix", "floc_straight", "floc_frictionless", "floc_flexible")
HEADLINE_S = 30 * 60.0        # the target: floc_helix to strain 1500 in under 30 minutes
QUICK_STRAIN = 2.0
FALLBACKS = re.compile(r"implicit contacts: (\d+) of (\d+) steps since the fix was defined fell back")


def _finished(folder: Path, scene_file: Path) -> bool:
    """The folder holds the finished run of the scene in ``scene_file``."""
    return ((folder / "summary.json").is_file() and (folder / "scene.toml").is_file()
            and load_scene(folder / "scene.toml") == load_scene(scene_file))


def _fallbacks(log: Path) -> int | None:
    """Fix fiber/stokes' count of fallback steps at the end of the run (its last line)."""
    counts = FALLBACKS.findall(log.read_text()) if log.is_file() else []
    return int(counts[-1][0]) if counts else None


def run_scene(name: str, root: Path, quick: bool) -> dict:
    scene_file = INPUTS / f"{name}.toml"
    folder = root / name
    cmd = [sys.executable, "-m", "pyfiberlmp", "run", str(scene_file), "--out", str(folder)]
    if quick:
        cmd += ["--strain", str(QUICK_STRAIN), "--overwrite"]
    elif not _finished(folder, scene_file) and folder.is_dir():
        cmd += ["--resume"]
    if quick or not _finished(folder, scene_file):
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            last = (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
            return {"scene": name, "error": last}
    s = json.loads((folder / "summary.json").read_text())
    return {"scene": name, "steps": s["steps"], "dt": s["dt"], "strain": s["strain"],
            "wall_s": s["wall_seconds"], "steps_per_s": s["steps"] / s["wall_seconds"],
            "fallbacks": _fallbacks(folder / f"{name}.log"), "eta_sp": s["eta_sp"],
            "eta_sp_std": s["eta_sp_std"], "N1": s["N1"], "largest_cluster": s["largest_cluster"],
            "n_fibers": s["n_fibers"], "clusters": s["clusters"]}


def markdown(rows: list[dict], quick: bool) -> str:
    lines = [f"`pyfiberlmp run inputs/NAME.toml` on one rank{' to strain 2 (--quick)' if quick else ''}; "
             "wall time of the run itself; eta_sp and N1 (eta0 gammadot) steady, from half the run on, "
             "+/- the standard deviation of the samples; the largest contact cluster at the end.", "",
             "| scene | steps | dt | wall (min) | steps/s | fallback steps | eta_sp | N1 | largest cluster |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['scene']} | stopped: {r['error']} | | | | | | | |")
            continue
        lines.append(f"| {r['scene']} | {r['steps']} | {r['dt']:g} | {r['wall_s'] / 60:.1f} | {r['steps_per_s']:.0f} | "
                     f"{r['fallbacks']} | {r['eta_sp']:.3f} +/- {r['eta_sp_std']:.3f} | {r['N1']:.3g} | "
                     f"{r['largest_cluster']} of {r['n_fibers']} |")
    helix = next((r for r in rows if r["scene"] == "floc_helix" and "error" not in r), None)
    if helix and not quick:
        verdict = ("met" if helix["wall_s"] <= HEADLINE_S else
                   f"missed by {helix['wall_s'] / HEADLINE_S:.2f}x")
        lines += ["", f"Headline: floc_helix to strain 1500 in {helix['wall_s'] / 60:.1f} min on one rank against "
                  f"30 min: {verdict}. Where the time goes: docs/performance.md, \"The implicit step on one rank\" "
                  "(the Krylov iterations' fiber responses)."]
    return "\n".join(lines)


def run(outdir: Path, quick: bool = False) -> dict:
    root = Path(outdir) / ("floc_full_quick" if quick else "floc_full")
    root.mkdir(parents=True, exist_ok=True)
    rows = [run_scene(name, root, quick) for name in SCENES]
    return {"name": "floc_full", "results": rows, "markdown": markdown(rows, quick), "figures": []}
