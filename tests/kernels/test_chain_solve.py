"""The per-fiber chain step of fix fiber/stokes (fiber_chain_solve.h through
libfibercore), without LAMMPS: mobilities of rigid straight chains against the
sums of segment resistances, force and torque balance, the joint constraints,
a rigid rotation in a rotational flow, and one factorization serving many
load sets."""
import ctypes
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pyfiberlmp._runtime import fibercore  # noqa: E402
from pyfiberlmp.model import SegmentDrag  # noqa: E402

ETA, L, B = 1.3, 0.1, 0.01     # viscosity, half-length, radius (semi-axis a = l)


def arr(x, ctype=ctypes.c_double):
    x = np.ascontiguousarray(np.ravel(x), dtype=np.float64 if ctype is ctypes.c_double else np.int32)
    return x.ctypes.data_as(ctypes.POINTER(ctype)), x


class Chain:
    """A chain of N segments, centres r (N, 3), quaternions q (N, 4)."""

    def __init__(self, r, q, frozen=None, hess=None):
        self.r, self.q = np.asarray(r, float), np.asarray(q, float)
        self.n = len(self.r)
        self.frozen = np.zeros(self.n, np.int32) if frozen is None else np.asarray(frozen, np.int32)
        self.hess = np.zeros((max(self.n - 1, 0), 3, 3)) if hess is None else np.asarray(hess, float)
        self.p = Rotation.from_quat(self.q[:, [1, 2, 3, 0]]).apply([0.0, 0.0, 1.0])

    def _geometry(self):
        n = self.n
        return [arr(self.r), arr(self.q), arr(np.full(n, L)), arr(np.full(n, L)), arr(np.full(n, B)),
                arr(self.frozen, ctypes.c_int)]

    def step(self, f, t, G=np.zeros((3, 3)), c=np.zeros(3), dt=1e-3, order=1):
        n = self.n
        vel, disp, qn = np.zeros(6 * n), np.zeros(3 * n), np.zeros(4 * n)
        keep = self._geometry() + [arr(f), arr(t), arr(self.hess), arr(G), arr(c)]
        ok = fibercore().fibercore_chain_step(
            n, *[k[0] for k in keep[:9]], ctypes.c_double(ETA), keep[9][0], keep[10][0], ctypes.c_double(dt),
            order, *[arr_out(v) for v in (vel, disp, qn)])
        assert ok == 1
        return vel.reshape(n, 6), disp.reshape(n, 3), qn.reshape(n, 4)

    def pinned_step(self, f, t, pins, G=np.zeros((3, 3)), c=np.zeros(3), dt=1e-3, order=1, K=None):
        """The step with pins {segment: (s, w)} (and wall stiffnesses K, (N, 6, 6)):
        velocities, displacements, pin forces."""
        n = self.n
        pinned, s, w = np.zeros(n, np.int32), np.zeros(n), np.zeros((n, 3))
        for k, (sk, wk) in pins.items():
            pinned[k], s[k], w[k] = 1, sk, wk
        vel, disp, fg = np.zeros(6 * n), np.zeros(3 * n), np.zeros(3 * n)
        keep = self._geometry() + [arr(f), arr(t), arr(self.hess), arr(G), arr(c), arr(pinned, ctypes.c_int),
                                   arr(s), arr(w), arr(np.zeros((n, 6, 6)) if K is None else K)]
        ok = fibercore().fibercore_chain_pinned_step(
            n, *[k[0] for k in keep[:9]], ctypes.c_double(ETA), keep[9][0], keep[10][0], ctypes.c_double(dt),
            order, keep[11][0], keep[12][0], keep[13][0], keep[14][0], *[arr_out(v) for v in (vel, disp, fg)])
        assert ok == 1
        return vel.reshape(n, 6), disp.reshape(n, 3), fg.reshape(n, 3)

    def response(self, df, dtq, dt=1e-3):
        n, m = self.n, len(df)
        out = np.zeros(6 * n * m)
        keep = self._geometry() + [arr(self.hess), arr(df), arr(dtq)]
        ok = fibercore().fibercore_chain_response(
            n, *[k[0] for k in keep[:6]], keep[6][0], ctypes.c_double(ETA), ctypes.c_double(dt), m,
            keep[7][0], keep[8][0], arr_out(out))
        assert ok == 1
        return out.reshape(m, n, 6)


