"""A pressing and pulling run (walls with friction, piston, contacts with
friction, the cut of the cell, grips), with segments moving between the ranks,
gives the same trajectory on 1 and 2 MPI ranks."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from fiberlab import run_under_mpirun  # noqa: E402

HERE = Path(__file__).resolve().parent


def run(ranks: int, out: Path, implicit: bool) -> dict:
    run_under_mpirun(HERE / "handsheet_mpi.py", ranks, str(out), *(["implicit"] if implicit else []))
    return dict(np.load(out / f"state-{ranks}{'-implicit' if implicit else ''}.npz"))


@pytest.mark.mpi
@pytest.mark.parametrize("implicit", [False, True])
def test_one_and_two_ranks_agree(tmp_path, implicit):
    """Also with implicit walls, whose stiffness fix fiber/stokes takes for ghost
    images of segments too, the piston's Newton step summed over the ranks, and
    implicit grips (pins gathered with the fibers, pin forces returned to the owners)."""
    a, b = run(1, tmp_path, implicit), run(2, tmp_path, implicit)
    assert min(b["owned"]) > 0                        # both ranks hold segments
    assert int(b["moved"]) > 0                        # and segments moved between them
    assert float(a["zp"]) < 1.0                       # the piston came down
    assert float(a["tension"]) != 0.0
    assert a["cut"][1] > 0 and np.all(a["cut"] == b["cut"])      # the same cut of the cell (x_c, segments gripped)
    assert abs(float(a["zp"]) - float(b["zp"])) < 1e-10
    assert abs(float(a["tension"]) - float(b["tension"])) < 1e-8 * abs(float(a["tension"]))
    d = a["x"] - b["x"]
    d -= 6.0 * np.round(d / 6.0)                      # same point of the periodic x, y
    assert np.abs(d).max() < 1e-9
    assert np.abs(a["q"] - b["q"]).max() < 1e-9
