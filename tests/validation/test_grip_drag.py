"""fix fiber/grip in a network without contacts, its drive explicit (a force) or
implicit (the points pinned in fix fiber/stokes's step): at steady state the grips
pull the gripped fibers through the still fluid, so the grip force is their
drag, sum over segments of Z_t(p) u_p; at every step it is the force that
balances the drag of the fibers it holds.  The implicit grip holds its points on
their paths exactly at any step, where the explicit drive lags; both pull alike
as the step falls."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest
from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import pyfiberlmp  # noqa: E402
from fiberlab import make_lammps  # noqa: E402
from pyfiberlmp.datafile import Box  # noqa: E402
from pyfiberlmp.deck import Dynamics  # noqa: E402
from pyfiberlmp.fibers import JointType, from_rest_shape, straight  # noqa: E402
from pyfiberlmp.model import SegmentDrag  # noqa: E402
from pyfiberlmp.system import local_by_id  # noqa: E402

L_SEG, B, X, UP = 0.5, 0.05, 2.0, 0.05
BOX = Box.cube(12.0)
GRIP = f"fix grip all fiber/grip x {-X!r} {X!r} {UP!r}"
# the drive: explicit (the default) or implicit
DRIVES = pytest.mark.parametrize("drive", ["", " implicit yes"], ids=["explicit", "implicit"])


def vector(lmp, i: int) -> float:
    return lmp.extract_fix("grip", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, i)


def drag_forces(lmp, eta=1.0) -> np.ndarray:
    """Per segment Z_t(p) (v - u) with the fluid at rest: the force the
    segment's drag asks of the rest of the fiber and its grip."""
    v, q = local_by_id(lmp, "v"), local_by_id(lmp, "quat")
    hl, b = local_by_id(lmp, "d_hl"), local_by_id(lmp, "radius")
    p = Rotation.from_quat(q, scalar_first=True).apply([0.0, 0.0, 1.0])
    out = np.empty_like(v)
    for k in range(len(v)):
        z = SegmentDrag.of(eta, hl[k], b[k])
        pp = np.outer(p[k], p[k])
        out[k] = (z.zt_par * pp + z.zt_perp * (np.eye(3) - pp)) @ v[k]
    return out


@DRIVES
def test_axial_pull_is_the_axial_drag_of_the_gripped_fibers(tmp_path, drive):
    """Two straight fibers along x, each crossing one plane: at steady state each
    translates at its grip's velocity and the force is N zeta_par u_p."""
    n = 5
    fibers = [straight(n, L_SEG, B, direction=(1.0, 0.0, 0.0), centre=(X + 0.3, 1.0, 0.0)),
              straight(n, L_SEG, B, direction=(1.0, 0.0, 0.0), centre=(-X - 0.4, -1.0, 0.5))]
    lmp = make_lammps(tmp_path, fibers, [JointType(1.0, 0.67)], Dynamics(eta=1.0, dt=0.05, ghost_cutoff=6.0),
                      BOX, forces=[GRIP + drive])
    lmp.command("run 150")
    zp = SegmentDrag.of(1.0, L_SEG, B).zt_par
    T, f_plus, f_minus, sep, n_plus, n_minus = (vector(lmp, i) for i in range(6))
    assert (n_plus, n_minus) == (1.0, 1.0)
    assert f_plus == pytest.approx(n * zp * UP, rel=1e-9)
    assert f_minus == pytest.approx(-n * zp * UP, rel=1e-9)
    assert T == pytest.approx(n * zp * UP, rel=1e-9)
    assert sep == pytest.approx(2 * X + 2 * 150 * 0.05 * UP, rel=1e-14)
    v = local_by_id(lmp, "v")
    assert v[:n] == pytest.approx(np.array([[UP, 0, 0]] * n), rel=1e-9, abs=1e-12)
    assert v[n:] == pytest.approx(np.array([[-UP, 0, 0]] * n), rel=1e-9, abs=1e-12)


