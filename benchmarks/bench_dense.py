"""Dense frictional suspensions: explicit against implicit contacts on the floc_helix scene.

``run(outdir, quick)`` builds ``inputs/floc_helix.toml`` (nL^3 = 20, r_p = 75, helical,
mu_s = 20) and runs, on one rank from the same initial state,
- the explicit path at the scene's own step (2e-4 strain per step, second order),
- ``contacts implicit`` (first order) at 5x and 10x that step (1e-3, 2e-3),
each for a wall-time budget or until it stops.  Reported: strain reached and whether the
run stopped (and why), wall time per step and per unit strain, the implicit solver's
Krylov iterations, the LAMMPS timing sections (Pair, Modify, Comm), the pair cost per
neighbor pair against ``lj/cut`` at the same cutoff on the same configuration, and the
wall time of the full strain-1500 run extrapolated from the measured rate.
"""
from __future__ import annotations

import re
import tempfile
import time
from pathlib import Path

import numpy as np

import pyfiberlmp
from pyfiberlmp.datafile import write_data
from pyfiberlmp.scenes import load_scene

SCENE = Path(__file__).resolve().parents[1] / "inputs" / "floc_helix.toml"
SECTIONS = ("Pair", "Bond", "Neigh", "Comm", "Modify", "Output", "Other")


def _deck(folder: Path, dt: float, fix_extra: str) -> list[str]:
    """The scene's setup commands with its step replaced and keywords added to fix fiber/stokes."""
    build = load_scene(SCENE).build()
    write_data(folder / "floc.data", build.fibers, build.box, n_bond_types=len(build.joint_types))
    cmds = build.program.deck.setup_commands()
    out = []
    for c in cmds:
        if c.startswith("read_data"):
            c = c.replace(c.split()[1], str(folder / "floc.data"), 1)
        if c.startswith("timestep"):
            c = f"timestep {dt!r}"
        if c.startswith("fix dyn"):
            c += fix_extra
        out.append(c)
    return out


def _sections(log: Path) -> dict[str, float]:
    """Seconds per LAMMPS timing section of the last run in a log."""
    text = log.read_text()
    out = {}
    for name in SECTIONS:
        m = re.findall(rf"^{name}\s+\|\s+([0-9.eE+-]+)", text, flags=re.M)
        if m:
            out[name] = float(m[-1])
    return out


def _run(folder: Path, name: str, dt: float, fix_extra: str, budget: float, chunk: int) -> dict:
    """Runs chunks of `chunk` steps until `budget` seconds have passed or the run stops."""
    log = folder / f"{name}.log"
    lmp = pyfiberlmp.lammps_instance("-screen", "none", "-log", str(log))
    for c in _deck(folder, dt, fix_extra):
        lmp.command(c)
    implicit = "implicit" in fix_extra
    steps, iters, wall, cpu, stopped = 0, [], 0.0, 0.0, ""
    while wall < budget:
        # every chunk is set up ('pre yes'), as the driver's runs are: a first
        # 'pre no' run would leave fix deform without its rate
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            lmp.command(f"run {chunk} post no")
        except Exception as err:    # a blow-up is a result here, not a failure of the benchmark
            stopped = str(err).split("\n")[0][:200]
            wall += time.perf_counter() - t0
            cpu += time.process_time() - c0
            steps = int(lmp.extract_global("ntimestep"))
            break
        wall += time.perf_counter() - t0
        cpu += time.process_time() - c0
        steps += chunk
        if implicit:
            iters.append(lmp.extract_fix("dyn", 0, 0))
    # one short run with timing output, for the sections
    if not stopped:
        lmp.command(f"run {chunk}")
    sec = _sections(log)
    lmp.close()
    strain = steps * dt
    per_strain = wall / strain if strain > 0 else float("nan")
    return {"dt": dt, "steps": steps, "strain": strain, "wall_s": wall, "cpu_s": cpu, "stopped": stopped,
            "s_per_step": wall / max(steps, 1), "cpu_s_per_step": cpu / max(steps, 1), "s_per_strain": per_strain,
            "cpu_s_per_strain": cpu / strain if strain > 0 else float("nan"),
            "strain_1500_hours": per_strain * 1500.0 / 3600.0,
            "krylov_iterations_mean": float(np.mean(iters)) if iters else None,
            "sections_last_chunk": sec}


def atom_count(lmp) -> int:
    return int(lmp.extract_global("nlocal"))