def arr_out(x):
    return x.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def straight(n):
    """Straight chain along x, centred at the origin (axis p = x)."""
    q = Rotation.from_rotvec([0.0, np.pi / 2, 0.0]).as_quat(scalar_first=True)
    xs = (np.arange(n) - (n - 1) / 2) * 2 * L
    return Chain(np.c_[xs, np.zeros(n), np.zeros(n)], np.tile(q, (n, 1)))


def bent(n, seed):
    """A random chain with closed joints."""
    rng = np.random.default_rng(seed)
    q = Rotation.random(n, random_state=seed)
    p = q.apply([0.0, 0.0, 1.0])
    r = np.zeros((n, 3))
    for k in range(1, n):
        r[k] = r[k - 1] + L * p[k - 1] + L * p[k]
    return Chain(r + rng.normal(size=3), q.as_quat(scalar_first=True))


def drag():
    return SegmentDrag.of(ETA, L, B)


def test_axial_force_on_one_end_moves_the_straight_chain_as_one():
    # axial loads bend nothing: the chain translates with the sum of the
    # segments' axial resistances
    n, F = 5, 0.7
    ch = straight(n)
    f = np.zeros((n, 3))
    f[0, 0] = F
    vel, _, _ = ch.step(f, np.zeros((n, 3)))
    np.testing.assert_allclose(vel[:, 0], F / (n * drag().zt_par), rtol=1e-12)
    np.testing.assert_allclose(vel[:, 1:], 0.0, atol=1e-12 * F / drag().zt_par)


def test_stiff_straight_chain_turns_with_the_rigid_rotational_resistance():
    # joints much stiffer than the drag (dt H >> zr): the chain is a rigid rod
    # whose resistance to turning about z is N zr_perp + zt_perp sum s_k^2
    n, T, dt = 5, 0.3, 1.0
    d = drag()
    stiff = 1e8 * d.zr_perp / dt
    ch = straight(n)
    ch.hess = np.tile(stiff * np.eye(3), (n - 1, 1, 1))
    t = np.zeros((n, 3))
    t[2, 2] = T
    vel, _, _ = ch.step(np.zeros((n, 3)), t, dt=dt)
    s = (np.arange(n) - (n - 1) / 2) * 2 * L
    rate = T / (n * d.zr_perp + d.zt_perp * np.sum(s ** 2))
    np.testing.assert_allclose(vel[:, 5], rate, rtol=1e-6)
    np.testing.assert_allclose(vel[:, 1], rate * s, rtol=1e-6)


@pytest.mark.parametrize("seed", [1, 2])
def test_force_and_torque_balance_and_joint_constraints(seed):
    # the drag of all segments balances the applied loads (joint forces and
    # the implicit joint torques are internal); joints keep their tips together
    n = 6
    ch = bent(n, seed)
    rng = np.random.default_rng(seed + 10)
    h = rng.normal(size=(n - 1, 3, 3))
    ch.hess = np.einsum("kij,klj->kil", h, h)
    f, t = rng.normal(size=(n, 3)), 0.1 * rng.normal(size=(n, 3))
    vel, _, _ = ch.step(f, t, dt=0.01)
    v, w = vel[:, :3], vel[:, 3:]
    d = drag()
    pp = np.einsum("ki,kj->kij", ch.p, ch.p)
    zt = d.zt_perp * np.eye(3) + (d.zt_par - d.zt_perp) * pp
    zr = d.zr_perp * np.eye(3) + (d.zr_par - d.zr_perp) * pp
    fd = np.einsum("kij,kj->ki", zt, v)
    td = np.einsum("kij,kj->ki", zr, w)
    np.testing.assert_allclose(fd.sum(0), f.sum(0), atol=1e-11 * np.abs(f).sum())
    np.testing.assert_allclose((np.cross(ch.r, fd) + td).sum(0), (np.cross(ch.r, f) + t).sum(0),
                               atol=1e-11 * np.abs(f).sum())
    head = v[:-1] + np.cross(w[:-1], L * ch.p[:-1])
    tail = v[1:] - np.cross(w[1:], L * ch.p[1:])
    np.testing.assert_allclose(head, tail, atol=1e-12 * np.abs(v).max())