@DRIVES
def test_grip_follows_its_point_through_the_periodic_boundary(tmp_path, drive):
    """A rod gripped next to the periodic face x = 6 is carried through it: the
    target is compared by minimum image, so the pull stays the axial drag."""
    n = 3
    fibers = [straight(n, L_SEG, B, direction=(1.0, 0.0, 0.0), centre=(5.0 + 0.3, 1.0, 0.0)),
              straight(n, L_SEG, B, direction=(1.0, 0.0, 0.0), centre=(-X - 0.4, -1.0, 0.5))]
    lmp = make_lammps(tmp_path, fibers, [JointType(1.0, 0.67)], Dynamics(eta=1.0, dt=0.05, ghost_cutoff=6.0),
                      BOX, forces=[f"fix grip all fiber/grip x {-X!r} 5.0 {UP!r}{drive}"])
    lmp.command("run 600")      # the rod moves 1.5: its gripped segment crosses x = 6
    assert local_by_id(lmp, "x")[1, 0] < -5.0     # the gripped (middle) segment, wrapped
    zp = SegmentDrag.of(1.0, L_SEG, B).zt_par
    assert vector(lmp, 1) == pytest.approx(n * zp * UP, rel=1e-9)
    assert local_by_id(lmp, "v")[:n] == pytest.approx(np.array([[UP, 0, 0]] * n), rel=1e-9, abs=1e-12)


@DRIVES
@pytest.mark.parametrize("angle", [0.0, 0.4, 1.1])
def test_tilted_segment_pulled_at_its_centre_has_its_own_drag(tmp_path, angle, drive):
    """Single-segment fibers centred on the planes, tilted by angle from x in
    the xy plane: pulled at the centre they translate at +-u_p without turning,
    and the force along x is (zeta_par cos^2 + zeta_perp sin^2) u_p."""
    d = (np.cos(angle), np.sin(angle), 0.0)
    fibers = [straight(1, L_SEG, B, direction=d, centre=(X, 0.5, 0.0)),
              straight(1, L_SEG, B, direction=d, centre=(-X, -0.5, 0.0))]
    lmp = make_lammps(tmp_path, fibers, [JointType(1.0, 0.67)], Dynamics(eta=1.0, dt=0.05, ghost_cutoff=6.0),
                      BOX, forces=[GRIP + drive])
    lmp.command("run 20")
    z = SegmentDrag.of(1.0, L_SEG, B)
    fx = (z.zt_par * np.cos(angle) ** 2 + z.zt_perp * np.sin(angle) ** 2) * UP
    assert vector(lmp, 1) == pytest.approx(fx, rel=1e-12)
    assert vector(lmp, 2) == pytest.approx(-fx, rel=1e-12)
    assert local_by_id(lmp, "v") == pytest.approx(np.array([[UP, 0, 0], [-UP, 0, 0]]), abs=1e-14)
    assert np.abs(local_by_id(lmp, "omega")).max() < 1e-14


def network(tmp_path, dt, drive, stiffness=1.0):
    """Random flexible fibers, some crossing a plane (order 1), set up; with the gripped
    segments (index, side, axial coordinate of the point, the point) of the start."""
    rng = np.random.default_rng(4)
    fibers = []
    for k in range(8):
        f = from_rest_shape(4, L_SEG, B, theta_eq=0.2, phi_eq=0.1)
        centre = np.array([[-X, X, 0.0][k % 3] + rng.uniform(-0.3, 0.3), rng.uniform(-5, 5), rng.uniform(-5, 5)])
        fibers.append(f.transformed(Rotation.random(random_state=rng), centre - f.centres.mean(axis=0)))
    lmp = make_lammps(tmp_path, fibers, [JointType(stiffness, 0.67, 0.2, 0.1)],
                      Dynamics(eta=1.0, dt=dt, ghost_cutoff=6.0, order=1), BOX, forces=[GRIP + drive])
    lmp.command("run 0")    # the orientations are read into atom->quat at init
    x, hl = local_by_id(lmp, "x"), local_by_id(lmp, "d_hl")
    p = Rotation.from_quat(local_by_id(lmp, "quat"), scalar_first=True).apply([0.0, 0.0, 1.0])
    held = [(i, side, (side * X - x[i, 0]) / p[i, 0], x[i] + (side * X - x[i, 0]) / p[i, 0] * p[i])
            for i in range(len(x)) for side in (-1, 1) if abs(x[i, 0] - side * X) < hl[i] * abs(p[i, 0])]
    return lmp, held


