"""Where a run is split does not change the trajectory (the driver runs from checkpoint
to checkpoint and resumes from restart files): a dense sheared system with frictional
contacts and fibers across the tilted boundaries, run as one run of 502 steps, as 251 +
251, as 251 + 251 'pre no' and through a restart file, on 1 and 2 ranks, with explicit
and with implicit contacts (tests/split_trajectory.py); the box flips twice, the first
time on the step after the split.  Before the fix the in-run step saw the box
tilt of the previous step (fix deform sets it in end_of_step) and a setup the current
one, and a setup turned sliding contacts to sticking ones: N + N was 2e-4 off in
position after 40 steps; 'pre no' kept fix deform's start of the previous run.  With
implicit contacts a setup solved the last step again from the springs that step had
ended with, adding its slip twice (1e-5 off after 251 steps), until the history kept
the step's starting spring beside them."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pyfiberlmp

HERE = Path(__file__).resolve().parent
SCRIPT = HERE.parent / "split_trajectory.py"


def run(ranks: int, out: Path, nsteps: int, scheme: str) -> dict:
    mpirun = Path(sys.executable).parent / "mpirun"
    cmd = ([str(mpirun), "-np", str(ranks)] if ranks > 1 else []) + [sys.executable, str(SCRIPT), str(out),
                                                                     str(nsteps), scheme]
    subprocess.run(cmd, check=True, timeout=600, capture_output=True)
    return dict(np.load(out / f"split-{scheme}-{ranks}.npz"))


def assert_same(s: dict) -> None:
    for name in ("split", "pre_no", "restart"):
        np.testing.assert_allclose(s[f"{name}_x"], s["one_x"], rtol=0, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(s[f"{name}_q"], s["one_q"], rtol=0, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(s[f"{name}_stress"], s["one_stress"], rtol=0,
                                   atol=1e-12 * np.abs(s["one_stress"]).max(), err_msg=name)


@pytest.mark.parametrize("scheme", ["explicit", "implicit"])
def test_split_runs_equal_one_run(tmp_path, scheme):
    assert_same(run(1, tmp_path, 502, scheme))


@pytest.mark.mpi
@pytest.mark.parametrize("scheme", ["explicit", "implicit"])
def test_split_runs_equal_one_run_on_two_ranks(tmp_path, scheme):
    assert_same(run(2, tmp_path, 502, scheme))


def test_pre_no_after_run_0_is_refused(tmp_path):
    """After 'run 0' the setup solved the first step without the flow (fix deform
    sets its rate only for a run with steps): 'run N pre no' is refused."""
    sys.path.insert(0, str(SCRIPT.parent))
    import split_trajectory
    from pyfiberlmp.datafile import Box, write_data
    data = tmp_path / "split.data"
    write_data(data, split_trajectory.fibers(), Box.cube(split_trajectory.SIDE, triclinic=True))
    lmp = pyfiberlmp.lammps_instance()
    try:
        lmp.commands_list(split_trajectory.commands(str(data)) + ["run 0"])
        with pytest.raises(Exception, match=r"fix fiber/stokes: 'run N pre no' after 'run 0'.*pre yes"):
            lmp.command("run 5 pre no")
    finally:
        lmp.close()
