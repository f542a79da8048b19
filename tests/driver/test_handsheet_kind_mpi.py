"""The handsheet kind on 1 and 2 MPI ranks (handsheet_kind_mpi.py): its press and
its pull, with the gathers (segments, contacts) and the cut across the ranks, give
the same run to round-off."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from fiberlab import run_under_mpirun  # noqa: E402

HERE = Path(__file__).resolve().parent


def run(ranks: int, out: Path, implicit: bool) -> dict:
    run_under_mpirun(HERE / "handsheet_kind_mpi.py", ranks, str(out), *(["implicit"] if implicit else []))
    return dict(np.load(out / f"kind-{ranks}{'-implicit' if implicit else ''}.npz"))


@pytest.mark.mpi
@pytest.mark.parametrize("implicit", [False, True], ids=["explicit", "implicit"])
def test_one_and_two_ranks_press_and_pull_alike(tmp_path, implicit):
    """Also with implicit contacts, where the pull's grips are implicit too (pinned points
    in the contact iterations, pin forces solved again on the fibers' ranks)."""
    a, b = run(1, tmp_path, implicit), run(2, tmp_path, implicit)
    assert a["samples"][-1, 1] < a["samples"][0, 1] < 3.0      # the piston came down
    assert len(a["samples"]) == len(b["samples"]) and int(a["contacts"]) == int(b["contacts"])
    assert np.abs(a["samples"] - b["samples"]).max() < 1e-9
    assert np.abs(a["gaps"] - b["gaps"]).max() < 1e-9
    # the gathered orientations (positions: a fiber solved on one rank reaches the
    # owners of its other segments within the next step, so they are not compared)
    assert np.abs(a["q"] - b["q"]).max() < 1e-12
    assert float(a["cut_x"]) == float(b["cut_x"])
    assert np.all(a["pulled_contacts"] == b["pulled_contacts"])
    assert np.abs(a["tension"]).max() > 0
    assert np.abs(a["tension"] - b["tension"]).max() < 1e-8 * np.abs(a["tension"]).max()
    assert np.abs(a["strain"] - b["strain"]).max() < 1e-12
