"""One and two MPI ranks give the same trajectory, with fibers crossing the
rank boundary (moved by fix balance) and the sheared periodic boundaries through box flips."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from fiberlab import run_under_mpirun  # noqa: E402

HERE = Path(__file__).resolve().parent


def run(ranks: int, out: Path, nsteps: int) -> dict:
    run_under_mpirun(HERE.parent / "mpi_trajectory.py", ranks, str(out), str(nsteps), timeout=600)
    return dict(np.load(out / f"state-{ranks}.npz"))


@pytest.mark.mpi
def test_one_and_two_ranks_agree(tmp_path):
    a = run(1, tmp_path, 1000)
    b = run(2, tmp_path, 1000)
    assert a["flips"] >= 1
    # fix balance moved the boundary between the two ranks' sub-boxes off the middle
    assert np.abs(b["cut"] - 0.5).min() > 1e-3
    side = float(a["box"])
    d = a["x"] - b["x"]
    d -= side * np.round(d / side)     # same point of the periodic box (coarse: the box is tilted)
    assert np.abs(d).max() < 1e-8 * side
    assert np.abs(a["q"] - b["q"]).max() < 1e-8