@DRIVES
def test_grip_force_balances_the_drag_of_the_gripped_fibers_at_every_output(tmp_path, drive):
    """Random flexible fibers, some crossing a plane: at every output, during the
    start-up as well, the force of each side's grips equals the summed drag of
    the fibers they hold (first-order steps: the drag of the step is that of
    the configuration at its start, as the velocities are)."""
    lmp, _ = network(tmp_path, 0.02, drive)
    mol = local_by_id(lmp, "molecule").astype(int)
    n_fibers = int(mol.max())
    # which plane each fiber crosses: its segments' axes straddle it
    x0, hl = local_by_id(lmp, "x"), local_by_id(lmp, "d_hl")
    px = Rotation.from_quat(local_by_id(lmp, "quat"), scalar_first=True).apply([0.0, 0.0, 1.0])[:, 0]
    reach = hl * np.abs(px)
    sides = []
    for m in range(1, n_fibers + 1):
        held = [s for s in (-1, 1) if np.any(np.abs(x0[mol == m, 0] - s * X) < reach[mol == m])]
        assert len(held) <= 1
        sides.append(held[0] if held else 0)
    sides = np.array(sides)
    assert (sides > 0).any() and (sides < 0).any() and (sides == 0).any()
    for _ in range(6):
        lmp.command("run 10")
        drag = drag_forces(lmp)
        per_fiber = np.array([drag[mol == m, 0].sum() for m in range(1, n_fibers + 1)])
        scale = np.abs(per_fiber).max()
        assert vector(lmp, 1) == pytest.approx(per_fiber[sides > 0].sum(), abs=1e-10 * scale)
        assert vector(lmp, 2) == pytest.approx(per_fiber[sides < 0].sum(), abs=1e-10 * scale)
        # fibers held by no grip feel no force at all
        assert np.abs(per_fiber[sides == 0]).max() < 1e-12 * scale


def path_error(lmp, held, t):
    """The gripped points' largest distance from their paths, point + side u_p t x."""
    x = local_by_id(lmp, "x")
    p = Rotation.from_quat(local_by_id(lmp, "quat"), scalar_first=True).apply([0.0, 0.0, 1.0])
    return max(np.linalg.norm(x[i] + s * p[i] - a - [side * UP * t, 0.0, 0.0]) for i, side, s, a in held)


@pytest.mark.parametrize("stiffness", [1.0, 100.0])
def test_implicit_grip_holds_its_points_on_their_paths_at_a_large_step(tmp_path, stiffness):
    """At dt 0.5 (a grip travels half a radius a step) the pinned points sit on their
    paths to round-off at every output; the explicit drive's points lag by more than
    a step's travel."""
    dt, travel = 0.5, 0.5 * UP
    lmp, held = network(tmp_path / "implicit", dt, " implicit yes", stiffness)
    assert len(held) >= 4
    for k in range(1, 5):
        lmp.command("run 5")
        assert path_error(lmp, held, 5 * k * dt) < 1e-13
    lag, held = network(tmp_path / "explicit", dt, "", stiffness)
    lag.command("run 20")
    assert path_error(lag, held, 20 * dt) > travel


def test_pull_converges_to_the_explicit_drive_as_the_step_falls(tmp_path):
    """The tensile force at t = 2 of the two drives at dt 0.05, 0.025, 0.0125: both are
    first order in dt, the explicit one with its lag (about u_p dt at the points), so
    their difference halves with the step; the implicit one moves 20 times less."""
    gaps, implicit = [], []
    for dt in (0.05, 0.025, 0.0125):
        t = []
        for drive in ("", " implicit yes"):
            lmp, _ = network(tmp_path / f"{dt}-{len(t)}", dt, drive)
            lmp.command(f"run {round(2.0 / dt)}")
            t.append(vector(lmp, 0))
        gaps.append(t[1] - t[0])
        implicit.append(t[1])
    assert gaps[0] > 0.0
    assert gaps[0] / gaps[1] == pytest.approx(2.0, rel=0.05)
    assert gaps[1] / gaps[2] == pytest.approx(2.0, rel=0.05)
    assert abs(implicit[1] - implicit[0]) < gaps[0] / 20


