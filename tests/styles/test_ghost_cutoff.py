"""Whole fibers without a fiber-length ghost shell: one rank assembles each fiber from
its owned atoms by minimum images; on two ranks fix fiber/stokes raises a ghost cutoff
shorter than the fibers to what the solve needs.  Both take the same steps."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pyfiberlmp.datafile import Box, write_data
from pyfiberlmp.deck import Deck, Dynamics
from pyfiberlmp.fibers import JointType, from_rest_shape
from test_contact_lammps import dump_commands, read_dump, run_inprocess, run_ranks


@pytest.mark.mpi
def test_sheared_fibers_across_rank_and_periodic_boundaries_with_a_short_ghost_cutoff(tmp_path):
    import pyfiberlmp  # noqa: F401  (LD_LIBRARY_PATH for the children)
    helix = from_rest_shape(5, 1.0, 0.2, theta_eq=0.3, phi_eq=0.4)
    # one across the rank boundary x = 0, one across the periodic x and y boundaries
    fibers = [helix.transformed(Rotation.from_rotvec([0.3, 1.2, 0.1]), np.array([0.2, 0.5, -0.5])),
              helix.transformed(Rotation.from_rotvec([1.0, 0.4, -0.6]), np.array([6.5, 6.0, 3.0]))]
    data = write_data(tmp_path / "f.data", fibers, Box.cube(14.0, triclinic=True))
    # ghost cutoff 2: a fifth of the fibers' length of 10
    dyn = Dynamics(eta=1.0, dt=1e-2, ghost_cutoff=2.0, shear_rate=1.0, gravity=(0.0, 0.0, -1.0, 1.0))
    cmds = Deck(str(data), [JointType(1.0, 0.67, 0.3, 0.4)], dyn).setup_commands()
    run_inprocess(cmds + ["run 0"] + dump_commands(tmp_path / "start.dump"))
    out = run_ranks(tmp_path, cmds + ["run 40"])
    # the shear carries the second fiber by about 2.4 along x
    assert np.abs(out[1][:, 1:4] - read_dump(tmp_path / "start.dump")[:, 1:4]).max() > 1.0
    assert np.allclose(out[1], out[2], rtol=1e-10, atol=1e-10)
