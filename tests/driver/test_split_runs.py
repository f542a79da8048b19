"""Where a run is split, and how often it writes outputs, do not change the trajectory.

Measured before the fix: in shear, a LAMMPS run's setup moved the segments of fibers
that cross the tilted y boundary: 6 runs of 3 steps against one of 18 left segments up to
5.6e-7 apart; `run 9` + `run 9 pre no` put segments 0.011 off.  During a run fix
fiber/stokes solved each step with the box tilt of the previous step (fix deform sets it
in end_of_step, after final_integrate), at setup with the current one; `pre no` kept fix
deform's start and stop of the previous run.  Now fix fiber/stokes has fix deform set the
box of the step in post_integrate and sets fix deform up for a run without setup: both
splits equal one run to 1e-15 (tests/styles/test_split_runs_style.py adds frictional
contacts, restarts, box flips and 2 ranks).  The driver runs LAMMPS from checkpoint to
checkpoint only (deck.Program.runs).
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import pyfiberlmp
from pyfiberlmp.results import read_dump
from pyfiberlmp.runner import run_python
from pyfiberlmp.scenes import load_scene
from pyfiberlmp.scenes.shear import write_folder

INPUTS = Path(__file__).resolve().parents[2] / "inputs"


def scene(output_every: float, **run):
    """floc_helix: 20 fibers in a box of 1.5 L, 150 steps of 0.002."""
    return load_scene(INPUTS / "floc_helix.toml", {
        "suspension": {"nL3": 6.0, "box": [1.5, 1.5, 1.5]},
        "run": {"strain": 0.3, "dt": 0.002, "output_every": output_every, "dump_every": 0.0,
                "checkpoint_every": 0.0, **run}})


def final_state(folder: Path, name: str) -> np.ndarray:
    c = read_dump(folder / f"{name}.final.dump")[-1].columns
    return np.column_stack([c[k] for k in ("x", "y", "z", "d_qw", "d_qx", "d_qy", "d_qz")])


def test_output_interval_does_not_change_the_trajectory(tmp_path):
    """Outputs every 0.02 or every 0.1 strain: the same final state (on main each output
    was a LAMMPS run of its own, and each run's setup moved the fibers across the y
    boundary)."""
    states = []
    for every in (0.02, 0.1):
        sc = scene(every)
        build = sc.build()
        files = write_folder(build, tmp_path / f"every-{every}")
        run_python(files, build.program, quiet=True)
        states.append(final_state(files.out, sc.scene.name))
    np.testing.assert_allclose(states[0], states[1], rtol=0, atol=1e-13)


def positions(split: tuple[int, ...], pre_no: bool = False, shear: bool = True) -> np.ndarray:
    """Positions after runs of ``split`` steps from the same start (the second and later
    with ``pre no`` if asked), by atom ID, x unwrapped from the tilt."""
    sc = scene(0.02)
    build = sc.build()
    write_folder(build, Path.cwd())
    deck = build.program.deck
    if not shear:
        deck = dataclasses.replace(deck, dynamics=dataclasses.replace(deck.dynamics, shear_rate=0.0))
    lmp = pyfiberlmp.lammps_instance()
    try:
        lmp.commands_list(deck.setup_commands())
        for k, n in enumerate(split):
            lmp.command(f"run {n}" + (" pre no" if pre_no and k else ""))
        x = np.array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
        image = np.array(lmp.gather_atoms("image", 0, 1))
        lo, hi, xy, yz, xz, *_ = lmp.extract_box()
    finally:
        lmp.close()
    # unwrap: image flags as LAMMPS packs them (10 bits each, offset 512)
    ix, iy, iz = (image & 1023) - 512, (image >> 10 & 1023) - 512, (image >> 20) - 512
    L = np.array(hi) - np.array(lo)
    return x + np.column_stack([ix * L[0] + iy * xy + iz * xz, iy * L[1] + iz * yz, iz * L[2]])


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)


def test_split_without_shear_equals_one_run(in_tmp):
    np.testing.assert_allclose(positions((3, 3, 3, 3, 3, 3), shear=False), positions((18,), shear=False),
                               rtol=0, atol=1e-14)


def test_split_in_shear_equals_one_run(in_tmp):
    np.testing.assert_allclose(positions((3, 3, 3, 3, 3, 3)), positions((18,)), rtol=0, atol=1e-12)


def test_split_with_pre_no_equals_one_run(in_tmp):
    np.testing.assert_allclose(positions((9, 9), pre_no=True), positions((18,)), rtol=0, atol=1e-12)
