"""Dense frictional suspensions: explicit against implicit contacts on the floc_helix scene.

``run(outdir, quick)`` builds ``inputs/floc_helix.toml`` (800 segments, nL^3 = 20,
r_p = 75, helical, mu_s = 20) and runs every case as an ``lmp`` subprocess
(``mpirun -np P lmp``) on the scene's own setup commands, from the same initial state:

- throughput: the explicit path at the scene's step (2e-4 strain per step, second
  order, the reference); ``contacts implicit`` (first order) at 10x that step with
  tol 1e-4 and 1e-6; the tol 1e-4 case on 2 ranks (``processors 2 1 1``); and on one
  rank with the old fiber-length ghost shell (``comm_modify cutoff 1.05 L + 2 skin``).
  Each runs under ``timer timeout`` for a wall budget or until it stops; a blow-up (an
  ERROR in the log) is reported with its step and message.  From each log: strain
  reached, wall and CPU time per step (CPU = loop time x LAMMPS's "% CPU use"), the
  extrapolated time of the strain-1500 run, Krylov iterations per step, the timing
  sections and Nghost, and a ``perf record`` profile where perf is installed;
- work-precision: from a state after a stretch of explicit steps (``write_restart``),
  the implicit path at dt = 2e-3, 1e-3, 5e-4, 2e-4 and the explicit one at half and at its
  step, against the explicit one at a quarter of its step over the same strain window: RMS
  difference of the segment positions relative to the segment length, the cost of each, and
  fix fiber/stokes' statistics per step (Krylov iterations, Newton passes, links stuck beyond
  mu_s F_N, fallbacks); the same on the frictionless variant of the scene, which separates
  the friction's part (``python benchmarks/bench_dense.py OUT --work-precision`` runs this
  section alone);
- pair cost per neighbor pair of ``fiber/contact`` against ``lj/cut`` at the same
  cutoff on the same configuration;
- the scale-out model of ghosts and communication per rank (:func:`scale_model`,
  docs/performance.md), checked against the measured Nghost on 1 and 2 ranks and
  tabulated for 10^5 fibers on 64-1024 ranks;
- the dense state alone (``python benchmarks/bench_dense.py OUT --dense-state``,
  :func:`dense_state`): implicit contacts at 10x from the state at strain 5 (2500
  implicit steps, ``write_restart``) on 1 and 2 ranks, with the LAMMPS timing sections
  per step, on 2 ranks each rank's MPI calls counted and timed (``mpi_calls.c``
  preloaded: where the second rank's time goes) and, where valgrind is installed, the
  instructions per step on one rank (callgrind over the run loop): the cost figures that
  do not depend on the load of a shared machine, to compare builds.
"""
from __future__ import annotations

import itertools
import json
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pyfiberlmp  # noqa: F401  (LD_LIBRARY_PATH and plugin path for the lmp children)
from pyfiberlmp.datafile import write_data
from pyfiberlmp.deck import ghost_cutoff
from pyfiberlmp.scenes import load_scene

SCENE = Path(__file__).resolve().parents[1] / "inputs" / "floc_helix.toml"
# the same scene without friction: separates the friction's part of the work-precision
FRICTIONLESS = SCENE.with_name("floc_frictionless.toml")
SECTIONS = ("Pair", "Bond", "Neigh", "Comm", "Modify", "Output", "Other")
FULL_STRAIN = 1500.0
# the flocculation scenes' explicit step (docs/model.md 5.4); they ship implicit contacts at 10x
EXPLICIT_DT = 2e-4
BIN = Path(sys.executable).parent
# commands a restart file carries (atoms, box, styles, coefficients); fixes and comm settings it does not
IN_RESTART = ("units", "atom_style", "boundary", "newton", "bond_style", "read_data", "bond_coeff",
              "pair_style", "pair_coeff", "special_bonds")


# ---------------------------------------------------------------- decks and logs

def _scene_commands(folder: Path, path: Path = SCENE) -> tuple[list[str], object]:
    """The scene's setup commands on the explicit path at EXPLICIT_DT, reading its data file
    written into `folder`, and the scene; the implicit runs append their keywords to fix
    fiber/stokes (`_edit`)."""
    scene = load_scene(path, {"contacts": {"scheme": None, "tol": None}, "run": {"dt": EXPLICIT_DT}})
    build = scene.build()
    data = folder / f"{path.stem}.data"
    write_data(data, build.fibers, build.box, n_bond_types=len(build.joint_types))
    cmds = [c.replace(c.split()[1], str(data), 1) if c.startswith("read_data") else c
            for c in build.program.deck.setup_commands()]
    return cmds, scene


def _edit(cmds: list[str], dt: float, fix_extra: str = "", comm: str | None = None) -> list[str]:
    """`cmds` with the step replaced, keywords appended to fix fiber/stokes, and optionally the comm_modify line."""
    out = []
    for c in cmds:
        if c.startswith("timestep"):
            c = f"timestep {dt!r}"
        elif c.startswith("fix dyn"):
            c += fix_extra
        elif c.startswith("comm_modify") and comm is not None:
            c = comm
        out.append(c)
    return out


# fix fiber/stokes' per-step statistics of implicit contacts (f_dyn[1..6]) in the thermo output
STATS = ("krylov", "passes", "sliding", "stuck_beyond_mu_s", "held_beyond_mu_k", "fallback")


def _thermo(implicit: bool, every: int, running: bool = False) -> list[str]:
    """Thermo every `every` steps: step, elapsed wall time of the run and, with implicit
    contacts, fix fiber/stokes' STATS per step averaged over the interval (with `running`,
    over the run so far)."""
    cols = " ".join(f"f_dyn[{k + 1}]" for k in range(len(STATS)))
    cmds = [f"fix its all ave/time 1 {every} {every} {cols}{' ave running' if running else ''}"] if implicit else []
    shown = " ".join(f"f_its[{k + 1}]" for k in range(len(STATS))) if implicit else ""
    return cmds + [f"thermo_style custom step cpu {shown}".strip(), "thermo_modify flush yes", f"thermo {every}"]