@pytest.mark.parametrize("order", [1, 2])
def test_step_closes_the_joints_and_keeps_the_mean_position(order):
    n, dt = 5, 0.05
    ch = bent(n, 3)
    rng = np.random.default_rng(4)
    f, t = rng.normal(size=(n, 3)), 0.05 * rng.normal(size=(n, 3))
    vel, disp, qn = ch.step(f, t, dt=dt, order=order)
    r1 = ch.r + disp
    p1 = Rotation.from_quat(qn[:, [1, 2, 3, 0]]).apply([0.0, 0.0, 1.0])
    np.testing.assert_allclose(r1[:-1] + L * p1[:-1], r1[1:] - L * p1[1:], atol=1e-14)
    np.testing.assert_allclose(disp.mean(0), dt * vel[:, :3].mean(0), atol=1e-14)


def test_rigid_rotation_in_a_rotational_flow():
    # u = Omega x x: a free chain turns with the fluid, force- and torque-free
    n = 4
    ch = bent(n, 5)
    Om = np.array([0.2, -0.5, 0.9])
    G = np.array([[0, -Om[2], Om[1]], [Om[2], 0, -Om[0]], [-Om[1], Om[0], 0]])
    vel, _, _ = ch.step(np.zeros((n, 3)), np.zeros((n, 3)), G=G, dt=0.01)
    np.testing.assert_allclose(vel[:, 3:], np.tile(Om, (n, 1)), atol=1e-12)
    np.testing.assert_allclose(vel[:, :3], np.cross(Om, ch.r), atol=1e-12)


def test_frozen_segment_stays_and_its_neighbour_pivots_about_the_joint():
    n = 3
    ch = bent(n, 6)
    ch.frozen = np.array([1, 0, 0], np.int32)
    rng = np.random.default_rng(7)
    vel, _, _ = ch.step(rng.normal(size=(n, 3)), np.zeros((n, 3)))
    np.testing.assert_array_equal(vel[0], 0.0)
    tail = vel[1, :3] - np.cross(vel[1, 3:], L * ch.p[1])
    np.testing.assert_allclose(tail, 0.0, atol=1e-12 * np.abs(vel).max())


def test_one_factorization_serves_many_load_sets():
    # the linear response is linear and symmetric (a mobility): u_i . M f_j = u_j . M f_i
    n = 5
    ch = bent(n, 8)
    rng = np.random.default_rng(9)
    h = rng.normal(size=(n - 1, 3, 3))
    ch.hess = np.einsum("kij,klj->kil", h, h)
    loads = rng.normal(size=(3, n, 6))
    out = ch.response(loads[:, :, :3], loads[:, :, 3:], dt=0.02)
    lin = ch.response((loads[0, :, :3] + 2 * loads[1, :, :3])[None], (loads[0, :, 3:] + 2 * loads[1, :, 3:])[None],
                      dt=0.02)
    np.testing.assert_allclose(lin[0], out[0] + 2 * out[1], atol=1e-12 * np.abs(out).max())
    a = np.sum(loads[0] * out[1])
    b = np.sum(loads[1] * out[0])
    assert abs(a - b) < 1e-12 * np.abs(out).max() * np.abs(loads).max() * n
    # and positive: the mobility of a free chain dissipates
    assert np.sum(loads[2] * out[2]) > 0.0


def group(chains, f, t, G=np.zeros((3, 3)), c=np.zeros(3), dt=1e-3, moving=True):
    """The chains (of one length) solved together as fix fiber/stokes groups them:
    velocities in the flow (moving) or linear responses to the loads f, t."""
    n, m = chains[0].n, len(chains)
    out = np.zeros(6 * n * m)
    cat = lambda name: np.concatenate([getattr(ch, name).ravel() for ch in chains])  # noqa: E731
    keep = [arr(cat("r")), arr(cat("q")), arr(np.full(n * m, L)), arr(np.full(n * m, L)), arr(np.full(n * m, B)),
            arr(cat("frozen"), ctypes.c_int), arr(f), arr(t), arr(cat("hess")), arr(G), arr(c)]
    ok = fibercore().fibercore_chain_group(
        n, *[k[0] for k in keep[:9]], ctypes.c_double(ETA), keep[9][0], keep[10][0], ctypes.c_double(dt),
        int(moving), arr_out(out))
    assert ok == 1
    return out.reshape(m, n, 6)


