"""The shipped flocculation scenes run to their full length at the step they ship with.

    python benchmarks/run.py --only floc_full [--quick]

Each of ``inputs/floc_*.toml`` (implicit contacts, tol 1e-4, dt 2e-3: 750,000 steps to
strain 1500) runs as ``pyfiberlmp run`` on one rank into ``OUT/floc_full/NAME``, and
``floc_helix`` also on both cores of the machine (``--np 2``, ``OUT/floc_full/floc_helix-np2``); a folder
that already holds the finished run of the same scene (its ``summary.json``, and its
``scene.toml`` parsing to the same scene) is reported as it is, one cut off is continued
with ``--resume``, so the benchmark can be run across sittings.  From each run: wall time
(the run's own, ``summary.json``), steps per second, the implicit steps that fell back to
the stuck step (fix fiber/stokes' count in the log), whether it stopped, and the steady
eta_sp, N1 and clusters of its summary.  The report states the headline, ``floc_helix``
on the machine's two cores, against the target of 30 minutes, and where the time goes (docs/performance.md, "The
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
# (scene, ranks): the headline scene on one rank and on the machine's two cores
RUNS = (("floc_helix", 1), ("floc_helix", 2), ("floc_straight", 1), ("floc_frictionless", 1), ("floc_flexible", 1))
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


def run_scene(name: str, ranks: int, root: Path, quick: bool) -> dict:
    scene_file = INPUTS / f"{name}.toml"
    folder = root / (name if ranks == 1 else f"{name}-np{ranks}")
    cmd = [sys.executable, "-m", "pyfiberlmp", "run", str(scene_file), "--out", str(folder), "--np", str(ranks)]
    if quick:
        cmd += ["--strain", str(QUICK_STRAIN), "--overwrite"]
    elif not _finished(folder, scene_file) and folder.is_dir():
        cmd += ["--resume"]
    if quick or not _finished(folder, scene_file):
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            last = (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
            # the report names the folder as the benchmark's layout, not this machine's path
            return {"scene": name, "ranks": ranks, "error": last.replace(str(folder), f"OUT/{root.name}/{folder.name}")}
    s = json.loads((folder / "summary.json").read_text())
    return {"scene": name, "ranks": ranks, "steps": s["steps"], "dt": s["dt"], "strain": s["strain"],
            "wall_s": s["wall_seconds"], "steps_per_s": s["steps"] / s["wall_seconds"],
            "fallbacks": _fallbacks(folder / f"{name}.log"), "eta_sp": s["eta_sp"],
            "eta_sp_std": s["eta_sp_std"], "N1": s["N1"], "largest_cluster": s["largest_cluster"],
            "n_fibers": s["n_fibers"], "clusters": s["clusters"]}


def markdown(rows: list[dict], quick: bool) -> str:
    lines = [f"`pyfiberlmp run inputs/NAME.toml --np RANKS`{' to strain 2 (--quick)' if quick else ''}; "
             "wall time of the run itself; eta_sp and N1 (eta0 gammadot) steady, from half the run on, "
             "+/- the standard deviation of the samples; the largest contact cluster at the end.", "",
             "| scene | ranks | steps | dt | wall (min) | steps/s | fallback steps | eta_sp | N1 | largest cluster |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['scene']} | {r['ranks']} | stopped: {r['error']} | | | | | | | |")
            continue
        lines.append(f"| {r['scene']} | {r['ranks']} | {r['steps']} | {r['dt']:g} | {r['wall_s'] / 60:.1f} | {r['steps_per_s']:.0f} | "
                     f"{r['fallbacks']} | {r['eta_sp']:.3f} +/- {r['eta_sp_std']:.3f} | {r['N1']:.3g} | "
                     f"{r['largest_cluster']} of {r['n_fibers']} |")
    helix = {r["ranks"]: r for r in rows if r["scene"] == "floc_helix" and "error" not in r}
    if helix and not quick:
        best = helix[max(helix)]
        verdict = "met" if best["wall_s"] <= HEADLINE_S else f"missed by {best['wall_s'] / HEADLINE_S:.2f}x"
        ranks = ", ".join(f"{r['wall_s'] / 60:.1f} min on {k} rank{'s' if k > 1 else ''}" for k, r in sorted(helix.items()))
        speedup = (f" (2 ranks {helix[1]['wall_s'] / helix[2]['wall_s']:.2f}x faster than 1)"
                   if 1 in helix and 2 in helix else "")
        lines += ["", f"Headline: floc_helix to strain 1500 in {ranks}{speedup}, against 30 min on this 2-core "
                  f"machine: {verdict}. Where the time goes: docs/performance.md, \"The implicit step on one rank\" "
                  "(the Krylov iterations' fiber responses) and \"1 against 2 ranks\"."]
    return "\n".join(lines)


def run(outdir: Path, quick: bool = False) -> dict:
    root = Path(outdir) / ("floc_full_quick" if quick else "floc_full")
    root.mkdir(parents=True, exist_ok=True)
    rows = [run_scene(name, ranks, root, quick) for name, ranks in RUNS]
    return {"name": "floc_full", "results": rows, "markdown": markdown(rows, quick), "figures": []}
