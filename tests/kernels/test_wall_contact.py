"""Segment-plane contact (wall_contact.h) and the grip drive (grip_drive.h)
through libfibercore: the gap of a tilted spherocylinder against its surface,
force and torque as finite differences of the energy, and the grip force
against the free segment's motion."""
from __future__ import annotations

import ctypes

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import pyfiberlmp  # noqa: F401  (prepares the runtime)
from pyfiberlmp._runtime import fibercore
from pyfiberlmp.model import SegmentDrag

D3 = ctypes.c_double * 3
LIB = fibercore()
LIB.fibercore_wall_contact.restype = ctypes.c_double
LIB.fibercore_wall_stiffness.restype = ctypes.c_double
F0, A, HCUT = 10.0, 20.0, 0.3


def contact(x, p, l, b, n, c):
    """Energy, segment-plane gap, force and torque about the centre."""
    gap, f, t = ctypes.c_double(), D3(), D3()
    e = LIB.fibercore_wall_contact(D3(*x), D3(*p), ctypes.c_double(l), ctypes.c_double(b), D3(*n),
                                   ctypes.c_double(c), ctypes.c_double(F0), ctypes.c_double(A),
                                   ctypes.c_double(HCUT), ctypes.byref(gap), f, t)
    return e, gap.value, np.array(f[:]), np.array(t[:])


def stiffness(x, p, l, b, n, c, dt):
    """The implicit contact's 6x6 stiffness (wall_contact.h add_cap_stiffness, both caps)."""
    K = (ctypes.c_double * 36)()
    LIB.fibercore_wall_stiffness(D3(*x), D3(*p), ctypes.c_double(l), ctypes.c_double(b), D3(*n),
                                 ctypes.c_double(c), ctypes.c_double(F0), ctypes.c_double(A),
                                 ctypes.c_double(HCUT), ctypes.c_double(dt), K)
    return np.array(K[:]).reshape(6, 6)


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def surface_distance(x, p, l, b, n, c, m=4001):
    """Distance of the spherocylinder's surface to the plane from its lowest
    points: axis points at m positions, each less the radius (the sphere of
    radius b about an axis point reaches b towards the plane)."""
    s = np.linspace(-l, l, m)
    return np.min((x + s[:, None] * p) @ n - c) - b


@pytest.mark.parametrize("seed", range(6))
def test_gap_of_a_tilted_spherocylinder(seed):
    rng = np.random.default_rng(seed)
    n, p = unit(rng.normal(size=3)), unit(rng.normal(size=3))
    l, b, c = rng.uniform(0.2, 2.0), rng.uniform(0.02, 0.3), rng.uniform(-1, 1)
    x = rng.normal(size=3)
    x += (c + l * abs(n @ p) + b + rng.uniform(0.0, 0.2) - x @ n) * n    # gap in [0, 0.2]
    _, gap, _, _ = contact(x, p, l, b, n, c)
    # the sampled surface point is no nearer than the exact one and within the sampling step
    ref = surface_distance(x, p, l, b, n, c)
    assert ref >= gap - 1e-12
    assert gap == pytest.approx(ref, abs=2 * l / 4000 * abs(n @ p) + 1e-12)
    # closed form: the lower cap's centre
    assert gap == pytest.approx(x @ n - c - l * abs(n @ p) - b, abs=1e-14)


def energy_at(x, p, l, b, n, c):
    return contact(x, p, l, b, n, c)[0]


@pytest.mark.parametrize("seed", range(8))
def test_force_and_torque_are_energy_gradients(seed):
    """F = -dU/dx and T = -dU/dtheta (small rotations of the axis about the
    centre), by central differences, for tilted, nearly flat and flat segments."""
    rng = np.random.default_rng(100 + seed)
    n = unit(rng.normal(size=3))
    l, b, c = 0.5, 0.05, 0.3
    tilt = [0.3, 0.02, 0.0, 0.005][seed % 4]
    t1 = unit(np.cross(n, rng.normal(size=3)))
    p = unit(np.cos(tilt) * t1 + np.sin(tilt) * n * rng.choice([-1, 1]))
    x = rng.normal(size=3)
    x += (c + l * abs(n @ p) + b + rng.uniform(0.0, 0.1) - x @ n) * n
    e, gap, f, t = contact(x, p, l, b, n, c)
    assert e > 0.0
    d = 1e-6
    for k in range(3):
        dx = np.zeros(3)
        dx[k] = d
        grad = (energy_at(x + dx, p, l, b, n, c) - energy_at(x - dx, p, l, b, n, c)) / (2 * d)
        assert f[k] == pytest.approx(-grad, rel=1e-6, abs=1e-8 * F0)
        rot = np.zeros(3)
        rot[k] = d
        pp, pm = Rotation.from_rotvec(rot).apply(p), Rotation.from_rotvec(-rot).apply(p)
        grad = (energy_at(x, pp, l, b, n, c) - energy_at(x, pm, l, b, n, c)) / (2 * d)
        assert t[k] == pytest.approx(-grad, rel=1e-6, abs=1e-8 * F0 * l)
    # the force is normal; its magnitude is the law of the cap gaps
    assert np.linalg.norm(np.cross(f, n)) < 1e-12 * np.linalg.norm(f)
    caps = [x @ n + s * (n @ p) - c - b for s in (-l, l)]
    assert f @ n == pytest.approx(sum(F0 * np.exp(-A * h) for h in caps if h < HCUT), rel=1e-13)


