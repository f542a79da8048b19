"""The handsheet scene: the shipped scene run to its full length, and its sweep.

``run(outdir, quick)``:
- ``inputs/handsheet.toml`` formed and pulled as shipped (``pyfiberlmp run``): phi at the end
  of formation against the target band, the load search's trials, thickness, modulus,
  strength, wall time per stage;
- ``pyfiberlmp sweep`` of the same file (its ``[sweep]`` table, 2 replicates per case);
  ``quick`` sweeps two of its cases pulled to a strain of 0.06 instead;
- not ``quick``: ``benchmarks/handsheet_sheet.toml``, the study's size (229 fibers of r_p 75,
  12 diameters at phi 0.05), formed and pulled once (or where it failed): phi, thickness, contacts per fiber, the
  load search and the wall time per stage.  Its ``[[sweep.groups]]`` (``pyfiberlmp sweep
  benchmarks/handsheet_sheet.toml``, 9 distinct cases x 2 replicates) is the full study;
  it costs about 20 times this run.
"""
from __future__ import annotations

import shutil
import time
import tomllib
from pathlib import Path

from pyfiberlmp.scenes import parse_scene, run_scene, sweep_scene

SCENE = Path(__file__).resolve().parents[1] / "inputs" / "handsheet.toml"
SHEET = Path(__file__).resolve().parent / "handsheet_sheet.toml"


def run(outdir: Path, quick: bool = False) -> dict:
    out = Path(outdir) / "handsheet"
    table = tomllib.loads(SCENE.read_text())
    t0 = time.perf_counter()
    one = run_scene(parse_scene(table), out / "run")
    one_wall = time.perf_counter() - t0
    band = one["phi_target"] - one["phi_tol"] <= one["phi"] <= one["phi_target"] + one["phi_tol"]
    if quick:
        values = table["sweep"]["parameters"]
        key = next(iter(values))
        table["sweep"]["parameters"] = {key: values[key][:2]}
        table["elongation"]["strain"] = 0.06
    t0 = time.perf_counter()
    sw = sweep_scene(parse_scene(table), out / "sweep")
    sweep_wall = time.perf_counter() - t0
    trials = ", ".join(f"({t['load']:.4g}, {t['phi']:.4g})" for t in one["load_trials"])
    lines = [f"Shipped scene `inputs/handsheet.toml`: {one['n_fibers']} fibers of {one['n_segments'] // one['n_fibers']} "
             f"segments, r_p {one['aspect_ratio']:g}, zeta {one['zeta']:g}.",
             f"- formation: phi = {one['phi']:.4f} (target {one['phi_target']} +/- {one['phi_tol']}: "
             f"{'in band' if band else 'OUT OF BAND'}), load M = {one['load']:.4g}, trials (M, phi): {trials}; "
             f"sheet {one['thickness_diameters']:.2f} diameters between screen and piston, "
             f"{one['contacts_per_fiber_formed']:.2f} contacts per fiber; closest approach to screen / piston "
             f"{one['min_gap_screen']:.3g} / {one['min_gap_piston']:.3g} L",
             f"- elongation to strain {one['strain']:.3g}: modulus {one['modulus_EY']:.4g} E_Y b^2 "
             f"({one['modulus_eta']:.4g} eta0 u_p L), strength {one['strength_EY']:.4g} E_Y b^2 at strain "
             f"{one['strain_at_strength']:.3g}",
             f"- wall time: formation {one['wall_seconds_formation']:.1f} s, elongation "
             f"{one['wall_seconds_elongation']:.1f} s ({one_wall:.1f} s with the report)", "",
             f"Sweep ({'quick: ' if quick else ''}{len(sw['cases'])} cases x {sw['replicates']} replicates, "
             f"{sweep_wall:.1f} s):", "",
             # the table only: the report's figure and snapshot links are relative to its own folder
             (out / "sweep" / "report.md").read_text().split("\n", 2)[2].split("![curves]")[0]]
    if not quick:
        t0 = time.perf_counter()
        try:
            big = run_scene(parse_scene(tomllib.loads(SHEET.read_text())), out / "sheet")
        except Exception as e:    # the pressed sheet may still give out (a joint or a grip): say where
            big = None
            lines += ["", f"Study-size sheet `benchmarks/handsheet_sheet.toml` failed after "
                      f"{time.perf_counter() - t0:.0f} s: {str(e).splitlines()[0]}"]
    if not quick and big is not None:
        lines += ["", f"Study-size sheet `benchmarks/handsheet_sheet.toml` ({big['n_fibers']} fibers, r_p "
                  f"{big['aspect_ratio']:g}): phi = {big['phi']:.4f}, {big['thickness_diameters']:.1f} diameters, "
                  f"{big['contacts_per_fiber']:.2f} contacts per fiber, load {big['load']:.4g}, trials (M, phi): "
                  + ", ".join(f"({t['load']:.4g}, {t['phi']:.4g})" for t in big["load_trials"])
                  + f"; modulus {big['modulus_EY']:.4g}, strength {big['strength_EY']:.4g} E_Y b^2 at strain "
                  f"{big['strain_at_strength']:.3g}; wall time formation {big['wall_seconds_formation']:.0f} s, "
                  f"elongation {big['wall_seconds_elongation']:.0f} s ({time.perf_counter() - t0:.0f} s in all)"]
    # the report links figures beside it
    figures = [shutil.copy(out / "run" / "handsheet-curve.png", Path(outdir) / "handsheet-curve.png"),
               shutil.copy(out / "sweep" / "curves.png", Path(outdir) / "handsheet-sweep-curves.png")]
    return dict(name="handsheet", results=dict(run=one, sweep=sw, phi_in_band=band, run_wall=one_wall,
                                               sweep_wall=sweep_wall),
                markdown="\n".join(lines), figures=[str(f) for f in figures])
