"""Invalid input to the fiber styles is a LAMMPS error naming the style and the fix."""
import re

import numpy as np
import pytest

import pyfiberlmp
from fiberlab import make_lammps, state
from pyfiberlmp.datafile import Box
from pyfiberlmp.deck import Dynamics
from pyfiberlmp.fibers import Fiber, JointType, from_rest_shape, straight
from scipy.spatial.transform import Rotation

DYN = Dynamics(eta=1.0, dt=1e-3, ghost_cutoff=6.5)


def fiber_system(tmp_path, fibers=None, dynamics=DYN, extra=()):
    return make_lammps(tmp_path, fibers or [straight(3, 1.0, 0.2)], [JointType(1.0, 0.67)], dynamics,
                       Box.cube(14.0), extra=list(extra))


@pytest.mark.parametrize("command,message", [
    ("bond_coeff 1 1.0 0.5", "bond_style fiber: bond_coeff needs 5 values"),
    ("bond_coeff 1 -1.0 0.5 0 0", "bond_style fiber: kb and kt must be > 0"),
    ("bond_coeff 1 1.0 0.0 0 0", "bond_style fiber: kb and kt must be > 0"),
    ("bond_coeff 1 1.0 0.5 4.0 0", "bond_style fiber: theta_eq must be in [0, pi)"),
    ("fix bad all fiber/stokes -1.0", "fix fiber/stokes: viscosity eta0 must be > 0"),
    ("fix bad all fiber/stokes", "fix fiber/stokes: expected"),
    ("fix bad all fiber/stokes 1.0 gravity 0 0", "fix fiber/stokes: keyword 'gravity' needs 4"),
    ("fix bad all fiber/stokes 1.0 wobble 1", "fix fiber/stokes: unknown keyword 'wobble'"),
    ("fix bad all fiber/stokes 1.0 frozen nogroup", "fix fiber/stokes: frozen group 'nogroup' does not exist"),
    ("fix bad all fiber/stokes 1.0 semiaxis 0", "fix fiber/stokes: semiaxis"),
])
def test_invalid_arguments(tmp_path, command, message):
    lmp = fiber_system(tmp_path)
    with pytest.raises(Exception, match=re.escape(message)):
        lmp.command(command)


def test_missing_bond_coefficients(tmp_path):
    lmp = pyfiberlmp.lammps_instance()
    from pyfiberlmp.datafile import write_data
    from pyfiberlmp.deck import Deck
    write_data(tmp_path / "f.data", [straight(3, 1.0, 0.2)], Box.cube(14.0))
    cmds = [c for c in Deck(str(tmp_path / "f.data"), [JointType(1.0, 0.67)], DYN).setup_commands()
            if not c.startswith("bond_coeff")]
    lmp.commands_list(cmds)
    with pytest.raises(Exception, match="bond_style fiber: no bond_coeff for bond type 1"):
        lmp.command("run 0")


def test_wrong_atom_style():
    lmp = pyfiberlmp.lammps_instance()
    lmp.commands_list(["atom_style sphere", "region box block 0 4 0 4 0 4", "create_box 1 box",
                       "create_atoms 1 single 1 1 1", "fix dyn all fiber/stokes 1.0"])
    with pytest.raises(Exception, match="fix fiber/stokes requires atom_style bpm/sphere"):
        lmp.command("run 0")


def test_non_positive_sizes(tmp_path):
    f = straight(3, 1.0, 0.2)
    bad = Fiber(f.centres, f.quats, np.array([1.0, 0.0, 1.0]), f.radius)
    lmp = fiber_system(tmp_path, [bad])
    with pytest.raises(Exception, match="fix fiber/stokes: segments need radius b > 0"):
        lmp.command("run 0")


def test_fiber_longer_than_ghost_cutoff_runs_on_one_rank(tmp_path):
    # one rank assembles a fiber from its owned atoms (minimum images): a helical fiber
    # of length 10 across the periodic boundary of the 14 box, sedimenting (it turns
    # and drifts, every joint loaded), moves as it does with a ghost shell longer than
    # the fiber, in which its whole images are present
    helix = from_rest_shape(5, 1.0, 0.2, theta_eq=0.3, phi_eq=0.4)
    fiber = helix.transformed(Rotation.from_rotvec([0.3, 1.2, 0.1]), np.array([6.0, 0.5, -0.5]))
    out = []
    for cut in (4.0, 12.0):
        dyn = Dynamics(eta=1.0, dt=1e-2, ghost_cutoff=cut, gravity=(0.0, 0.0, -1.0, 1.0))
        lmp = fiber_system(tmp_path / str(cut), [fiber], dyn)
        lmp.command("run 100")
        x, q = state(lmp)
        out.append(np.hstack([x, q]))
        lmp.close()
    assert np.allclose(out[0], out[1], rtol=0, atol=1e-12)


def test_missing_segment_properties(tmp_path):
    lmp = fiber_system(tmp_path)
    lmp.command("unfix dyn")
    lmp.command("unfix Segments")
    lmp.command("fix dyn all fiber/stokes 1.0")
    with pytest.raises(Exception, match="fix fiber/stokes needs per-atom segment half-lengths"):
        lmp.command("run 0")


def test_nan_stops_the_run_with_step_and_fiber(tmp_path):
    lmp = fiber_system(tmp_path)
    lmp.command("run 2")
    lmp.numpy.extract_atom("quat")[1] = [np.nan, 0.0, 0.0, 0.0]
    with pytest.raises(Exception, match=r"fix fiber/stokes: fiber 1 blew up .* at step 2; reduce the time step"):
        lmp.command("run 1")


def test_force_fix_after_the_integrator(tmp_path):
    lmp = fiber_system(tmp_path)
    lmp.command("fix push all addforce 1.0 0.0 0.0")
    with pytest.raises(Exception, match="fix fiber/stokes must be defined after fix push"):
        lmp.command("run 0")