def _parse_log(text: str) -> dict:
    """Thermo rows, the timing of the last run printed, Nghost and the first ERROR of a LAMMPS log."""
    blocks, rows = [], None
    for line in text.splitlines():
        if line.split()[:1] == ["Step"]:
            rows = []
            blocks.append(rows)
        elif line.startswith("Loop time"):
            rows = None
        elif rows is not None and line.strip():
            try:    # warnings may come between thermo rows
                rows.append([float(v) for v in line.split()])
            except ValueError:
                pass
    out: dict = {"thermo": blocks[-1] if blocks else [], "thermo_blocks": blocks, "sections": {}}
    runs = []    # per run that finished: its loop line and what follows it up to the next run's
    for part in re.split(r"^(?=Loop time of )", text, flags=re.M)[1:]:
        t, p, n = re.match(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", part).groups()
        r = {"loop_s": float(t), "procs": int(p), "loop_steps": int(n), "sections": {}}
        for name in SECTIONS:
            # the average over ranks: the second column ('Other' has only that one)
            m = re.search(rf"^{name}\s+\|\s*[0-9.eE+-]*\s*\|\s*([0-9.eE+-]+)", part, flags=re.M)
            if m:
                r["sections"][name] = float(m.group(1))
        cpu = re.search(r"^([0-9.]+)% CPU use", part, flags=re.M)
        if cpu:
            r["cpu_use"] = float(cpu.group(1)) / 100
        ghosts = re.search(r"^Nghost:\s+([0-9.eE+-]+) ave\s+([0-9.eE+-]+) max\s+([0-9.eE+-]+) min", part, flags=re.M)
        if ghosts:
            r["nghost_ave"], r["nghost_max"], r["nghost_min"] = (float(v) for v in ghosts.groups())
        runs.append(r)
    stepped = [r for r in runs if r["loop_steps"] > 0]
    if stepped:
        out.update(stepped[-1])
    if runs and "nghost_ave" in runs[0]:
        out["nghost_initial"] = runs[0]["nghost_ave"]
    out["timeout"] = "Wall time limit reached" in text
    err = re.search(r"^ERROR.*$", text, flags=re.M)
    out["error"] = err.group(0)[:300] if err else ""
    return out


def _lmp(folder: Path, name: str, cmds: list[str], ranks: int, wall_limit: float,
         profile: bool = False, mpi_calls: bool = False) -> tuple[dict, float]:
    """Runs the deck on `ranks` ranks; its parsed log and the CPU seconds of the child processes.
    With `profile` (and perf on the machine) the run is sampled by ``perf record`` at a low
    rate and the log's result gets the functions' shares of the samples, all ranks together.
    With `mpi_calls` (and mpicc) each rank's MPI calls are counted and timed
    (``benchmarks/mpi_calls.c``): the result's ``mpi_calls``, per rank {call: [count, s]}."""
    deck, log = folder / f"{name}.in", folder / f"{name}.log"
    deck.write_text("\n".join([f"processors {ranks} 1 1", *cmds]) + "\n")
    perf = folder / f"{name}.perf"
    sampler = ["perf", "record", "-q", "-F", "199", "-o", str(perf), "--"] if profile and shutil.which("perf") else []
    env = dict(os.environ)
    wrapper = _mpi_calls_wrapper(folder) if mpi_calls else None
    counts = folder / f"{name}.mpi"
    if wrapper:
        env.update(LD_PRELOAD=str(wrapper), PYFIBERLMP_MPI_CALLS=str(counts))
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run([*sampler, str(BIN / "mpirun"), "-np", str(ranks), str(BIN / "lmp"), "-in", str(deck),
                           "-log", str(log), "-screen", "none", "-nocite"], cwd=folder, timeout=wall_limit,
                          capture_output=True, text=True, env=env)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = _parse_log(log.read_text() if log.exists() else "")
    if proc.returncode != 0 and not out["error"]:
        out["error"] = f"exit code {proc.returncode}: " + (proc.stderr.strip().splitlines() or [""])[-1][:200]
    out["profile"] = _perf_report(perf) if sampler and perf.exists() else []
    if wrapper:
        out["mpi_calls"] = [{c: [int(n), float(t)] for c, n, t in (ln.split() for ln in f.read_text().splitlines())}
                            for f in sorted(folder.glob(f"{counts.name}.*"), key=lambda f: int(f.suffix[1:]))]
    return out, (c1.ru_utime + c1.ru_stime) - (c0.ru_utime + c0.ru_stime)


def _mpi_calls_wrapper(folder: Path) -> Path | None:
    """``benchmarks/mpi_calls.c`` built with this environment's mpicc into `folder` (None without one)."""
    lib = folder / "libmpi_calls.so"
    cc = BIN / "mpicc"
    if not lib.exists() and cc.exists():
        subprocess.run([str(cc), "-shared", "-fPIC", "-O2", "-o", str(lib), str(Path(__file__).with_name("mpi_calls.c"))],
                       capture_output=True, timeout=300)
    return lib if lib.exists() else None


def _perf_report(perf: Path, top: int = 10) -> list[tuple[str, float]]:
    """The `top` functions by self time in a perf.data file, with their percentages."""
    rep = subprocess.run(["perf", "report", "-i", str(perf), "--stdio", "--no-children", "--sort", "symbol"],
                         capture_output=True, text=True, timeout=600).stdout
    rows = re.findall(r"^\s+([0-9.]+)%\s+\[[.k]\]\s+(.+?)\s*(?:-\s+-\s*)?$", rep, flags=re.M)
    return [(sym[:70], float(pct)) for pct, sym in rows[:top]]


# ---------------------------------------------------------------- throughput

def _throughput(folder: Path, base: list[str], name: str, dt: float, fix_extra: str, budget: float,
                ranks: int = 1, comm: str | None = None) -> dict:
    """One run from the initial state for `budget` seconds of wall time or until it stops."""
    implicit = "implicit" in fix_extra
    every = 20 if implicit else 200
    nsteps = int(round(FULL_STRAIN / dt))
    # 'run 0' first: its statistics give the ghosts of the initial state even if the run stops
    cmds = _edit(base, dt, fix_extra, comm) + _thermo(implicit, every) + [f"timer timeout {budget!r}", "run 0",
                                                                          f"run {nsteps}"]
    log, child_cpu = _lmp(folder, name, cmds, ranks, budget + 600, profile=True)
    rows = log["thermo"]
    if "loop_steps" in log:
        steps, wall = log["loop_steps"], log["loop_s"]
        cpu = wall * log.get("cpu_use", float("nan"))
    else:    # stopped by an error: the last thermo row, and the children's CPU time (with setup)
        steps, wall = (int(rows[-1][0]), rows[-1][1]) if rows else (0, 0.0)
        cpu = child_cpu / ranks
    m = re.search(r"step (\d+)", log["error"])
    if log["error"] and m:
        steps = int(m.group(1))
    strain = steps * dt
    its = [r[2] for r in rows[1:] if len(r) > 2]
    passes = [r[3] for r in rows[1:] if len(r) > 3]
    stopped = log["error"] or ("wall budget" if log["timeout"] else "")
    per_strain = wall / strain if strain > 0 else float("nan")
    cpu_per_strain = cpu / strain if strain > 0 else float("nan")
    return {"dt": dt, "ranks": ranks, "fix_extra": fix_extra.strip(), "comm": comm, "steps": steps,
            "strain": strain, "stopped": stopped, "blew_up": bool(log["error"]), "wall_s": wall, "cpu_s_per_rank": cpu,
            "ms_per_step_wall": 1e3 * wall / steps if steps else float("nan"),
            "ms_per_step_cpu": 1e3 * cpu / steps if steps else float("nan"),
            "steps_per_s_wall": steps / wall if wall > 0 else float("nan"),
            "steps_per_s_cpu": steps / cpu if cpu > 0 else float("nan"),
            "s_per_strain_wall": per_strain, "s_per_strain_cpu": cpu_per_strain,
            "full_run_h_wall": per_strain * FULL_STRAIN / 3600, "full_run_h_cpu": cpu_per_strain * FULL_STRAIN / 3600,
            "krylov_per_step": float(np.mean(its)) if its else None,
            "passes_per_step": float(np.mean(passes)) if passes else None, "sections": log["sections"],
            "profile": log["profile"],
            "nghost": log.get("nghost_ave"), "nghost_max": log.get("nghost_max"), "nghost_min": log.get("nghost_min"),
            "nghost_initial": log.get("nghost_initial")}


# ---------------------------------------------------------------- work-precision

def _read_dump(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Positions sorted by id, and the box's edge vectors as the columns of H."""
    lines = path.read_text().splitlines()
    b = next(i for i, s in enumerate(lines) if s.startswith("ITEM: BOX BOUNDS"))
    (xlo, xhi, xy), (ylo, yhi, xz), (zlo, zhi, yz) = ([float(v) for v in lines[b + k].split()] for k in (1, 2, 3))
    lx = (xhi - max(0.0, xy, xz, xy + xz)) - (xlo - min(0.0, xy, xz, xy + xz))
    ly = (yhi - max(0.0, yz)) - (ylo - min(0.0, yz))
    h = np.array([[lx, xy, xz], [0.0, ly, yz], [0.0, 0.0, zhi - zlo]])
    start = next(i for i, s in enumerate(lines) if s.startswith("ITEM: ATOMS")) + 1
    a = np.array([[float(v) for v in s.split()] for s in lines[start:] if s.strip()])
    return a[np.argsort(a[:, 0]), 1:4], h


def _rms_difference(a: Path, b: Path, seg_length: float) -> float:
    """RMS over segments of the minimum-image distance between two dumps, over the segment length."""
    xa, h = _read_dump(a)
    xb, _ = _read_dump(b)
    frac = np.linalg.solve(h, (xa - xb).T)
    d = h @ (frac - np.round(frac))
    return float(np.sqrt(np.mean(np.sum(d * d, axis=0)))) / seg_length


def _work_precision(folder: Path, base: list[str], dt0: float, prep_steps: int, window: float,
                    seg_length: float, tag: str = "wp") -> dict:
    """From the state after `prep_steps` explicit steps, each path over `window` of strain."""
    restart = folder / f"{tag}.restart"
    prep, _ = _lmp(folder, f"{tag}_prep", _edit(base, dt0) + _thermo(False, 200) + [f"run {prep_steps}",
                                                                                f"write_restart {restart}"], 1, 3600)
    if prep["error"]:
        return {"error": f"preparation run stopped: {prep['error']}"}
    again = [f"read_restart {restart}"] + [c for c in base if not c.startswith(IN_RESTART)]
    # the reference is the explicit path at a quarter of its step (the row at half its step is the
    # reference's own error); the explicit path at its own step sits at its stability edge and is
    # no reference. Explicit first order at its step separates the first-order error from that of
    # implicit contacts
    cases = [("explicit", dt0 / 4, ""), ("explicit", dt0 / 2, ""), ("explicit", dt0, ""),
             ("explicit order 1", dt0, " order 1"),
             ("implicit tol 1e-4", 10 * dt0, " contacts implicit tol 1e-4 order 1"),
             ("implicit tol 1e-6", 10 * dt0, " contacts implicit tol 1e-6 order 1"),
             ("implicit tol 1e-6", 5 * dt0, " contacts implicit tol 1e-6 order 1"),
             ("implicit tol 1e-6", 2.5 * dt0, " contacts implicit tol 1e-6 order 1"),
             ("implicit tol 1e-6", dt0, " contacts implicit tol 1e-6 order 1")]
    out = []
    for k, (label, dt, extra) in enumerate(cases):
        n = int(round(window / dt))
        dump = folder / f"{tag}{k}.dump"
        cmds = _edit(again, dt, extra) + _thermo("implicit" in extra, max(n // 10, 1), running=True) + [
            f"run {n}", f"write_dump all custom {dump} id x y z modify sort id format float %.17g"]
        log, _ = _lmp(folder, f"{tag}{k}", cmds, 1, 3600)
        last = log["thermo"][-1] if log["thermo"] else []
        row = {"path": label, "dt": dt, "steps": n, "error": log["error"], "wall_s": log.get("loop_s"),
               "cpu_s": log.get("loop_s", float("nan")) * log.get("cpu_use", float("nan")),
               # over the window (running averages)
               **{f"{k}_per_step": (last[2 + j] if len(last) > 2 + j else None) for j, k in enumerate(STATS)}}
        if not log["error"]:
            row["rms_over_segment"] = 0.0 if k == 0 else _rms_difference(dump, folder / f"{tag}0.dump", seg_length)
        out.append(row)
    return {"prep_steps": prep_steps, "start_strain": prep_steps * dt0, "window": window, "cases": out}


# ---------------------------------------------------------------- pair cost

def _pair_cost(folder: Path, base: list[str], dt: float, cut: float, nsteps: int, repeats: int = 3) -> dict:
    """Pair cost per neighbor pair of fiber/contact (with friction) and lj/cut at the same
    cutoff on the scene's initial configuration: the Pair section of `nsteps` explicit
    steps over the pairs within the cutoff (compute coord/atom, each pair once), the
    least of `repeats` runs of each, the two styles alternating so that both see the same
    load.  CPU time is the section's wall time times its own % CPU (``timer full``)."""
    decks = {}
    for name in ("fiber/contact", "lj/cut"):
        cmds = []
        for c in _edit(base, dt):
            if name == "lj/cut" and c.startswith("pair_style"):
                c = f"pair_style lj/cut {cut!r}"
            if name == "lj/cut" and c.startswith("pair_coeff"):
                c = "pair_coeff * * 1e-12 0.001"    # negligible forces: the dynamics stay the scene's
            cmds.append(c)
        decks[name] = cmds + ["timer full", "thermo 100", f"run {nsteps}", f"compute np all coord/atom cutoff {cut!r}",
                              "compute nps all reduce sum c_np", "thermo_style custom step c_nps",
                              "thermo_modify norm no", "run 0 post no"]
    out: dict = {}
    for rep in range(repeats):    # the least of a few: load spikes only ever add time
        for name, cmds in decks.items():
            tag = f"pair_{name.replace('/', '_')}_{rep}"
            log, _ = _lmp(folder, tag, cmds, 1, 3600)
            if log["error"] or "Pair" not in log["sections"]:
                return {"error": f"{name}: {log['error'] or 'no timing in the log'}"}
            pairs = log["thermo"][-1][1] / 2
            pair_s = log["sections"]["Pair"] / nsteps
            share = re.search(r"^Pair\s+\|(?:[^|]*\|){4}\s*([0-9.]+)\s*\|", (folder / f"{tag}.log").read_text(), re.M)
            if not share:
                return {"error": f"{name}: no %CPU of the Pair section in the log (timer full)"}
            row = {"pair_s_per_step": pair_s, "neighbor_pairs": pairs, "ns_per_pair": pair_s / pairs * 1e9,
                   "ns_per_pair_cpu": pair_s * float(share.group(1)) / 100 / pairs * 1e9}
            if name not in out or row["ns_per_pair_cpu"] < out[name]["ns_per_pair_cpu"]:
                out[name] = row
    out["ratio"] = out["fiber/contact"]["ns_per_pair"] / out["lj/cut"]["ns_per_pair"]
    out["ratio_cpu"] = out["fiber/contact"]["ns_per_pair_cpu"] / out["lj/cut"]["ns_per_pair_cpu"]
    return out


# ---------------------------------------------------------------- scale-out: 1 against 2 ranks

# the fix's own statistics of the fiber gather, printed after each run on several ranks
GATHER_LINE = re.compile(r"fiber gather per step and rank: ([0-9.eE+-]+) messages, ([0-9.eE+-]+) bytes, "
                         r"([0-9.eE+-]+) segments")


def _scale_out_case(folder: Path, base: list[str], name: str, dt: float, extra: str, ranks: int, steps: int) -> dict:
    """`steps` steps from the initial state on `ranks` ranks: wall and CPU per step, ghosts, gather traffic."""
    implicit = "implicit" in extra
    cmds = _edit(base, dt, extra) + _thermo(implicit, max(steps // 10, 1)) + ["run 0", f"run {steps}"]
    log, child_cpu = _lmp(folder, name, cmds, ranks, 3600)
    text = (folder / f"{name}.log").read_text() if (folder / f"{name}.log").exists() else ""
    gathers = GATHER_LINE.findall(text)
    its = [r[2] for r in log["thermo"][1:] if len(r) > 2]
    wall = log.get("loop_s", float("nan"))
    cpu = wall * log.get("cpu_use", float("nan"))
    return {"ranks": ranks, "dt": dt, "steps": steps, "error": log["error"],
            "ms_per_step_wall": 1e3 * wall / steps, "ms_per_step_cpu": 1e3 * cpu / steps,
            "child_cpu_s": child_cpu, "krylov_per_step": float(np.mean(its)) if its else None,
            "nghost": log.get("nghost_ave"), "nghost_min": log.get("nghost_min"), "nghost_max": log.get("nghost_max"),
            "sections": log["sections"],
            "gather_messages": float(gathers[-1][0]) if gathers else 0.0,
            "gather_bytes": float(gathers[-1][1]) if gathers else 0.0,
            "gathered_segments": float(gathers[-1][2]) if gathers else 0.0}


def scale_out(folder: Path, base: list[str], dt0: float, quick: bool = False) -> dict:
    """The explicit path at the scene's step and implicit contacts at 10x (tol 1e-4, order 1),
    each on 1 and then 2 ranks back to back, for a fixed number of steps; the speedups by
    wall time and by CPU time per rank."""
    n_exp, n_imp = (300, 60) if quick else (2000, 300)
    out = {}
    for path, dt, extra, n in (("explicit", dt0, "", n_exp),
                               ("implicit", 10 * dt0, " contacts implicit tol 1e-4 order 1", n_imp)):
        one, two = (_scale_out_case(folder, base, f"scale_{path}_{p}", dt, extra, p, n) for p in (1, 2))
        out[path] = {"1": one, "2": two, "speedup_wall": one["ms_per_step_wall"] / two["ms_per_step_wall"],
                     "speedup_cpu": one["ms_per_step_cpu"] / two["ms_per_step_cpu"]}
    return out


def _scale_out_markdown(res: dict, label: str = "") -> list[str]:
    lines = [f"1 against 2 ranks{label}, `floc_helix` from its initial state, each pair of runs back to back "
             "(CPU = loop time x LAMMPS's `% CPU use`, per rank; MPI waits spin and count as CPU):", "",
             "| path | ranks | steps | ms/step wall | ms/step CPU | speedup wall / CPU | Krylov its/step | Nghost "
             "per rank | gather msgs/step | gather kB/step |", "|---|---|---|---|---|---|---|---|---|---|"]
    for path, r in res.items():
        for p in ("1", "2"):
            c = r[p]
            its = "-" if c["krylov_per_step"] is None else f"{c['krylov_per_step']:.1f}"
            ghosts = "-" if c["nghost"] is None else f"{c['nghost']:.0f}"
            sp = f"{r['speedup_wall']:.2f} / {r['speedup_cpu']:.2f}" if p == "2" else ""
            stop = f" ({c['error'][:60]})" if c["error"] else ""
            lines.append(f"| {path}{stop} | {p} | {c['steps']} | {c['ms_per_step_wall']:.2f} | "
                         f"{c['ms_per_step_cpu']:.2f} | {sp} | {its} | {ghosts} | {c['gather_messages']:.1f} | "
                         f"{c['gather_bytes'] / 1e3:.1f} |")
    return lines


# ---------------------------------------------------------------- scale-out model

def proc_grid(ranks: int) -> tuple[int, int, int]:
    """LAMMPS's default grid for a cubic box: the factorization with the least subdomain surface."""
    best = None
    for px, py in itertools.product(range(1, ranks + 1), repeat=2):
        if ranks % (px * py):
            continue
        pz = ranks // (px * py)
        area = 1 / (px * py) + 1 / (py * pz) + 1 / (px * pz)
        if best is None or area < best[0] - 1e-12:
            best = (area, (px, py, pz))
    return best[1]


def ghost_shell(pair_cut: float, skin: float, half_length: float) -> float:
    """Ghost cutoff of a run on any number of ranks (docs/model.md section 4.7): the pair's cutoff
    plus skin, raised by fix fiber/stokes to the joints' partners (2.1 l + 2 skin); the fibers
    are gathered on their solving ranks and need no more."""
    return max(pair_cut + skin, 2.1 * half_length + 2 * skin)


def gathered_fraction(offsets: np.ndarray, s: list[float], grid: tuple[int, int, int],
                      tilts: tuple[float, ...] = (0.0,)) -> float:
    """Fraction of a rank's segments sent to another rank to be solved: those whose fiber's
    first segment lies in another subdomain.  `offsets` (n, 3): each segment's centre minus
    its fiber's first centre, for fibers placed uniformly at random; two points d apart fall
    in the same cell of a grid of sides s_i with probability prod_i max(0, 1 - |d_i| / s_i)
    over the split directions (p_i > 1), d_x taken across the tilted x planes (d_x - t d_y,
    t = xy / l_y), averaged over `tilts`."""
    same = []
    for t in tilts:
        d = np.abs(offsets.copy())
        d[:, 0] = np.abs(offsets[:, 0] - t * offsets[:, 1])
        p = np.ones(len(d))
        for i in range(3):
            if grid[i] > 1:
                p *= np.clip(1 - d[:, i] / s[i], 0.0, None)
        same.append(p.mean())
    return 1.0 - float(np.mean(same))


def scale_model(n_segments: int, box: tuple[float, float, float], grid: tuple[int, int, int], g: float,
                tilt: float = 0.0) -> dict:
    """Owned and ghost segments per rank.

    Segments of uniform density rho = N / V in a box of sides `box` split into a `grid` of
    subdomains of sides s_i = B_i / p_i; the ghosts of a rank are the segments within the
    ghost cutoff `g` of its subdomain, periodic images included: rho [prod(s_i + 2 g_i) -
    prod(s_i)].  In a box sheared by `tilt` = xy / ly LAMMPS widens the cutoff across the
    tilted x planes to g_x = g sqrt(1 + tilt^2)."""
    rho = n_segments / math.prod(box)
    s = [b / p for b, p in zip(box, grid)]
    gs = [g * math.sqrt(1 + tilt * tilt), g, g]
    owned = rho * math.prod(s)
    ghosts = rho * (math.prod(si + 2 * gi for si, gi in zip(s, gs)) - math.prod(s))
    return {"ranks": math.prod(grid), "grid": list(grid), "subdomain": s, "ghost_cutoff": g, "owned": owned,
            "ghosts": ghosts, "ghost_over_owned": ghosts / owned}


def _tilt(strain: float) -> float:
    """xy / ly of a cubic box sheared to `strain` with flips at half the box length."""
    return (strain + 0.5) % 1.0 - 0.5


def _model_section(scene, runs: dict, scale: dict | None = None) -> dict:
    """The model against the measured ghosts and gathered segments on 1 and 2 ranks, and for
    10^5 fibers on 64-1024 ranks: before (every fiber whole among each rank's ghosts, the
    fiber-length shell) and after (the fiber gather, the pair's shell only)."""
    hl = scene.longest / (2 * scene.fibers.n_seg)
    g_new = ghost_shell(scene.pair_cutoff, scene.skin, hl)
    g_old = ghost_cutoff(scene.longest, scene.skin)
    box = tuple(scene.suspension.box)
    offsets = np.concatenate([f.centres - f.centres[0] for f in scene.build().fibers])
    check = []
    for key, ranks, g in (("implicit_10x_tol1e-4", 1, g_new),
                          ("implicit_10x_tol1e-4_old_shell", 1, g_old),
                          ("implicit_10x_tol1e-4_2ranks", 2, g_new)):
        r = runs.get(key)
        if r is None:
            continue
        grid = (ranks, 1, 1)
        m0 = scale_model(scene.n_segments, box, grid, g)
        # at the end of the run if it finished, else at the start (no tilt)
        final = r["nghost"] is not None
        tilt = _tilt(r["strain"]) if final else 0.0
        mt = scale_model(scene.n_segments, box, grid, g, tilt)
        check.append({"run": key, "ranks": ranks, "ghost_cutoff": g, "model_untilted": m0["ghosts"],
                      "model_at_tilt": mt["ghosts"], "tilt": tilt, "measured_at": "end" if final else "start",
                      "measured": r["nghost"] if final else r.get("nghost_initial"),
                      "measured_min": r["nghost_min"], "measured_max": r["nghost_max"]})
    gathered = []
    for path, r in (scale or {}).items():
        two = r["2"]
        strain = two["steps"] * two["dt"]
        tilts = tuple(_tilt(x) for x in np.linspace(0.0, strain, 21))
        grid = (2, 1, 1)
        m = scale_model(scene.n_segments, box, grid, g_new, float(np.sqrt(np.mean(np.square(tilts)))))
        f = gathered_fraction(offsets, m["subdomain"], grid, tilts)
        gathered.append({"path": path, "strain": strain, "ghost_cutoff": g_new, "model_ghosts": m["ghosts"],
                         "measured_ghosts": two["nghost"], "model_gathered": f * m["owned"],
                         "measured_gathered": two["gathered_segments"], "measured_bytes": two["gather_bytes"],
                         "model_bytes_explicit": 8 * (18 + 12) * f * m["owned"]})
    n_fibers, n_seg, nl3 = 100_000, scene.fibers.n_seg, scene.suspension.nL3
    side = (n_fibers / nl3) ** (1 / 3)
    rms_tilt = math.sqrt(1 / 12)    # t uniform in [-1/2, 1/2] between flips
    tilts = tuple(np.linspace(-0.5, 0.5, 21))
    table = []
    for ranks in (64, 256, 1024):
        grid = proc_grid(ranks)
        old = scale_model(n_fibers * n_seg, (side,) * 3, grid, g_old, rms_tilt)
        new = scale_model(n_fibers * n_seg, (side,) * 3, grid, g_new, rms_tilt)
        # LAMMPS's forward or reverse comm: a message round per swap between ranks, two per split
        # direction and more where the cutoff reaches past the neighbouring subdomain
        swaps_old = 2 * sum(math.ceil(g_old / si) for si, p in zip(old["subdomain"], grid) if p > 1)
        n_g = gathered_fraction(offsets, new["subdomain"], grid, tilts) * new["owned"]
        table.append({"ranks": ranks, "grid": list(grid), "subdomain": new["subdomain"], "owned": new["owned"],
                      "old_ghost_cutoff": g_old, "old_ghosts": old["ghosts"],
                      # per Krylov iteration, 2 products A p: a forward comm of the ghosts' velocities, then
                      # before the loads forward to every image and the velocities back (3 x 48 B per ghost,
                      # 3 LAMMPS comms), after the loads to the solving ranks and the velocities back (2 x 48 B
                      # per gathered segment), each exchange (the ghosts' too) one round
                      "old_bytes_per_iteration": 2 * 3 * 48 * old["ghosts"], "old_rounds": 2 * 3 * swaps_old,
                      "new_ghost_cutoff": g_new, "new_ghosts": new["ghosts"], "gathered": n_g,
                      "new_bytes_per_iteration": 2 * (48 * new["ghosts"] + 96 * n_g), "new_rounds": 2 * 3})
    return {"check": check, "gathered": gathered,
            "large": {"n_fibers": n_fibers, "n_seg": n_seg, "nL3": nl3, "box_side": side, "table": table}}


# ---------------------------------------------------------------- report

def _ghosts(r: dict) -> str:
    """Nghost at the end of a run, or at its start if it stopped."""
    if r["nghost"] is not None:
        return f"{r['nghost']:.0f}"
    return "-" if r.get("nghost_initial") is None else f"{r['nghost_initial']:.0f} (start)"


def _wp_markdown(res: dict) -> list[str]:
    """The work-precision tables, frictional and frictionless."""
    lines: list[str] = []
    for key, title in (("work_precision", f"`{SCENE.name}`"),
                       ("work_precision_frictionless", f"`{FRICTIONLESS.name}` (mu_s = mu_k = 0, otherwise the same)")):
        wp = res[key]
        if "error" in wp:
            lines += [f"Work-precision, {title}: {wp['error']}", ""]
            continue
        lines += [f"Work-precision, {title}: from the state after {wp['prep_steps']} explicit steps (strain "
                  f"{wp['start_strain']:.2g}, `write_restart`), each path over strain {wp['window']:.3g}; error = RMS "
                  "minimum-image difference of the segment positions from the explicit run at a quarter of the "
                  "scene's step, over the segment length (the explicit row at half the step is the reference's own "
                  "error, explicit order 1 the first-order error at the explicit step). Per step, averaged over the "
                  "window: Krylov iterations, Newton passes, links left sticking beyond mu_s F_N, and the share of "
                  "steps that fell back to the linearly implicit step.", "",
                  "| path | dt | steps | RMS diff / segment | Krylov its/step | passes/step | stuck beyond mu_s "
                  "| fallback | CPU ms/step |", "|---|---|---|---|---|---|---|---|---|"]

        def stat(c: dict, key: str, fmt: str) -> str:
            return "-" if c.get(key) is None else format(c[key], fmt)
        for c in wp["cases"]:
            err = c["error"] or f"{c.get('rms_over_segment', float('nan')):.2e}"
            lines.append(f"| {c['path']} | {c['dt']:.1e} | {c['steps']} | {err} | {stat(c, 'krylov_per_step', '.1f')} | "
                         f"{stat(c, 'passes_per_step', '.1f')} | {stat(c, 'stuck_beyond_mu_s_per_step', '.2f')} | "
                         f"{stat(c, 'fallback_per_step', '.2f')} | {1e3 * c['cpu_s'] / c['steps']:.2f} |")
        lines.append("")
    return lines


def _markdown(res: dict, budget: float) -> str:
    runs = res["runs"]
    lines = ["`floc_helix.toml` (800 segments, nL^3 = 20, mu_s = 20) as built by the driver; every run an "
             "`mpirun -np P lmp` subprocess from the same initial state, bounded by `timer timeout "
             f"{budget:.0f}` s.  The machine is shared and loaded: the CPU times (LAMMPS loop time x its "
             "`% CPU use`, per rank) are more reliable than the wall times, and a wall rate on a loaded machine "
             "understates what the code does on free cores.", "",
             "| run | ranks | dt | steps | strain | stopped | ms/step wall | ms/step CPU | s/strain CPU "
             "| strain 1500 (h, wall / CPU) | Krylov its/step | passes/step | Nghost |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for k, r in runs.items():
        its = "-" if r["krylov_per_step"] is None else f"{r['krylov_per_step']:.1f}"
        passes = "-" if r.get("passes_per_step") is None else f"{r['passes_per_step']:.1f}"
        ghosts = _ghosts(r)
        lines.append(f"| {k} | {r['ranks']} | {r['dt']:.1e} | {r['steps']} | {r['strain']:.3g} | "
                     f"{r['stopped'] or 'no'} | {r['ms_per_step_wall']:.2f} | {r['ms_per_step_cpu']:.2f} | "
                     f"{r['s_per_strain_cpu']:.3g} | {r['full_run_h_wall']:.2f} / {r['full_run_h_cpu']:.2f} | "
                     f"{its} | {passes} | {ghosts} |")
    lines += ["", "LAMMPS timing sections (s of the whole run; share of the loop; a run stopped by an ERROR prints "
              "none, its profile below stands in):", "",
              "| run | " + " | ".join(SECTIONS) + " |", "|---|" + "---|" * len(SECTIONS)]
    for k, r in runs.items():
        tot = sum(r["sections"].values()) or float("nan")
        lines.append(f"| {k} | " + " | ".join(
            f"{r['sections'][n]:.3g} ({100 * r['sections'][n] / tot:.0f}%)" if n in r["sections"] else "-"
            for n in SECTIONS) + " |")
    profiled = [k for k, r in runs.items() if r["profile"]]
    if profiled:
        lines += ["", "Profile (`perf record`, self time, all ranks and processes of the run; % of samples):", ""]
        for k in profiled:
            lines.append(f"- {k}: " + "; ".join(f"`{sym}` {pct:.1f}" for sym, pct in runs[k]["profile"]))
    one, two = runs["implicit_10x_tol1e-4"], runs["implicit_10x_tol1e-4_2ranks"]
    sp = res["speedup_2_ranks"]
    lines += ["", f"1 vs 2 ranks (implicit 10x, tol 1e-4): {one['steps_per_s_wall']:.1f} vs "
              f"{two['steps_per_s_wall']:.1f} steps/s wall (speedup {sp['wall']:.2f}x); by CPU time per rank "
              f"{one['steps_per_s_cpu']:.1f} vs {two['steps_per_s_cpu']:.1f} steps/s (speedup {sp['cpu']:.2f}x, "
              "what two free cores would give, MPI waits spinning on the CPU).  Each of the 2 ranks owns "
              f"{res['n_segments'] / 2:.0f} segments and holds {_ghosts(two)} "
              f"ghosts, against {_ghosts(one)} on one rank.", ""]
    ones = [r for r in runs.values() if r["ranks"] == 1 and math.isfinite(r["full_run_h_cpu"])]
    if ones:
        best = min(ones, key=lambda r: r["full_run_h_cpu"])
        lines += [f"Headline: the cheapest one-rank path per unit strain, {best['fix_extra'] or 'explicit'} at dt "
                  f"{best['dt']:.1e}, extrapolates to {60 * best['full_run_h_cpu']:.0f} min of CPU time "
                  f"({60 * best['full_run_h_wall']:.0f} min wall on the loaded machine) for strain 1500 (target: 30 "
                  f"min, missed {best['full_run_h_cpu'] * 2:.1f}x by CPU); 2 ranks {60 * two['full_run_h_cpu']:.0f} min "
                  f"(CPU per rank) / {60 * two['full_run_h_wall']:.0f} min wall."
                  + (f" It stopped at strain {best['strain']:.3g}: {best['stopped']}" if best["blew_up"] else ""), ""]
    lines += _wp_markdown(res)
    pc = res["pair_cost"]
    if "error" in pc:
        lines += [f"Pair cost: {pc['error']}", ""]
    else:
        fc, lj = pc["fiber/contact"], pc["lj/cut"]
        lines += [f"Pair cost per neighbor pair ({fc['neighbor_pairs']:.0f} pairs within the cutoff, explicit steps "
                  f"from the initial configuration): fiber/contact {fc['ns_per_pair_cpu']:.1f} ns CPU "
                  f"({fc['ns_per_pair']:.1f} wall; least of 3 runs; half list with newton off, friction history), lj/cut {lj['ns_per_pair_cpu']:.1f} ns "
                  f"CPU ({lj['ns_per_pair']:.1f} wall; half list, same cutoff): {pc['ratio_cpu']:.1f}x "
                  f"({pc['ratio']:.1f}x wall).", ""]
    if "scale_out" in res:
        lines += _scale_out_markdown(res["scale_out"]) + [""]
    lines += _model_markdown(res["model"])
    return "\n".join(lines) + "\n"


def _model_markdown(mod: dict) -> list[str]:
    lines = ["Scale-out model (`scale_model`, `gathered_fraction`, docs/performance.md): ghosts per rank rho "
             "[prod(s_i + 2 g_i) - prod(s_i)], g the ghost cutoff, g_x widened by sqrt(1 + tilt^2) in the sheared "
             "box; 2 ranks are a slab split in x.", "",
             "| run | ranks | g | model (no tilt) | model (tilt when measured) | measured Nghost (min-max over ranks) |",
             "|---|---|---|---|---|---|"]
    for c in mod["check"]:
        meas = "-" if c["measured"] is None else f"{c['measured']:.0f} at the {c['measured_at']}" + (
            f" ({c['measured_min']:.0f}-{c['measured_max']:.0f})" if c["measured_min"] is not None else "")
        lines.append(f"| {c['run']} | {c['ranks']} | {c['ghost_cutoff']:.4f} | {c['model_untilted']:.0f} | "
                     f"{c['model_at_tilt']:.0f} (tilt {c['tilt']:+.2f}) | {meas} |")
    if mod["gathered"]:
        lines += ["", "Gathered segments per rank on 2 ranks (segments sent to the rank solving their fiber, "
                  "mean over the run; model averaged over the run's tilts):", "",
                  "| path | strain | ghosts model / measured | gathered model / measured | explicit gather bytes/step "
                  "model (30 doubles per gathered segment) | measured bytes/step |", "|---|---|---|---|---|---|"]
        for c in mod["gathered"]:
            lines.append(f"| {c['path']} | {c['strain']:.2f} | {c['model_ghosts']:.0f} / {c['measured_ghosts']:.0f} | "
                         f"{c['model_gathered']:.1f} / {c['measured_gathered']:.1f} | "
                         f"{c['model_bytes_explicit'] / 1e3:.1f} kB | {c['measured_bytes'] / 1e3:.1f} kB |")
    lg = mod["large"]
    lines += ["", f"{lg['n_fibers']:.0e} fibers ({lg['n_seg']} segments, nL^3 {lg['nL3']:g}, box side "
              f"{lg['box_side']:.2f} L), at the RMS tilt 12^-1/2, per rank and Krylov iteration: before, every fiber "
              "whole among each rank's ghosts (3 x 48 B per ghost per product); after, the fiber gather (48 B per "
              "ghost, 96 B per gathered segment per product); rounds = sequential message rounds:", "",
              "| ranks | grid | subdomain (L) | owned | before: g (L) | ghosts | kB/it | rounds/it | after: g (L) "
              "| ghosts | gathered | kB/it | rounds/it |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in lg["table"]:
        lines.append(f"| {m['ranks']} | {'x'.join(map(str, m['grid']))} | "
                     f"{' x '.join(f'{s:.2f}' for s in m['subdomain'])} | {m['owned']:.0f} | "
                     f"{m['old_ghost_cutoff']:.3f} | {m['old_ghosts']:.0f} | {m['old_bytes_per_iteration'] / 1e3:.0f} | "
                     f"{m['old_rounds']} | {m['new_ghost_cutoff']:.3f} | {m['new_ghosts']:.0f} | {m['gathered']:.0f} | "
                     f"{m['new_bytes_per_iteration'] / 1e3:.0f} | {m['new_rounds']} |")
    return lines


def run(outdir: Path, quick: bool = False, work_precision_only: bool = False) -> dict:
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    budget = 20.0 if quick else 300.0
    prep_steps, window, pair_steps = (200, 0.05, 300) if quick else (1000, 0.2, 1000)
    partial = outdir / "dense_partial.json"
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        base, scene = _scene_commands(folder)
        dt0 = scene.run.dt
        seg_length = scene.longest / scene.fibers.n_seg
        res: dict = {"budget_s": budget, "n_segments": scene.n_segments}

        def save(key: str, value) -> None:
            # each result as it comes, so that an interrupted full run leaves what it measured
            res[key] = value
            partial.write_text(json.dumps(res, indent=2, default=float))

        save("work_precision", _work_precision(folder, base, dt0, prep_steps, window, seg_length))
        base_nf, scene_nf = _scene_commands(folder, FRICTIONLESS)
        save("work_precision_frictionless", _work_precision(folder, base_nf, scene_nf.run.dt, prep_steps, window,
                                                            seg_length, "wpnf"))
        if work_precision_only:
            return {"name": "dense", "results": res, "markdown": "\n".join(_wp_markdown(res)), "figures": []}
        save("pair_cost", _pair_cost(folder, base, dt0, scene.pair_cutoff, pair_steps))
        old_shell = f"comm_modify vel yes cutoff {ghost_cutoff(scene.longest, scene.skin)!r}"
        runs = {}
        for key, dt, extra, ranks, comm in (
                ("explicit", dt0, "", 1, None),
                ("implicit_10x_tol1e-4", 10 * dt0, " contacts implicit tol 1e-4 order 1", 1, None),
                ("implicit_10x_tol1e-6", 10 * dt0, " contacts implicit tol 1e-6 order 1", 1, None),
                ("implicit_10x_tol1e-4_2ranks", 10 * dt0, " contacts implicit tol 1e-4 order 1", 2, None),
                ("implicit_10x_tol1e-4_old_shell", 10 * dt0, " contacts implicit tol 1e-4 order 1", 1, old_shell)):
            t0 = time.perf_counter()
            runs[key] = _throughput(folder, base, key, dt, extra, budget, ranks, comm)
            runs[key]["seconds"] = time.perf_counter() - t0
            save("runs", runs)
        one, two = runs["implicit_10x_tol1e-4"], runs["implicit_10x_tol1e-4_2ranks"]
        save("speedup_2_ranks", {"wall": two["steps_per_s_wall"] / one["steps_per_s_wall"],
                                 "cpu": two["steps_per_s_cpu"] / one["steps_per_s_cpu"]})
        save("scale_out", scale_out(folder, base, dt0, quick))
        save("model", _model_section(scene, runs, res["scale_out"]))
    return {"name": "dense", "results": res, "markdown": _markdown(res, budget), "figures": []}


def _instructions(folder: Path, name: str, cmds: list[str]) -> float | None:
    """Instructions of the run loop of `cmds` on one rank (callgrind, collecting inside
    Verlet::run only), or None without valgrind."""
    if not shutil.which("valgrind"):
        return None
    import lammps.executable    # noqa: F401  (sets the plugin path of the lmp binary for the children)
    import lammps
    deck = folder / f"{name}.in"
    deck.write_text("\n".join(cmds) + "\n")
    proc = subprocess.run(["valgrind", "--tool=callgrind", "--toggle-collect=*Verlet::run*",
                           f"--callgrind-out-file={folder / (name + '.cg')}", str(Path(lammps.__file__).parent / "lmp"),
                           "-in", str(deck), "-log", str(folder / f"{name}.log"), "-screen", "none", "-nocite"],
                          cwd=folder, capture_output=True, text=True, timeout=7200)
    m = re.search(r"Collected : (\d+)", proc.stderr)
    return float(m.group(1)) if m else None


def dense_state(outdir: Path, quick: bool = False, label: str = "") -> dict:
    """Implicit contacts at 10x (tol 1e-4, order 1) from the dense state at strain 5 on 1 and 2
    ranks: ms/step (wall and CPU), the timing sections per step, Krylov iterations and Newton
    passes per step, and the instructions per step on one rank (callgrind)."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    prep_steps, steps, cg_steps = (250, 50, 10) if quick else (2500, 250, 50)
    res: dict = {"label": label}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        base, scene = _scene_commands(folder)
        dt = 10 * scene.run.dt
        cmds = _edit(base, dt, " contacts implicit tol 1e-4 order 1")
        restart = folder / "dense.restart"
        prep, _ = _lmp(folder, "dense_prep", cmds + [f"run {prep_steps}", f"write_restart {restart}"], 1, 7200)
        if prep["error"]:
            return {"error": f"preparation run stopped: {prep['error']}"}
        again = [f"read_restart {restart}"] + [c for c in cmds if not c.startswith(IN_RESTART)]
        res.update(start_strain=prep_steps * dt, dt=dt, steps=steps)
        for ranks in (1, 2):
            # the averages over the run (its length divides the restart's step: one window)
            log, _ = _lmp(folder, f"dense_{ranks}", again + _thermo(True, steps, running=True) + [f"run {steps}"],
                          ranks, 7200, mpi_calls=ranks > 1)
            last = log["thermo"][-1] if log["thermo"] else []
            wall = log.get("loop_s", float("nan"))
            res[str(ranks)] = {"error": log["error"], "ms_per_step_wall": 1e3 * wall / steps,
                               "ms_per_step_cpu": 1e3 * wall * log.get("cpu_use", float("nan")) / steps,
                               "sections_ms_per_step": {k: 1e3 * v / steps for k, v in log["sections"].items()},
                               "krylov_per_step": last[2] if len(last) > 2 else None,
                               "passes_per_step": last[3] if len(last) > 3 else None,
                               "mpi_calls": log.get("mpi_calls", [])}
        ins = _instructions(folder, "dense_cg", again + [f"run {cg_steps}"])
        res["instructions_per_step"] = ins / cg_steps if ins else None
    (outdir / f"dense_state{'_' + label if label else ''}.json").write_text(json.dumps(res, indent=2, default=float))
    return res


def _dense_state_markdown(res: dict) -> list[str]:
    if "error" in res:
        return [f"Dense state: {res['error']}"]
    ins = res["instructions_per_step"]
    lines = [f"Implicit contacts at dt {res['dt']:.1e} (tol 1e-4) from the state at strain {res['start_strain']:.3g}, "
             f"{res['steps']} steps{' (' + res['label'] + ')' if res['label'] else ''}; instructions per step on one rank "
             f"(callgrind, run loop): {'-' if ins is None else f'{ins / 1e6:.1f} M'}", "",
             "| ranks | ms/step wall | ms/step CPU | Krylov its/step | passes/step | " + " | ".join(SECTIONS) + " |",
             "|---|---|---|---|---|" + "---|" * len(SECTIONS)]
    for ranks in ("1", "2"):
        c = res[ranks]
        its = "-" if c["krylov_per_step"] is None else f"{c['krylov_per_step']:.2f}"
        passes = "-" if c["passes_per_step"] is None else f"{c['passes_per_step']:.2f}"
        lines.append(f"| {ranks}{' (' + c['error'][:60] + ')' if c['error'] else ''} | {c['ms_per_step_wall']:.2f} | "
                     f"{c['ms_per_step_cpu']:.2f} | {its} | {passes} | " + " | ".join(
                         f"{c['sections_ms_per_step'].get(k, float('nan')):.2f}" for k in SECTIONS) + " |")
    # where 2 ranks lose: each rank's MPI calls (its synchronizations) per step, the run's setup included
    ranks = res["2"].get("mpi_calls", [])
    lines += [""] if ranks else []
    for rank, calls in enumerate(ranks):
        busy = sorted(calls.items(), key=lambda kv: -kv[1][1])
        lines.append(f"MPI calls of rank {rank} of 2, per step: "
                     f"{sum(n for n, _ in calls.values()) / res['steps']:.1f} calls, "
                     f"{1e3 * sum(t for _, t in calls.values()) / res['steps']:.3f} ms in them ("
                     + ", ".join(f"{c} {n / res['steps']:.1f} x {1e6 * t / max(n, 1):.1f} us" for c, (n, t) in busy[:4]
                                 if n) + ")")
    return lines


def scale_out_only(outdir: Path, quick: bool = False, label: str = "") -> dict:
    """The 1- against 2-rank runs alone (``python benchmarks/bench_dense.py --scale-out OUT``):
    to compare builds, e.g. before and after a change, in one session."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        base, scene = _scene_commands(Path(tmp))
        runs = scale_out(Path(tmp), base, scene.run.dt, quick)
    res = {"scale_out": runs, "model": _model_section(scene, {}, runs)}
    (outdir / f"scale_out{'_' + label if label else ''}.json").write_text(json.dumps(res, indent=2, default=float))
    return res


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if "--dense-state" in sys.argv:
        label = next((a.split("=", 1)[1] for a in sys.argv if a.startswith("--label=")), "")
        print("\n".join(_dense_state_markdown(dense_state(Path(args[0] if args else "bench_out"),
                                                          "--quick" in sys.argv, label))))
    elif "--scale-out" in sys.argv:
        label = next((a.split("=", 1)[1] for a in sys.argv if a.startswith("--label=")), "")
        res = scale_out_only(Path(args[0] if args else "bench_out"), "--quick" in sys.argv, label)
        print("\n".join(_scale_out_markdown(res["scale_out"], f" ({label})" if label else "") + [""]
                        + _model_markdown(res["model"])))
    else:
        # --work-precision: that section alone (frictional and frictionless, a few minutes)
        out = run(Path(args[0] if args else "bench_out"), quick="--quick" in sys.argv,
                  work_precision_only="--work-precision" in sys.argv)
        print(out["markdown"])
