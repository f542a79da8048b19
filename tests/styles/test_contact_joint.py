"""One contact near a joint acts as one contact (docs/model.md sections 5.1, 5.3): a
segment across a fiber's joint feels the force of one contact, the same as across the
middle of a segment; the corner of a bent fiber is one contact; a contact sliding over
a joint keeps its friction history (the sliding speed does not change); and the
two-fiber scene's slip does not depend on whether the contact starts on a joint
(n_seg 10: mid-segment, n_seg 20: a joint)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fiberlab import make_lammps, segment_drag
from pyfiberlmp import two_fiber
from pyfiberlmp.datafile import Box
from pyfiberlmp.deck import Dynamics
from pyfiberlmp.fibers import Fiber, JointType, straight
from pyfiberlmp.system import local_by_id

JT = [JointType(kb=5.0, kt=3.0)]
F0, ALPHA, HCUT = 10.0, 20.0, 0.4
L, B, H0 = 2.0, 0.25, 0.1      # fiber A: two segments of half-length L along x, joint at x = 0
ETA = 1.0


def pair_commands(mu_s=0.0, mu_k=0.0, kt=0.0):
    return ["pair_style fiber/contact", f"pair_coeff * * {F0} {ALPHA} {HCUT} {mu_s} {mu_k} {kt}",
            "compute c all fiber/contacts/local"]


def crossing(tmp_path, a: Fiber, x_b: float, forces=(), pair=None, dyn=None):
    """Fiber A and one segment B along y at height 2b + H0 above x = x_b of A's axis."""
    b_seg = straight(1, 1.0, B, direction=(0, 1, 0), centre=(x_b, 0.0, 2 * B + H0))
    dyn = dyn or Dynamics(eta=ETA, dt=1e-3, ghost_cutoff=4 * L + 1.0, frozen_ids=(1, 2))
    return make_lammps(tmp_path, [a, b_seg], JT, dyn, Box.cube(40.0), extra=list(pair or pair_commands()),
                       forces=list(forces))


def contacts(lmp) -> np.ndarray:
    return np.array(lmp.numpy.extract_compute("c", 2, 2)).reshape(-1, 6)


@pytest.mark.parametrize("x_b", [0.0, L, 1e-10, -1e-10])
def test_a_segment_across_a_joint_feels_one_contact(tmp_path, x_b):
    # across the joint (x = 0, or a hair off it) as across the middle of a segment
    # (x = L): one contact of gap H0 and force F0 exp(-a H0) on B, along +z
    lmp = crossing(tmp_path, straight(2, L, B, direction=(1, 0, 0)), x_b)
    lmp.command("run 0 post no")
    rows = contacts(lmp)
    fn = F0 * math.exp(-ALPHA * H0)
    assert len(rows) == 1 and rows[0, 2] == pytest.approx(H0, rel=1e-9) and rows[0, 3] == pytest.approx(fn, rel=1e-9)
    assert np.allclose(local_by_id(lmp, "f")[2], [0.0, 0.0, fn], rtol=0, atol=1e-9 * fn)


def test_the_corner_of_a_bent_fiber_is_one_contact(tmp_path):
    # A bent to a roof (both halves 20 deg above the horizontal, the joint at the top):
    # both segments' closest points are the joint; one contact, normal +z
    phi = math.radians(20.0)
    p1, p2 = np.array([math.cos(phi), 0, math.sin(phi)]), np.array([math.cos(phi), 0, -math.sin(phi)])
    quats = [Rotation.align_vectors([p], [[0.0, 0.0, 1.0]])[0].as_quat(scalar_first=True) for p in (p1, p2)]
    roof = Fiber(np.array([-L * p1, L * p2]), np.array(quats), np.full(2, L), np.full(2, B))
    assert np.allclose(roof.joint_gaps(), 0.0, atol=1e-12)
    lmp = crossing(tmp_path, roof, 0.0)
    lmp.command("run 0 post no")
    rows = contacts(lmp)
    fn = F0 * math.exp(-ALPHA * H0)
    assert len(rows) == 1 and rows[0, 3] == pytest.approx(fn, rel=1e-9)
    assert np.allclose(local_by_id(lmp, "f")[2], [0.0, 0.0, fn], rtol=0, atol=1e-9 * fn)


def test_a_contact_sliding_over_a_joint_keeps_its_friction(tmp_path):
    # B pressed by LOAD onto the frozen fiber A, at rest for 100 steps (its gap
    # settles), then pulled along x by PULL > mu_s LOAD: it slides at the
    # free-draining speed (PULL - mu_k LOAD) / zt_perp, from x = -1 over the joint
    # (x = 0, step ~300) to x = +1.  Kinetic friction is mu_k F_N before, on and
    # after the joint: the displacement is the constant speed times the time.  A
    # contact that forgot its spring at the joint would stick again until the spring
    # is rebuilt (a kink in x(t)); one counted twice would change the friction.
    load, pull, mu_s, mu_k, dt = 1.0, 0.8, 0.5, 0.3, 0.1
    zt = segment_drag(ETA, 1.0, B)["zt_perp"]
    kt = 0.4 * zt / dt
    v = (pull - mu_k * load) / zt
    dyn = Dynamics(eta=ETA, dt=dt, ghost_cutoff=4 * L + 1.0, frozen_ids=(1, 2))
    forces = ["group Bseg id 3", f'variable T equal "{pull}*(step>=100)"', f"fix press Bseg addforce v_T 0.0 {-load}"]
    lmp = crossing(tmp_path, straight(2, L, B, direction=(1, 0, 0)), -1.0, forces=forces,
                   pair=pair_commands(mu_s, mu_k, kt), dyn=dyn)
    lmp.command("run 0 post no")
    x = {}
    steps = 100 + int(round(2.0 / (v * dt)))
    for s in (110, 150, steps):
        lmp.command(f"run {s - lmp.extract_global('ntimestep')} pre no post no")
        x[s] = local_by_id(lmp, "x")[2, 0]
        assert contacts(lmp)[:, 5].tolist() == [0.0]    # one contact, sliding
    assert x[150] - x[110] == pytest.approx(v * 40 * dt, rel=1e-9)
    assert x[steps] > 0.9    # over the joint
    assert x[steps] - x[110] == pytest.approx(v * (steps - 110) * dt, rel=1e-9)


def test_two_fiber_slip_is_the_same_from_a_joint_and_from_a_segment_middle(tmp_path):
    # issue 10: slip time and angle change by < 2 % and < 0.5 deg from n_seg 10 to 20.
    # The contact (0.3 L/2 from the centre) is mid-segment at n_seg = 10 and on a joint
    # at n_seg = 20; started at 15 deg, 3 deg below the slip angle, to keep the run short
    res = {}
    for n in (10, 20):
        c = two_fiber.TwoFiberContact(e0=0.3 * 1.5e-3, theta0=math.radians(15.0), mu_s=0.38, mu_k=0.38, n_seg=n)
        r = two_fiber.run(tmp_path / f"n{n}", c, 5.0, stop_at_slip=True)
        res[n] = (r.slip_time, math.degrees(r.slip_angle))
    assert res[20][0] == pytest.approx(res[10][0], rel=0.02)
    assert res[20][1] == pytest.approx(res[10][1], abs=0.5)