@pytest.mark.parametrize("moving", [True, False])
def test_fibers_solved_together_get_what_each_gets_alone(moving):
    # the interleaved solves of a group are each fiber's own solve, to the bit
    n, m = 5, fibercore().fibercore_chain_group_size()
    rng = np.random.default_rng(21)
    chains = [bent(n, 30 + k) for k in range(m)]
    for ch in chains:
        h = rng.normal(size=(n - 1, 3, 3))
        ch.hess = np.einsum("kij,klj->kil", h, h)
    chains[1].frozen[2] = 1
    f, t = rng.normal(size=(m, n, 3)), rng.normal(size=(m, n, 3))
    G = rng.normal(size=(3, 3))
    together = group(chains, f, t, G=G, dt=0.02, moving=moving)
    for k, ch in enumerate(chains):
        alone = ch.step(f[k], t[k], G=G, dt=0.02)[0] if moving else ch.response(f[k][None], t[k][None], dt=0.02)[0]
        assert np.array_equal(together[k], alone)
        assert np.abs(alone).max() > 0.0


def test_a_group_in_a_rotational_flow_turns_rigidly_with_the_fluid():
    # u = Omega x x: every chain of the group, unloaded, turns with the fluid (omega = Omega,
    # v = Omega x r), whatever its shape
    n, m = 5, fibercore().fibercore_chain_group_size()
    chains = [bent(n, 40 + k) for k in range(m)]
    Om = np.array([-0.3, 0.7, 0.4])
    G = np.array([[0, -Om[2], Om[1]], [Om[2], 0, -Om[0]], [-Om[1], Om[0], 0]])
    vel = group(chains, np.zeros((m, n, 3)), np.zeros((m, n, 3)), G=G, dt=0.01)
    for k, ch in enumerate(chains):
        np.testing.assert_allclose(vel[k, :, 3:], np.tile(Om, (n, 1)), atol=1e-12)
        np.testing.assert_allclose(vel[k, :, :3], np.cross(Om, ch.r), atol=1e-12)


def test_a_group_answers_with_one_linear_symmetric_mobility():
    # one chain four times in a group: its responses are linear in the loads, symmetric
    # (u_i . M f_j = u_j . M f_i) and dissipative (f . M f > 0)
    n, m = 5, fibercore().fibercore_chain_group_size()
    ch = bent(n, 12)
    rng = np.random.default_rng(13)
    h = rng.normal(size=(n - 1, 3, 3))
    ch.hess = np.einsum("kij,klj->kil", h, h)
    loads = rng.normal(size=(m, n, 6))
    loads[2] = loads[0] + 2 * loads[1]
    out = group([ch] * m, loads[:, :, :3], loads[:, :, 3:], dt=0.02, moving=False)
    scale = np.abs(out).max()
    np.testing.assert_allclose(out[2], out[0] + 2 * out[1], atol=1e-12 * scale)
    assert abs(np.sum(loads[0] * out[1]) - np.sum(loads[1] * out[0])) < 1e-12 * scale * np.abs(loads).max() * n
    assert np.sum(loads[3] * out[3]) > 0.0