def test_flat_segment_feels_no_torque_and_turns_smoothly():
    n, c, l, b = np.array([0.0, 0.0, 1.0]), 0.0, 0.5, 0.05
    x = np.array([0.3, -0.2, b + 0.02])
    _, _, f, t = contact(x, [1.0, 0.0, 0.0], l, b, n, c)
    assert np.abs(t).max() < 1e-14 * F0
    # torque is odd and continuous in the tilt through the flat state
    ty = [contact(x, [np.cos(a), 0.0, np.sin(a)], l, b, n, c)[3][1] for a in (-1e-7, 1e-7)]
    assert ty[0] == pytest.approx(-ty[1], rel=1e-9)
    assert abs(ty[0]) < 1e-5 * F0 * l


def test_out_of_reach_segment():
    e, gap, f, t = contact([0, 0, 1.0], [1.0, 0, 0], 0.5, 0.05, [0, 0, 1.0], 0.0)
    assert gap == pytest.approx(0.95)
    assert e == 0.0 and not f.any() and not t.any()


LIB.fibercore_grip_force.restype = None


@pytest.mark.parametrize("seed", range(5))
def test_grip_force_moves_the_free_point_at_the_velocity(seed):
    """The force at x + d moves that point of a free spheroid segment that also
    carries Fo and To at w: v = M_t (Fo + F), omega = M_r (To + d x F),
    v + omega x d = w; the drag is the model's."""
    rng = np.random.default_rng(200 + seed)
    eta, a, b = rng.uniform(0.5, 2.0), rng.uniform(0.3, 1.0), rng.uniform(0.02, 0.2)
    p = unit(rng.normal(size=3))
    d = rng.uniform(-a, a) * p
    w, fo, to = rng.normal(size=3), rng.normal(size=3) * (seed % 2), rng.normal(size=3) * (seed % 2)
    F, drag = D3(), (ctypes.c_double * 4)()
    LIB.fibercore_grip_force(ctypes.c_double(eta), ctypes.c_double(a), ctypes.c_double(b), D3(*p), D3(*d),
                             D3(*w), D3(*fo), D3(*to), F, drag)
    F = np.array(F[:])
    z = SegmentDrag.of(eta, a, b)
    assert list(drag) == pytest.approx([z.zt_par, z.zt_perp, z.zr_par, z.zr_perp], rel=1e-12)
    pp = np.outer(p, p)
    mt = pp / z.zt_par + (np.eye(3) - pp) / z.zt_perp
    mr = pp / z.zr_par + (np.eye(3) - pp) / z.zr_perp
    v, om = mt @ (fo + F), mr @ (to + np.cross(d, F))
    assert v + np.cross(om, d) == pytest.approx(w, rel=1e-10, abs=1e-12 * np.abs(w).max())


@pytest.mark.parametrize("seed", range(4))
def test_implicit_stiffness_is_dt_times_the_gap_derivative_of_the_loads(seed):
    """K of the implicit wall is dt times minus the derivative of force and torque by
    the segment's motion through the gap: central differences in the centre (force
    and torque) and in a rotation of the axis (force; the torque's derivative there
    also has the arm's own turn, F (e x s p) x n per cap, which K leaves out)."""
    rng = np.random.default_rng(10 + seed)
    n, p = unit(rng.normal(size=3)), unit(rng.normal(size=3))
    l, b, c, dt = rng.uniform(0.2, 1.0), rng.uniform(0.02, 0.1), rng.uniform(-1, 1), rng.uniform(0.01, 0.1)
    x = rng.normal(size=3)
    x += (c + l * abs(n @ p) + b + rng.uniform(0.0, 0.05) - x @ n) * n       # the lower cap in reach
    K = stiffness(x, p, l, b, n, c, dt)
    assert np.allclose(K, K.T, rtol=0, atol=1e-14 * np.abs(K).max())
    assert np.linalg.eigvalsh(K).min() > -1e-12 * np.abs(K).max()
    eps, fd = 1e-6, np.zeros((6, 6))
    for j in range(3):
        e = np.eye(3)[j]
        _, _, fp, tp = contact(x + eps * e, p, l, b, n, c)
        _, _, fm, tm = contact(x - eps * e, p, l, b, n, c)
        fd[:3, j], fd[3:, j] = (fp - fm) / (2 * eps), (tp - tm) / (2 * eps)
        _, _, fp, tp = contact(x, Rotation.from_rotvec(eps * e).apply(p), l, b, n, c)
        _, _, fm, tm = contact(x, Rotation.from_rotvec(-eps * e).apply(p), l, b, n, c)
        fd[:3, 3 + j], fd[3:, 3 + j] = (fp - fm) / (2 * eps), (tp - tm) / (2 * eps)
        for s in (-l, l):
            h = (x + s * p) @ n - c - b
            if h < HCUT:
                fd[3:, 3 + j] -= F0 * np.exp(-A * h) * np.cross(np.cross(e, s * p), n)
    assert -dt * fd == pytest.approx(K, abs=1e-6 * np.abs(K).max())
