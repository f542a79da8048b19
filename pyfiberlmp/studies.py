"""``pyfiberlmp study NAME [--quick]``: a study of the seeds' scenes end to end, run
and reported in one command.

- ``floc``: the four ``floc_*`` shear scenes (to strain 1500), each analysed
  (:func:`pyfiberlmp.report.analyze_run`), with heterogeneity, largest cluster and
  bending deviation against strain for all four, and their final snapshots;
- ``star``: mu_crit of the woven star floc (``star_floc.toml``, ``pyfiberlmp sweep``: a
  bisection) for every S_eff of ``STAR_STIFFNESS``, up to 10, with its bracket;
- ``rheology``: the sweeps of ``RHEOLOGY`` (``rheology.toml`` variants, ``pyfiberlmp
  sweep``), each reported (:func:`pyfiberlmp.report.analyze_sweep`: eta_sp, N1, N2,
  bending deviation per point with Student-t 95% intervals), and eta_sp and the bending
  deviation of all against nL^3 and 1/S_eff.

``--quick`` runs the same scenes smaller and shorter (``QUICK``), in CI time.  The
study folder gets ``report.md``: machine, versions, what was changed for ``--quick``,
the wall time of every run and of the analysis.  ``--resume`` continues a study that
stopped (the full ones take hours): its finished runs are kept, a cut-off one continues
from its latest checkpoint, the others run; a folder holding another study's runs is
refused, as is an existing study folder without ``--resume``.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from . import render
from .report import AXES, LABELS, REPORT, analyze_run, analyze_sweep, environment, fmt
from .results import claim_folder, scene_id, sweep_run
from .scenes import kind_of, load_scene, sweep_scene
from .scenes.kind import Request
from .tables import merge

FLOC_SCENES = ("floc_helix", "floc_straight", "floc_frictionless", "floc_flexible")
# --quick: a box just above 1.2 L (the smallest a shear scene accepts) at the scenes'
# own nL3 and contact law, strains of a few units
QUICK = {
    "floc": {"suspension": {"box": [1.25, 1.25, 1.25]},
             "run": {"strain": 1.0, "output_every": 0.05, "dump_every": 0.1, "checkpoint_every": 0.0}},
    "rheology": {"suspension": {"box": [1.25, 1.25, 1.25]},
                 "run": {"strain": 0.6, "output_every": 0.02, "dump_every": 0.1, "checkpoint_every": 0.0},
                 "sweep": {"replicates": 2, "steady_from": 0.2}},
    "star": {"floc": {"strain": 6.0}, "bisection": {"mu_high": 0.5, "iterations": 1, "doublings": 2}},
}
STUDIES = ("floc", "star", "rheology")
# the rheology sweeps: overrides of rheology.toml and the swept field.  eta_sp vs nL3 for
# rigid straight, flexible straight and U-shaped (theta_eq 0.3 per joint, as the scene
# file's curvature) fibers with mu_s = 0 and 20; eta_sp vs 1/S_eff for helical and curved
FRICTION = {"mu_s": 20.0, "mu_k": 20.0, "kt": 1000.0}
RHEOLOGY = {
    **{f"{name}_mu{mu}": ({"fibers": fibers, **({"contacts": FRICTION} if mu else {})}, "suspension.nL3")
       for name, fibers in (("rigid_straight", {"n_seg": 1, "theta_eq": 0.0}),
                            ("flexible_straight", {"theta_eq": 0.0}), ("u_shaped", {"theta_eq": 0.3}))
       for mu in (0, 20)},
    "helix": ({"fibers": {"shape": "helix", "theta_eq": 0.8, "phi_eq": 0.7}}, "fibers.stiffness"),
    "curved": ({"fibers": {"theta_eq": 0.3}}, "fibers.stiffness"),
}
RHEOLOGY_VALUES = {False: {"suspension.nL3": [5.0, 10.0, 20.0, 40.0], "fibers.stiffness": [0.05, 0.5, 5.0]},
                   True: {"suspension.nL3": [5.0, 10.0], "fibers.stiffness": [0.05, 5.0]}}
# by quick; the time step falls as 1 / S_eff (it resolves the bending pre-load's
# contact springs): one strain unit costs about 210 s at S_eff 10
STAR_STIFFNESS = {False: (0.01, 0.05, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0), True: (0.02, 0.05)}


def _head(title: str, name: str, quick: bool) -> list[str]:
    lines = [f"# Study: {title}", "", *environment()]
    if quick:
        lines.append(f"- --quick: scene values replaced by {QUICK[name]}")
    return lines


def floc_study(inputs: Path, out: Path, quick: bool = False, np_: int = 1, resume: bool = False) -> Path:
    """The four flocculation scenes run and analysed into ``out``; ``out/report.md``.
    The wall time of a run is its own (``summary.json``), so a resumed study reports the
    runs it kept as they ran."""
    reports, walls = {}, {}
    for name in FLOC_SCENES:
        scene = load_scene(inputs / f"{name}.toml", QUICK["floc"] if quick else None)
        folder = out / name
        kept, cont = sweep_run(folder, scene.scene.name, scene_id(scene), resume,
                               checkpoints=bool(scene.run.checkpoint_every))
        summary = kept or kind_of(scene).run(scene, Request(folder, (inputs / f"{name}.toml").read_text(), np_=np_,
                                                            resume=cont, quiet=True))
        walls[name] = summary["wall_seconds"]
        reports[name] = analyze_run(folder)
    keys = ("eta_sp", "heterogeneity", "floc_verdict", "largest_cluster_fraction", "bending_deviation",
            "contacts_per_fiber")
    lines = _head("shear flocculation (floc_* scenes)", "floc", quick) + [
        "", "| scene | run wall time (s) | " + " | ".join(LABELS[k] for k in keys) + " |",
        "| --- | --- | " + " | ".join("---" for _ in keys) + " |"]
    for name, rep in reports.items():
        lines.append(f"| [{name}]({name}/{REPORT}) | {walls[name]:.4g} | "
                     + " | ".join(fmt(rep.values.get(k, "-")) for k in keys) + " |")
    pictures = [render.plot_curves({n: r.series[q] for n, r in reports.items()}, "strain", LABELS[q],
                                   out / f"report-{q}.png", "flocculation scenes")
                for q in ("heterogeneity", "largest_cluster_fraction", "bending_deviation")]
    pictures += [p for r in reports.values() for p in r.pictures if p.name.endswith("-report-end.png")]
    lines += ["", "Values are steady means +/- block-average standard errors; the flocculation "
              "criterion is in docs/analysis.md.", "", "## Plots", "",
              *[f"![{p.stem}]({p.relative_to(out)})" for p in pictures]]
    path = out / REPORT
    path.write_text("\n".join(lines) + "\n")
    return path


def star_study(inputs: Path, out: Path, quick: bool = False, np_: int = 1, resume: bool = False) -> Path:
    """mu_crit of the star floc against S_eff into ``out/S_eff-X``; ``out/report.md``.
    The bisection runs in one process (``np_`` unused)."""
    text = (inputs / "star_floc.toml").read_text()
    rows = []
    for stiffness in STAR_STIFFNESS[quick]:
        over = {"floc": {"stiffness": stiffness}}
        scene = load_scene(inputs / "star_floc.toml", merge(over, QUICK["star"]) if quick else over)
        t0 = time.perf_counter()
        res = sweep_scene(scene, out / f"S_eff-{stiffness:g}", scene_text=text, quiet=True,
                          resume=resume and (out / f"S_eff-{stiffness:g}").is_dir())
        rows.append((stiffness, res, time.perf_counter() - t0))
    lines = _head("star floc mu_crit vs S_eff (star_floc.toml)", "star", quick) + [
        "", "| S_eff | mu_crit | bracket [low, high] | trials | wall time (s) |", "| --- | --- | --- | --- | --- |"]
    for stiffness, res, wall in rows:
        lines.append(f"| [{stiffness:g}](S_eff-{stiffness:g}/sweep.json) | {fmt(res['mu_crit'] or float('nan'))} | "
                     f"{res['bracket']} | {len(res['trials'])} | {wall:.4g} |")
    known = [(s, r) for s, r, _ in rows if r["mu_crit"] is not None]
    if known:
        x = np.log10([s for s, _ in known])
        half = [0.5 * (r["bracket"][1] - r["bracket"][0]) for _, r in known]
        plot = render.plot_errorbars({"mu_crit": (x, np.array([r["mu_crit"] for _, r in known]), np.array(half))},
                                     "log10 S_eff", "mu_crit", out / "report-mu_crit.png", "star floc")
        lines += ["", "mu_crit is the middle of the bracket, the error bar its half-width.", "",
                  f"![{plot.stem}]({plot.name})"]
    path = out / REPORT
    path.write_text("\n".join(lines) + "\n")
    return path


def rheology_scene(inputs: Path, variant: str, quick: bool = False):
    """The rheology sweep ``variant`` of ``RHEOLOGY``: ``rheology.toml`` with the variant's
    overrides, sweeping only its field over ``RHEOLOGY_VALUES`` (with ``QUICK`` if quick)."""
    over, key = RHEOLOGY[variant]
    params = {k: None for k in ("suspension.nL3", "fibers.stiffness", "fibers.theta_eq")}
    params[key] = RHEOLOGY_VALUES[quick][key]
    table = merge(QUICK["rheology"], over) if quick else over
    if over["fibers"].get("n_seg") == 1:
        # a rigid rod's contact reach 2 l + 2 b + h_cut is 1.02 L: the minimum image
        # needs twice that across the sheared box, whose width falls to side / sqrt(1.25)
        # at the flip tilt (half a side), so a side of 2.3 L; its one segment of length L
        # takes the driver's accuracy step 1 / (a gammadot L), below the scene's dt for
        # L / 5 (run.dt None: deleted from the scene file's table when it is loaded)
        table = merge(table, {"suspension": {"box": [2.3, 2.3, 2.3]}})
        table.setdefault("run", {})["dt"] = None
    return load_scene(inputs / "rheology.toml", merge(table, {"sweep": {"parameters": params}}))


def rheology_study(inputs: Path, out: Path, quick: bool = False, np_: int = 1, resume: bool = False) -> Path:
    """Every sweep of ``RHEOLOGY`` (``rheology.toml`` with its overrides) run into
    ``out/VARIANT`` and reported; ``out/report.md`` with eta_sp and the bending deviation
    of all of them against nL^3 and against 1/S_eff, with Student-t 95% error bars."""
    text = (inputs / "rheology.toml").read_text()
    reports, walls = {}, {}
    for variant in RHEOLOGY:
        scene = rheology_scene(inputs, variant, quick)
        t0 = time.perf_counter()
        sweep_scene(scene, out / variant, scene_text=text, np_=np_, quiet=True,
                    resume=resume and (out / variant).is_dir())
        walls[variant] = time.perf_counter() - t0
        reports[variant] = analyze_sweep(out / variant, run_pictures=not quick)
    lines = _head("rheology (rheology.toml variants)", "rheology", quick) + [
        "", "| sweep | swept | run wall time (s) |", "| --- | --- | --- |"]
    lines += [f"| [{v}]({v}/{REPORT}) | {RHEOLOGY[v][1]} | {walls[v]:.4g} |" for v in reports]
    pictures = []
    for key in RHEOLOGY_VALUES[quick]:
        these = {v: r for v, r in reports.items() if RHEOLOGY[v][1] == key}
        for q in ("eta_sp", "bending_deviation"):
            pictures.append(render.plot_errorbars({v: r.curve(key, q) for v, r in these.items()}, AXES[key][0], q,
                                                  out / f"report-{q}-vs-{key.split('.')[-1]}.png", "rheology"))
    lines += ["", "Points: mean over replicates +/- the Student-t 95% half-width; each sweep's report "
              "has the table.", "", "## Plots", "", *[f"![{p.stem}]({p.name})" for p in pictures]]
    path = out / REPORT
    path.write_text("\n".join(lines) + "\n")
    return path


def run_study(name: str, inputs: str | Path = "inputs", out: str | Path | None = None, quick: bool = False,
              np_: int = 1, resume: bool = False) -> Path:
    """Study ``name`` (``STUDIES``) from the scene files in ``inputs`` into ``out``
    (default ``study-NAME``, ``-quick`` appended with ``quick``); ``resume`` continues
    one that stopped there."""
    if name not in STUDIES:
        raise ValueError(f"study: must be one of {', '.join(STUDIES)}, got {name!r}")
    inputs = Path(inputs)
    if not inputs.is_dir():
        raise FileNotFoundError(f"study: no scene folder {inputs} (give --inputs, e.g. the repository's inputs/)")
    out = claim_folder(out or f"study-{name}{'-quick' if quick else ''}", resume=resume)
    out.mkdir(parents=True, exist_ok=True)
    return {"floc": floc_study, "star": star_study, "rheology": rheology_study}[name](inputs, out, quick, np_, resume)
