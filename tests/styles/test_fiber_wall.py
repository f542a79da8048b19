"""fix fiber/wall: a piston pressing fibers onto a screen, the plug flow it
drives through fix fiber/stokes, friction at the wall, restart, bad input."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest
from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import pyfiberlmp  # noqa: E402
from handsheet_lab import LAW, LAW_TEXT, bounded_lammps, layered_fibers, segment_gaps, wall_force  # noqa: E402
from pyfiberlmp.datafile import Box  # noqa: E402
from pyfiberlmp.deck import Contacts, Dynamics  # noqa: E402
from pyfiberlmp.fibers import JointType, straight  # noqa: E402
from pyfiberlmp.model import SegmentDrag  # noqa: E402
from pyfiberlmp.system import local_by_id  # noqa: E402

L_SEG, B = 0.5, 0.05
BOX = Box((-3.0, -3.0, -0.5), (3.0, 3.0, 6.0))
JT = [JointType(1.0, 0.67)]
W, ZETA = 2.0, 20.0


def vector(lmp, fix: str, i: int) -> float:
    return lmp.extract_fix(fix, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, i)


def press(tmp_path, fibers, z_piston, dt=0.01, piston=f"piston {W!r} {ZETA!r}", screen_extra="", implicit=False,
          scheme="explicit", **dyn):
    walls = " implicit yes" if implicit else ""
    forces = [f"fix screen all fiber/wall zlo 0.0 {LAW_TEXT} {screen_extra}{walls}",
              f"fix piston all fiber/wall zhi {z_piston!r} {LAW_TEXT} {piston}{walls}"]
    return bounded_lammps(tmp_path, fibers, JT, Dynamics(eta=1.0, dt=dt, ghost_cutoff=5.0, **dyn), BOX, forces,
                          contacts=Contacts(*LAW, scheme=scheme))


def gaps(lmp, z_plane, above):
    return segment_gaps(local_by_id(lmp, "x"), local_by_id(lmp, "quat"), local_by_id(lmp, "d_hl"),
                        local_by_id(lmp, "radius"), z_plane, above)


def cap_gaps(lmp, z_plane):
    """Gaps of both caps of every segment to the piston plane z = z_plane (segments below)."""
    from scipy.spatial.transform import Rotation
    x, hl, b = local_by_id(lmp, "x"), local_by_id(lmp, "d_hl"), local_by_id(lmp, "radius")
    pz = Rotation.from_quat(local_by_id(lmp, "quat"), scalar_first=True).apply([0.0, 0.0, 1.0])[:, 2]
    return np.concatenate([z_plane - (x[:, 2] + s * hl * pz) - b for s in (-1.0, 1.0)])


@pytest.mark.parametrize("drho,dt,implicit", [(0.0, 0.01, False), (2.0, 0.005, False), (0.0, 0.1, True),
                                              (2.0, 0.1, True)])
def test_piston_presses_fibers_onto_the_screen_and_comes_to_rest_under_its_load(tmp_path, drho, dt, implicit):
    """Six fibers fall with the plug flow (and their weight) onto the screen, the
    piston follows and comes to rest on them; no segment ever reaches through
    either plane, and at rest the load equals the push of the segments on the
    piston, computed here from their positions with the contact law, while the
    screen carries the load and the fibers' weight.  With implicit walls also at
    10 times the step, where the explicit piston (dt a W / zeta = 2) is unstable;
    there the fiber contacts are implicit too."""
    fibers = layered_fibers(6, 4, L_SEG, B, 6.0, 0.15, 0.2, seed=1, tilt=0.02)
    weight = drho * np.pi * B**2 * 2 * L_SEG * 24
    big = dt > 0.01
    lmp = press(tmp_path, fibers, 1.45, dt=dt, gravity=(0.0, 0.0, -1.0, drho) if drho else None, implicit=implicit,
                scheme="implicit" if big else "explicit", order=1 if big else 2)
    lowest = np.inf
    chunk = 10 if big else 100
    for _ in range(round(60 * 0.01 / dt) * 100 // chunk + (20 if drho else 0)):
        lmp.command(f"run {chunk} post no")
        zp = vector(lmp, "piston", 0)
        lowest = min(lowest, gaps(lmp, 0.0, True).min(), gaps(lmp, zp, False).min())
        assert lowest > 0.0
    zp, vp, push = (vector(lmp, "piston", i) for i in range(3))
    assert zp < 0.5                                   # it came down onto the pile
    assert abs(vp) < 1e-3 * W / ZETA                  # and rests
    ours = wall_force(cap_gaps(lmp, zp)).sum()
    assert push == pytest.approx(ours, rel=1e-12)
    assert ours == pytest.approx(W, rel=0.01)
    # everything rests: the screen carries the load and the weight
    assert vector(lmp, "screen", 2) == pytest.approx(W + weight, rel=0.01)


def test_plug_flow_is_the_piston_velocity_and_vanishes_when_held(tmp_path):
    """A fiber touching nothing moves with the plug flow: at the piston's
    velocity -W/zeta (the free fall of the piston) in z, and not at all when
    the piston is held."""
    fiber = [straight(4, L_SEG, B, direction=(1.0, 0.3, 0.2), centre=(0.0, 0.0, 2.5))]
    lmp = press(tmp_path / "moving", fiber, 5.0)
    lmp.command("run 20")
    assert vector(lmp, "piston", 1) == pytest.approx(-W / ZETA, rel=1e-14)
    assert local_by_id(lmp, "v") == pytest.approx(np.array([[0.0, 0.0, -W / ZETA]] * 4), abs=1e-14)
    assert vector(lmp, "piston", 0) == pytest.approx(5.0 - 20 * 0.01 * W / ZETA, rel=1e-14)
    lmp.close()
    held = press(tmp_path / "held", fiber, 5.0, piston="")
    held.command("run 20")
    assert vector(held, "piston", 1) == 0.0 and vector(held, "piston", 0) == 5.0
    assert np.abs(local_by_id(held, "v")).max() == 0.0


@pytest.mark.parametrize("drive,sticks,dt", [(0.5, True, None), (2.0, False, None), (0.5, True, 0.1),
                                             (2.0, False, 0.1)])
def test_friction_on_the_screen(tmp_path, drive, sticks, dt):
    """A straight fiber lying on the screen under its weight (fiber/stokes
    gravity) in a flow along its axis: below mu_s times the weight it sticks
    and does not creep; above, it slides with the kinetic force mu_k weight
    opposing the drag, v = u - mu_k w / zeta_par per segment.  With implicit
    walls (dt given) also at 10 times the step, where the sticking spring is
    implicit too."""
    mu_s, mu_k, kt = 0.4, 0.2, 50.0
    n_seg, drho, g = 4, 100.0, 1.0
    weight = drho * g * np.pi * B**2 * 2 * L_SEG                    # per segment
    zp = SegmentDrag.of(1.0, L_SEG, B).zt_par
    u = drive * mu_s * weight / zp                                   # drag of the fiber at rest: drive * mu_s * weight
    fiber = [straight(n_seg, L_SEG, B, direction=(1.0, 0.0, 0.0), centre=(0.0, 0.0, B + 0.02))]
    lmp = press(tmp_path, fiber, 5.0, dt=dt or 0.01, piston="", screen_extra=f"friction {mu_s!r} {mu_k!r} {kt!r}",
                flow=(u, 0.0, 0.0), gravity=(0.0, 0.0, -g, drho), implicit=dt is not None)
    steps = round(4.0 / (dt or 0.01))
    lmp.command(f"run {steps}")
    x0 = local_by_id(lmp, "x")
    lmp.command(f"run {steps // 4}")
    v = local_by_id(lmp, "v")
    assert vector(lmp, "screen", 2) == pytest.approx(n_seg * weight, rel=1e-9)     # the screen carries the weight
    if sticks:
        assert np.abs(local_by_id(lmp, "x") - x0).max() < 1e-12
    else:
        assert v[:, 0] == pytest.approx(u - mu_k * weight / zp, rel=1e-9)


def test_implicit_screen_converges_to_the_explicit_one_and_holds_far_beyond_its_limit(tmp_path):
    """A segment pressed flat on the screen by a constant load w (its weight),
    started a decay length above its rest: the explicit law's limit is dt a w
    max(1/zt_perp, l^2/zr_perp) < 2 (both caps, translation and rocking).  The
    implicit walls' trajectory approaches the explicit one at small steps to first
    order in dt, and at 20 and 100 times the explicit limit the segment rests at
    the analytic gap ln(2 F0 / w) / a with the screen carrying exactly w."""
    F0, a, _ = LAW
    w = 2.0
    drho = w / (np.pi * B**2 * 2 * L_SEG)
    d = SegmentDrag.of(1.0, L_SEG, B)
    limit = 2.0 / (a * w * max(1.0 / d.zt_perp, L_SEG**2 / d.zr_perp))
    rest = np.log(2.0 * F0 / w) / a

    def run(name, dt, steps, implicit):
        fiber = [straight(1, L_SEG, B, direction=(1.0, 0.2, 0.5 / a), centre=(0.0, 0.0, B + rest + 1.0 / a))]
        lmp = press(tmp_path / name, fiber, 5.0, dt=dt, piston="", implicit=implicit, order=1,
                    gravity=(0.0, 0.0, -1.0, drho))
        lmp.command(f"run {steps}")
        state = np.concatenate([local_by_id(lmp, "x")[0], local_by_id(lmp, "quat")[0]]), vector(lmp, "screen", 2)
        lmp.close()
        return state

    ref, _ = run("ref", limit / 64, 64, False)
    err = [np.abs(run(f"i{k}", limit / 2**k, 2**k, True)[0] - ref).max() for k in (1, 2, 3)]
    assert err[1] < 0.7 * err[0] and err[2] < 0.7 * err[1]       # first order (the reference's own error aside)
    assert err[2] < 0.02 / a                                     # of the start's 1 / a off rest
    for times in (20, 100):
        state, force = run(f"big{times}", times * limit, 50, True)
        assert force == pytest.approx(w, rel=1e-9)
        assert state[2] == pytest.approx(B + rest, abs=1e-9)


@pytest.mark.parametrize("implicit", [False, True])
def test_restart_continues_a_pressing_run_exactly(tmp_path, implicit):
    """The piston's position (and, implicit, its speed and the fibers' drag of its
    Newton step) and the wall friction history go with the restart file:
    write_restart mid-run and read_restart continue as if uninterrupted."""
    fibers = layered_fibers(4, 4, L_SEG, B, 6.0, 0.15, 0.2, seed=3, tilt=0.02)
    friction = "friction 0.5 0.3 50.0"
    walls = " implicit yes" if implicit else ""
    lmp = press(tmp_path, fibers, 1.0, screen_extra=friction, implicit=implicit)
    lmp.command("run 1500")
    lmp.command(f"write_restart {tmp_path}/press.restart")
    lmp.command("run 300")
    x_ref, z_ref = local_by_id(lmp, "x"), vector(lmp, "piston", 0)
    lmp.close()

    cont = pyfiberlmp.lammps_instance()
    cont.commands_list([
        f"read_restart {tmp_path}/press.restart",
        "fix Segments all property/atom d_hl d_qw d_qx d_qy d_qz ghost yes",
        "comm_modify vel yes cutoff 5.0",
        f"fix screen all fiber/wall zlo 0.0 {LAW_TEXT} {friction}{walls}",
        f"fix piston all fiber/wall zhi 1.0 {LAW_TEXT} piston {W!r} {ZETA!r}{walls}",
        "fix dyn all fiber/stokes 1.0",
        "run 300",
    ])
    assert vector(cont, "piston", 0) == pytest.approx(z_ref, abs=1e-12)
    assert np.abs(local_by_id(cont, "x") - x_ref).max() <= 1e-12


@pytest.mark.parametrize("args,message", [
    ("zlo 0.0 10 200", "fix fiber/wall bad: expected 'fix ID group fiber/wall face coord"),
    ("top 0.0 10 200 0.05", "fix fiber/wall bad: face must be xlo, xhi, ylo, yhi, zlo or zhi, got 'top'"),
    ("xlo 0.0 10 200 0.05", "fix fiber/wall bad: a xlo wall needs a non-periodic box in x"),
    ("zlo 0.0 -10 200 0.05", "fix fiber/wall bad: F0, a and h_cut must be > 0"),
    ("zlo 0.0 10 200 0.05 friction 0.1 0.2 5", "fix fiber/wall bad: friction needs mu_s >= mu_k >= 0"),
    ("zlo 0.0 10 200 0.05 friction 0.3 0.2 0", "fix fiber/wall bad: friction needs kt > 0"),
    ("zlo 0.0 10 200 0.05 friction 0.3", "fix fiber/wall bad: keyword 'friction' needs 3 values"),
    ("zhi 5.0 10 200 0.05 piston 1.0 0.0", "fix fiber/wall bad: piston drag must be > 0"),
    ("zhi 5.0 10 200 0.05 piston -1.0 1.0", "fix fiber/wall bad: piston load must be >= 0"),
    ("zhi 5.0 10 200 0.05 wobble 1", "fix fiber/wall bad: unknown keyword 'wobble'"),
    ("zlo 0.0 10 200 0.05 implicit", "fix fiber/wall bad: keyword 'implicit' needs a value: yes or no"),
])
def test_bad_wall_arguments(tmp_path, args, message):
    lmp = bounded_lammps(tmp_path, [straight(2, L_SEG, B, centre=(0, 0, 2.0))], JT,
                         Dynamics(eta=1.0, dt=0.01, ghost_cutoff=5.0), BOX, [])
    with pytest.raises(Exception, match=re.escape(message)):
        lmp.command(f"fix bad all fiber/wall {args}")


def test_piston_after_a_force_fix(tmp_path):
    lmp = bounded_lammps(tmp_path, [straight(2, L_SEG, B, centre=(0, 0, 2.0))], JT,
                         Dynamics(eta=1.0, dt=0.01, ghost_cutoff=5.0), BOX,
                         [f"fix piston all fiber/wall zhi 5.0 {LAW_TEXT} piston 1.0 1.0",
                          f"fix screen all fiber/wall zlo 0.0 {LAW_TEXT}"])
    with pytest.raises(Exception, match="fix fiber/wall piston: a piston must be defined after fix screen"):
        lmp.command("run 0")


@pytest.mark.parametrize("z_axis,passed", [(0.5 * B, False), (-0.1 * B, True)])
def test_a_cap_may_press_in_but_an_axis_through_the_plane_stops_the_run(tmp_path, z_axis, passed):
    """A flat fiber half a radius above the screen presses its caps into it (the law's
    overlap, as between fibers) and runs; one whose axis lies below the plane stops at
    once, naming the fix, the segment, its fiber and the law's limit F0 exp(a b)."""
    lmp = bounded_lammps(tmp_path, [straight(2, L_SEG, B, centre=(0.0, 0.0, z_axis))], JT,
                         Dynamics(eta=1.0, dt=1e-4, ghost_cutoff=5.0), BOX,
                         [f"fix screen all fiber/wall zlo 0.0 {LAW_TEXT}"])
    if not passed:
        lmp.command("run 0 post no")
        assert vector(lmp, "screen", 2) == pytest.approx(4 * LAW[0] * np.exp(0.5 * LAW[1] * B), rel=1e-12)
        return
    limit = LAW[0] * np.exp(LAW[1] * B)
    with pytest.raises(Exception, match=re.escape("fix fiber/wall screen: the axis of segment 1 (fiber 1) passed the "
                                                  "plane at step 0 (cap gap -1.1 radii)") + ".*" + re.escape(f"{limit:.3g}")):
        lmp.command("run 0")
