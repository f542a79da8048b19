"""One contact near a joint acts as one contact (docs/model.md sections 5.1, 5.3): a
segment across a fiber's joint feels the force of one contact, the same as across the
middle of a segment; the corner of a bent fiber is one contact; the concave side of a
sharp V holds two contacts, that of a slightly bent joint one contact shared by the
legs, continuous in force while it passes from leg to leg; a contact sliding over a
joint keeps its friction history (the sliding speed does not change); and the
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


def vee(alpha: float) -> Fiber:
    """Fiber A bent to a V at the joint (x = 0): both legs alpha above the horizontal."""
    p1, p2 = np.array([math.cos(alpha), 0, -math.sin(alpha)]), np.array([math.cos(alpha), 0, math.sin(alpha)])
    quats = [Rotation.align_vectors([p], [[0.0, 0.0, 1.0]])[0].as_quat(scalar_first=True) for p in (p1, p2)]
    v = Fiber(np.array([-L * p1, L * p2]), np.array(quats), np.full(2, L), np.full(2, B))
    assert np.allclose(v.joint_gaps(), 0.0, atol=1e-12)
    return v


def force_on_b(lmp, x_b: float, z_b: float) -> np.ndarray:
    lmp.command(f"set atom 3 x {float(x_b)!r} z {float(z_b)!r}")
    lmp.command("run 0 post no")
    return local_by_id(lmp, "f")[2].copy()


def test_the_concave_side_of_a_sharp_vee_holds_two_contacts(tmp_path):
    # legs 30 deg up, B in the crotch at gap H0 from both: the feet are 2 z sin(alpha)
    # = 0.69 apart along the legs, over the merging length b = 0.25: two contacts of
    # F0 exp(-a H0), each along its leg's normal (-+sin, 0, cos)
    alpha = math.radians(30.0)
    z = (2 * B + H0) / math.cos(alpha)
    lmp = crossing(tmp_path, vee(alpha), 0.0)
    f = force_on_b(lmp, 0.0, z)
    fn = F0 * math.exp(-ALPHA * H0)
    rows = contacts(lmp)
    assert len(rows) == 2 and np.allclose(rows[:, 3], fn, rtol=1e-9)
    assert np.allclose(f, [0.0, 0.0, 2 * fn * math.cos(alpha)], rtol=0, atol=1e-9 * fn)


def test_a_contact_passing_the_concave_side_of_a_slightly_bent_joint_is_continuous(tmp_path):
    # legs alpha = 5 deg up, B (along y, axis at height z) slid along x over the joint.
    # The feet of B's axis on the legs' lines are s1,2 = z sin(alpha) -+ x cos(alpha)
    # from the joint, D = s1 + s2 = 2 z sin(alpha) = 0.105 apart (< b: one contact
    # shared by the legs); each foot leaves its leg at x = +-z tan(alpha), where the old
    # rule dropped that leg's pair at full force.  Shares: rho + (1 - rho) s_k / D,
    # rho = 3 q^2 - 2 q^3, q = (D - tol) / b, tol = 1e-9 (2 L).  At x = 0 the force is (1 + rho) F(h0) cos(alpha)
    # along z, h0 = z cos(alpha) - 2b.
    alpha, z = math.radians(5.0), 2 * B + H0
    lmp = crossing(tmp_path, vee(alpha), 0.0)
    d = 2 * z * math.sin(alpha)
    q = (d - 1e-9 * 2 * L) / B
    rho = q * q * (3 - 2 * q)
    h0 = z * math.cos(alpha) - 2 * B
    assert force_on_b(lmp, 0.0, z) == pytest.approx([0.0, 0.0, (1 + rho) * F0 * math.exp(-ALPHA * h0)
                                                     * math.cos(alpha)], rel=1e-9, abs=1e-9)
    # Lipschitz bound of the total force F = sum_k w_k F0 exp(-a h_k) n_k in x: each
    # pair changes by F_k (a |dh/dx| + |dn/dx|) + F_k |dw/dx| with |dh/dx| <= 1,
    # |dn/dx| <= 1 / (2b) (the normal turns about the axis distance), |dw/dx| <=
    # cos(alpha) / D (rho is constant here); two pairs of at most F_max = F0 exp(-a h_min).
    # All gaps stay below h_cut over |x| <= 0.15 (the pair at the joint: |Q| - 2b <= 0.12).
    xs = np.linspace(-0.15, 0.15, 301)
    forces = np.array([force_on_b(lmp, x, z) for x in xs])
    h_min = z * math.cos(alpha) - 0.15 * math.sin(alpha) - 2 * B
    lip = 2 * F0 * math.exp(-ALPHA * h_min) * (ALPHA + 1 / (2 * B) + 1 / d)
    step = xs[1] - xs[0]
    assert np.max(np.linalg.norm(np.diff(forces, axis=0), axis=1)) <= lip * step
    # where a foot leaves its leg, finer: a jump would not shrink with the step
    for x0 in (-z * math.tan(alpha), z * math.tan(alpha)):
        fine = np.array([force_on_b(lmp, x, z) for x in x0 + np.linspace(-1e-6, 1e-6, 5)])
        assert np.max(np.linalg.norm(np.diff(fine, axis=0), axis=1)) <= lip * 0.5e-6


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
    # the two-fiber scene's convergence: slip time and angle change by < 2 % and < 0.5 deg
    # from n_seg 10 to 20.
    # The contact (0.3 L/2 from the centre) is mid-segment at n_seg = 10 and on a joint
    # at n_seg = 20; started at 15 deg, 3 deg below the slip angle, to keep the run short
    res = {}
    for n in (10, 20):
        c = two_fiber.TwoFiberContact(e0=0.3 * 1.5e-3, theta0=math.radians(15.0), mu_s=0.38, mu_k=0.38, n_seg=n)
        r = two_fiber.run(tmp_path / f"n{n}", c, 5.0, stop_at_slip=True)
        res[n] = (r.slip_time, math.degrees(r.slip_angle))
    assert res[20][0] == pytest.approx(res[10][0], rel=0.02)
    assert res[20][1] == pytest.approx(res[10][1], abs=0.5)