@DRIVES
def test_restart_continues_a_tensile_run_exactly(tmp_path, drive):
    fibers = [straight(5, L_SEG, B, direction=(1.0, 0.4, 0.1), centre=(X + 0.2, 1.0, 0.0)),
              straight(5, L_SEG, B, direction=(1.0, -0.3, 0.2), centre=(-X, -1.0, 0.5))]
    dyn = Dynamics(eta=1.0, dt=0.05, ghost_cutoff=6.0)
    lmp = make_lammps(tmp_path, fibers, [JointType(1.0, 0.67)], dyn, BOX, forces=[GRIP + drive])
    lmp.command("run 50")
    lmp.command(f"write_restart {tmp_path}/grip.restart")
    lmp.command("run 50")
    x_ref, t_ref, sep_ref = local_by_id(lmp, "x"), vector(lmp, 0), vector(lmp, 3)
    lmp.close()
    cont = pyfiberlmp.lammps_instance()
    cont.commands_list([
        f"read_restart {tmp_path}/grip.restart",
        "fix Segments all property/atom d_hl d_qw d_qx d_qy d_qz ghost yes",
        "comm_modify vel yes cutoff 6.0",
        GRIP + drive,
        "fix dyn all fiber/stokes 1.0",
        "run 50",
    ])
    assert np.abs(local_by_id(cont, "x") - x_ref).max() <= 1e-12
    assert vector(cont, 0) == pytest.approx(t_ref, rel=1e-12)
    assert vector(cont, 3) == pytest.approx(sep_ref, rel=1e-14)


@pytest.mark.parametrize("args,message", [
    ("x -2.0 2.0", "fix fiber/grip bad: expected 'fix ID group fiber/grip x|y|z X1 X2 u_p [implicit yes|no]'"),
    ("x -2.0 2.0 0.1 implicit", "fix fiber/grip bad: expected 'fix ID group fiber/grip x|y|z X1 X2 u_p [implicit"),
    ("x -2.0 2.0 0.1 pin yes", "fix fiber/grip bad: unknown keyword 'pin' (known: implicit)"),
    ("w -2.0 2.0 0.1", "fix fiber/grip bad: direction must be x, y or z, got 'w'"),
    ("x 2.0 -2.0 0.1", "fix fiber/grip bad: needs X1 < X2"),
    ("x -2.0 8.0 0.1", "fix fiber/grip bad: planes -2 8 outside the box"),
])
def test_bad_grip_arguments(tmp_path, args, message):
    lmp = make_lammps(tmp_path, [straight(2, L_SEG, B)], [JointType(1.0, 0.67)],
                      Dynamics(eta=1.0, dt=0.05, ghost_cutoff=6.0), BOX)
    with pytest.raises(Exception, match=re.escape(message)):
        lmp.command(f"fix bad all fiber/grip {args}")


def test_no_segment_at_a_grip_plane(tmp_path):
    lmp = make_lammps(tmp_path, [straight(3, L_SEG, B, centre=(X + 0.2, 0.0, 0.0))], [JointType(1.0, 0.67)],
                      Dynamics(eta=1.0, dt=0.05, ghost_cutoff=6.0), BOX, forces=[GRIP])
    with pytest.raises(Exception, match=re.escape("fix fiber/grip grip: no segment of group all crosses the "
                                                  "plane x = -2")):
        lmp.command("run 0")


def test_implicit_grip_refuses_a_fiber_across_both_planes(tmp_path):
    """A straight fiber 5 long across planes 4 apart: pinned at both, its points could
    not move apart (the explicit drive lets them lag)."""
    fibers = [straight(5, L_SEG, B, direction=(1.0, 0.0, 0.0), centre=(0.1, 1.0, 0.0))]
    lmp = make_lammps(tmp_path, fibers, [JointType(1.0, 0.67)], Dynamics(eta=1.0, dt=0.05, ghost_cutoff=6.0),
                      BOX, forces=[GRIP + " implicit yes"])
    with pytest.raises(Exception, match=re.escape("fix fiber/grip grip: fiber 1 crosses both planes; with "
                                                  "'implicit yes' its points could not move apart")):
        lmp.command("run 0")


def test_implicit_grip_needs_fix_fiber_stokes_after_it(tmp_path):
    """Its pins must be known when fix fiber/stokes's setup solves the first step."""
    fibers = [straight(3, L_SEG, B, direction=(1.0, 0.0, 0.0), centre=(X + 0.2, 0.0, 0.0)),
              straight(3, L_SEG, B, direction=(1.0, 0.0, 0.0), centre=(-X - 0.2, 1.0, 0.0))]
    lmp = make_lammps(tmp_path, fibers, [JointType(1.0, 0.67)], Dynamics(eta=1.0, dt=0.05, ghost_cutoff=6.0), BOX)
    lmp.command(GRIP + " implicit yes")
    with pytest.raises(Exception, match=re.escape("fix fiber/grip grip: 'implicit yes' needs fix fiber/stokes dyn "
                                                  "defined after it")):
        lmp.command("run 0")