def _pair_cost(folder: Path, dt: float) -> dict:
    """Pair cost per neighbor pair of fiber/contact (friction) and lj/cut at the same cutoff,
    on the scene's initial configuration, from the LAMMPS Pair section of 200 steps."""
    out = {}
    for name in ("fiber/contact", "lj/cut"):
        log = folder / f"pair_{name.replace('/', '_')}.log"
        lmp = pyfiberlmp.lammps_instance("-screen", "none", "-log", str(log))
        cmds = _deck(folder, dt, "")
        for c in cmds:
            if name == "lj/cut" and c.startswith("pair_style"):
                cut = 2 * 0.1 + 2 / 150 + 0.0067    # 2 l + 2 b + h_cut of the scene
                c = f"pair_style lj/cut {cut!r}"
            if name == "lj/cut" and c.startswith("pair_coeff"):
                c = "pair_coeff * * 1e-12 0.001"    # negligible forces: the dynamics stay the scene's
            lmp.command(c)
        lmp.command("run 200")
        sec = _sections(log)
        # neighbor pairs within the cutoff, each once
        lmp.command(f"compute np all coord/atom cutoff {2 * 0.1 + 2 / 150 + 0.0067!r}")
        lmp.command("run 0 post no")
        pairs = float(np.asarray(lmp.numpy.extract_compute("np", 1, 1))[:atom_count(lmp)].sum()) / 2
        lmp.close()
        out[name] = {"pair_s_per_step": sec["Pair"] / 200, "neighbor_pairs": pairs,
                     "ns_per_pair": sec["Pair"] / 200 / pairs * 1e9}
    out["ratio"] = out["fiber/contact"]["ns_per_pair"] / out["lj/cut"]["ns_per_pair"]
    return out


def run(outdir: Path, quick: bool = False) -> dict:
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    budget, chunk = (20.0, 100) if quick else (300.0, 500)
    dt0 = load_scene(SCENE).run.dt
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        results = {
            "explicit": _run(folder, "explicit", dt0, "", budget, chunk),
            "implicit_5x": _run(folder, "implicit5", 5 * dt0, " contacts implicit order 1", budget, chunk // 5),
            "implicit_10x": _run(folder, "implicit10", 10 * dt0, " contacts implicit order 1", budget, chunk // 5),
            "pair_cost": _pair_cost(folder, dt0),
        }
    lines = ["## Dense frictional suspension (floc_helix): explicit vs implicit contacts", "",
             f"`{SCENE.name}` built by the driver, one rank, from the same initial state; each run for "
             f"{budget:.0f} s of wall time or until it stops.  cpu: this process's CPU time (the wall time "
             "includes waiting for a shared machine).", "",
             "| path | dt (strain/step) | steps | strain | stopped | ms/step (wall) | ms/step (cpu) | s/strain (wall) "
             "| strain 1500 (h, wall, extrapolated) | Krylov its/step |", "|---|---|---|---|---|---|---|---|---|---|"]
    for k in ("explicit", "implicit_5x", "implicit_10x"):
        r = results[k]
        its = "-" if r["krylov_iterations_mean"] is None else f"{r['krylov_iterations_mean']:.1f}"
        lines.append(f"| {k} | {r['dt']:.1e} | {r['steps']} | {r['strain']:.2f} | {r['stopped'] or 'no'} | "
                     f"{1e3 * r['s_per_step']:.2f} | {1e3 * r['cpu_s_per_step']:.2f} | {r['s_per_strain']:.1f} | "
                     f"{r['strain_1500_hours']:.2f} | {its} |")
    lines += ["", "LAMMPS timing sections of the last chunk (s):", ""]
    for k in ("explicit", "implicit_5x", "implicit_10x"):
        lines.append(f"- {k}: " + ", ".join(f"{n} {v:.3g}" for n, v in results[k]["sections_last_chunk"].items()))
    pc = results["pair_cost"]
    lines += ["", f"Pair cost per neighbor pair (200 steps of the scene): fiber/contact "
              f"{pc['fiber/contact']['ns_per_pair']:.1f} ns (full list), lj/cut {pc['lj/cut']['ns_per_pair']:.1f} ns "
              f"(half list, same cutoff): {pc['ratio']:.1f}x."]
    return {"name": "dense", "results": results, "markdown": "\n".join(lines) + "\n", "figures": []}


if __name__ == "__main__":
    import json
    import sys
    out = run(Path(sys.argv[1] if len(sys.argv) > 1 else "bench_out"), quick="--quick" in sys.argv)
    print(out["markdown"])
    print(json.dumps(out["results"], indent=2, default=float))