@pytest.mark.parametrize("seed", range(3))
def test_a_pinned_segment_alone_needs_the_grip_drive_force(seed):
    """One free segment pinned at d = s p moving at w, with loads f, t: the pin force
    is the grip drive's (grip_drive.h: the point mobility M_t - [d]x M_r [d]x inverted),
    and the point moves at w."""
    rng = np.random.default_rng(30 + seed)
    ch = Chain(rng.normal(size=(1, 3)), Rotation.random(random_state=seed).as_quat(scalar_first=True)[None])
    s, w = rng.uniform(-L, L), rng.normal(size=3)
    f, t = rng.normal(size=(1, 3)), 0.1 * rng.normal(size=(1, 3))
    vel, _, fg = ch.pinned_step(f, t, {0: (s, w)})
    d = s * ch.p[0]
    np.testing.assert_allclose(vel[0, :3] + np.cross(vel[0, 3:], d), w, rtol=0, atol=1e-13 * np.abs(w).max())
    D3 = ctypes.c_double * 3
    F, dr = D3(), (ctypes.c_double * 4)()
    fibercore().fibercore_grip_force(ctypes.c_double(ETA), ctypes.c_double(L), ctypes.c_double(B), D3(*ch.p[0]),
                                     D3(*d), D3(*w), D3(*f[0]), D3(*t[0]), F, dr)
    np.testing.assert_allclose(fg[0], np.array(F[:]), rtol=1e-10, atol=1e-12 * np.abs(fg).max())


@pytest.mark.parametrize("order,walls", [(1, False), (1, True), (2, False)])
def test_pinned_points_move_at_their_velocities_and_the_pins_balance_the_fiber(order, walls):
    """A bent chain with implicit joints pinned at two segments (with walls: implicit
    wall stiffnesses K on a pinned and a free segment): the pinned points move at their
    w; with the pin forces F_g at the points the drag and the walls' -K V balance the
    loads in force and torque (joints internal); the step puts the first pin's point
    at r + s p + w dt exactly and closes the joints."""
    n, dt = 6, 0.05
    ch = bent(n, 11)
    rng = np.random.default_rng(12)
    h = rng.normal(size=(n - 1, 3, 3))
    ch.hess = np.einsum("kij,klj->kil", h, h)
    f, t = rng.normal(size=(n, 3)), 0.1 * rng.normal(size=(n, 3))
    pins = {1: (0.3 * L, rng.normal(size=3)), 4: (-0.6 * L, rng.normal(size=3))}
    K = np.zeros((n, 6, 6))
    if walls:
        for k in (1, 2):
            j = rng.normal(size=(6, 2))
            K[k] = 50.0 * drag().zt_perp * j @ j.T          # symmetric positive semi-definite, as a wall's
    vel, disp, fg = ch.pinned_step(f, t, pins, dt=dt, order=order, K=K)
    v, w = vel[:, :3], vel[:, 3:]
    kv = np.einsum("kij,kj->ki", K, vel)                    # the walls' loads are -K V
    if order == 1:
        for k, (s, wk) in pins.items():
            np.testing.assert_allclose(v[k] + np.cross(w[k], s * ch.p[k]), wk, atol=1e-12)
        d = drag()
        pp = np.einsum("ki,kj->kij", ch.p, ch.p)
        fd = np.einsum("kij,kj->ki", d.zt_perp * np.eye(3) + (d.zt_par - d.zt_perp) * pp, v)
        td = np.einsum("kij,kj->ki", d.zr_perp * np.eye(3) + (d.zr_par - d.zr_perp) * pp, w)
        assert not fg[[0, 2, 3, 5]].any()
        at = ch.r + np.array([pins[k][0] * ch.p[k] if k in pins else np.zeros(3) for k in range(n)])
        scale = np.abs(f).sum() + np.abs(fg).sum() + np.abs(kv).sum()
        fd, td = fd + kv[:, :3], td + kv[:, 3:]
        np.testing.assert_allclose(fd.sum(0), f.sum(0) + fg.sum(0), atol=1e-11 * scale)
        np.testing.assert_allclose((np.cross(ch.r, fd) + td).sum(0),
                                   (np.cross(ch.r, f) + t + np.cross(at, fg)).sum(0), atol=1e-11 * scale)
    qn = Rotation.from_rotvec(dt * w) * Rotation.from_quat(ch.q[:, [1, 2, 3, 0]])
    p1 = qn.apply([0.0, 0.0, 1.0])
    r1 = ch.r + disp
    s, wk = pins[1]
    np.testing.assert_allclose(r1[1] + s * p1[1], ch.r[1] + s * ch.p[1] + dt * wk, atol=1e-14)
    np.testing.assert_allclose(r1[:-1] + L * p1[:-1], r1[1:] - L * p1[1:], atol=1e-14)
