"""Whole fibers without a fiber-length ghost shell: each fiber is gathered on the rank of
its first segment (one rank assembles it from its owned atoms), so the ghost cutoff only
needs the joints' partners on any number of ranks, and 1 and 2 ranks take the same steps (3 ranks:
benchmarks/bench_ranks.py)."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pyfiberlmp.datafile import Box, write_data
from pyfiberlmp.deck import Deck, Dynamics
from pyfiberlmp.fibers import JointType, from_rest_shape
from test_contact_lammps import dump_commands, read_dump, run_inprocess


def sheared_runs(tmp_path: Path, ranks: tuple[int, ...], steps: int = 40) -> tuple[dict, dict]:
    """Two helical fibers sheared for `steps` steps with a ghost cutoff of a fifth of their
    length: the final dumps (and the logs of the mpirun children) on one rank (in this
    process, key 0 the start state) and on each of `ranks` (slabs along x)."""
    import pyfiberlmp  # noqa: F401  (LD_LIBRARY_PATH for the children)
    helix = from_rest_shape(5, 1.0, 0.2, theta_eq=0.3, phi_eq=0.4)
    # one across the rank boundary x = 0, one across the periodic x and y boundaries; on 3
    # ranks (slabs 14/3 wide) each spans two or three subdomains
    fibers = [helix.transformed(Rotation.from_rotvec([0.3, 1.2, 0.1]), np.array([0.2, 0.5, -0.5])),
              helix.transformed(Rotation.from_rotvec([1.0, 0.4, -0.6]), np.array([6.5, 6.0, 3.0]))]
    data = write_data(tmp_path / "f.data", fibers, Box.cube(14.0, triclinic=True))
    # ghost cutoff 2: a fifth of the fibers' length of 10
    dyn = Dynamics(eta=1.0, dt=1e-2, ghost_cutoff=2.0, shear_rate=1.0, gravity=(0.0, 0.0, -1.0, 1.0))
    cmds = Deck(str(data), [JointType(1.0, 0.67, 0.3, 0.4)], dyn).setup_commands()
    # one rank in this process, with the start state on the way (a split run takes the same steps)
    run_inprocess(cmds + ["run 0"] + dump_commands(tmp_path / "start.dump") + [f"run {steps}"]
                  + dump_commands(tmp_path / "np1.dump"))
    bindir = Path(sys.executable).parent
    out, logs = {0: read_dump(tmp_path / "start.dump"), 1: read_dump(tmp_path / "np1.dump")}, {}
    for n in ranks:
        deck, dump, log = (tmp_path / f"{name}{n}" for name in ("in.np", "np.dump", "log.np"))
        deck.write_text("\n".join([f"processors {n} 1 1", *cmds, f"run {steps}", *dump_commands(dump)]) + "\n")
        subprocess.run([str(bindir / "mpirun"), "-np", str(n), str(bindir / "lmp"), "-in", str(deck),
                        "-log", str(log), "-screen", "none"], check=True, cwd=tmp_path, timeout=120)
        out[n], logs[n] = read_dump(dump), log.read_text()
    return out, logs


def check_ranks_agree(out: dict, logs: dict) -> None:
    for ranks in logs:
        assert np.allclose(out[1], out[ranks], rtol=1e-10, atol=1e-10)
        # the ghost shell is the joints' partners', 2.1 hl + 2 skin (hl = 1, skin 0.1), not a fiber's length
        cut = float(re.search(r"ghost cutoff ([0-9.]+) \(the joints' partners\)", logs[ranks]).group(1))
        assert cut == pytest.approx(2.1 * 1.0 + 2 * 0.1)
        # the fibers crossed ranks: segments travelled to the solving ranks and back every step
        messages = float(re.search(r"fiber gather per step and rank: ([0-9.eE+-]+) messages", logs[ranks]).group(1))
        assert messages > 0


@pytest.mark.mpi
def test_sheared_fibers_across_rank_and_periodic_boundaries_with_a_short_ghost_cutoff(tmp_path):
    # 2 ranks here; 3 ranks (a slab's two neighbours distinct; ~5 s on two loaded cores, the
    # ranks outnumbering them) in benchmarks/bench_ranks.py, with the same check
    out, logs = sheared_runs(tmp_path, (2,))
    # the shear carries the second fiber by about 2.4 along x
    assert np.abs(out[1][:, 1:4] - out[0][:, 1:4]).max() > 1.0
    check_ranks_agree(out, logs)
