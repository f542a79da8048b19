"""Boundary-integral resistance of axisymmetric bodies: a reference independent of the bead shell.

The traction ``f`` on a rigid body in Stokes flow solves the first-kind single-layer
equation (Youngren & Acrivos 1975)

    u(x) = (1 / (8 pi eta)) int_S S(x - y) f(y) dS(y),   S(d) = I/|d| + d d/|d|^3,

with ``u`` the rigid-body velocity on the surface ``S`` and ``f`` the force per area
exerted on the fluid. For a body of revolution about z the surface is a generating
curve ``(r(t), z(t))`` swept in azimuth, and the traction of a rigid motion has one
azimuthal Fourier mode: ``m = 0`` for translation along the axis, ``m = 1`` for
translation across it and for rotation about a diameter. The equation then lives on
the curve: piecewise-constant traction on panels of the curve, collocation at the panel
midpoints. Kernels are exact Stokeslets integrated over azimuth (no regularisation, no
beads): the ``1/rho`` peak at ``phi = 0`` is resolved by ``phi = c sinh(v)`` with ``c``
the distance to the ring over ``sqrt(r r')``, and the logarithmic singularity of the
self panel by Gauss points graded as ``u^3`` towards the collocation point.

Panels are graded towards the ends of each smooth piece of the curve, where a sharp
edge (the rim of a flat-ended cylinder) makes the traction singular. Measured accuracy
(tests/validation/test_rigid.py, benchmarks/bench_rigid.py): sphere and prolate
spheroids within 1.3e-4 of the exact friction (Kim & Karrila) at 24 panels; on
flat-ended cylinders p = 2-20 the error falls as ~``1/N^3`` in the panel count (observed
orders 2.85-3.5 over 24-192 panels) and is at most 4e-4 at 48 panels for p <= 10.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["Curve", "AxisymFriction", "axisym_friction", "cylinder_curve", "spheroid_curve"]

# Gauss-Legendre points per panel (regular), per graded half panel and in the azimuthal
# variable v. Doubling all three changes the friction by < 1e-8 (spheroid p = 5) and
# < 3e-6 (cylinder p = 3) at 24 panels: the panel count, not the quadrature, sets the error.
_N_T = 4
_N_SELF = 8
_N_PHI = 20


@dataclass(frozen=True)
class Curve:
    """Generating curve of a body of revolution, in pieces smooth between corners.

    Attributes
    ----------
    pieces : tuple of callables
        Each maps ``u`` in [0, 1] (array) to ``(r, z, dr/du, dz/du)``; consecutive pieces
        join, the first starts and the last ends on the axis (``r = 0``).
    weights : tuple of float
        Share of the panels given to each piece.
    grading : float
        Panels of each piece are graded as ``s^grading`` towards both of its ends
        (1 = uniform in ``u``); a sharp edge, where the traction is singular, needs > 1.
    """

    pieces: tuple[Callable[[np.ndarray], tuple[np.ndarray, ...]], ...]
    weights: tuple[float, ...]
    grading: float = 1.0


def _segment(r0: float, z0: float, r1: float, z1: float):
    def piece(u):
        u = np.asarray(u, dtype=float)
        return (r0 + (r1 - r0) * u, z0 + (z1 - z0) * u,
                np.full_like(u, r1 - r0), np.full_like(u, z1 - z0))
    return piece


def cylinder_curve(length: float, radius: float) -> Curve:
    """Flat-ended right circular cylinder, axis z, centred at the origin."""
    h = 0.5 * length
    # panels of the side wall grow as sqrt(L / radius), not as L: its traction varies on
    # the scale of the radius only near the rims, where the grading resolves it
    return Curve((_segment(0.0, -h, radius, -h), _segment(radius, -h, radius, h),
                  _segment(radius, h, 0.0, h)), (radius, np.sqrt(length * radius), radius),
                 grading=3.0)


def spheroid_curve(a: float, b: float) -> Curve:
    """Spheroid with semi-axis ``a`` along z and ``b`` across (one smooth piece, panels
    uniform in the polar angle)."""
    def piece(u):
        th = np.pi * np.asarray(u, dtype=float)
        return (b * np.sin(th), -a * np.cos(th), np.pi * b * np.cos(th),
                np.pi * a * np.sin(th))
    return Curve((piece,), (1.0,))


@dataclass(frozen=True)
class AxisymFriction:
    """Friction of a body of revolution about its centre (z axis of symmetry).

    Attributes
    ----------
    axial, transverse : float
        Translational friction along and across the axis.
    rotation : float
        Rotational friction about a diameter through the origin.
    panels : int
        Panel count of the solve.
    """

    axial: float
    transverse: float
    rotation: float
    panels: int

    @property
    def mean_translation(self) -> float:
        """Orientation-averaged translational friction ``3 / tr(A^-1)``."""
        return 3.0 / (1.0 / self.axial + 2.0 / self.transverse)


def _panels(curve: Curve, n: int):
    """Panel edges per piece, graded as ``s^q`` towards both ends (``q = curve.grading``)."""
    w = np.asarray(curve.weights, dtype=float)
    counts = np.maximum(4, np.round(n * w / w.sum()).astype(int))
    out = []
    for piece, k in zip(curve.pieces, counts):
        s = np.arange(k + 1) / k
        q = curve.grading
        edges = s**q / (s**q + (1.0 - s) ** q)
        out += [(piece, a, b) for a, b in zip(edges[:-1], edges[1:])]
    return out


def _rule(piece, a: float, b: float, nodes: np.ndarray, weights: np.ndarray):
    """Source points r, z and weights ds * r of a rule on [0, 1] mapped to [a, b]."""
    u = a + (b - a) * nodes
    r, z, dr, dz = piece(u)
    return r, z, weights * abs(b - a) * np.hypot(dr, dz) * r


@functools.lru_cache(maxsize=None)
def _gauss(n: int):
    """Gauss-Legendre rule on [0, 1] (cached: the matrix build asks for it per row)."""
    g, gw = np.polynomial.legendre.leggauss(n)
    return 0.5 * (g + 1.0), 0.5 * gw


@functools.lru_cache(maxsize=None)
def _graded():
    """Gauss rule on [0, 1] graded as u^3 towards 0 (weight 3 u^2 du): smooths a
    logarithmic singularity at u = 0."""
    s, sw = _gauss(_N_SELF)
    return s**3, 3.0 * s**2 * sw


def _split(piece, a: float, m: float, b: float):
    """Two graded halves [m -> a] and [m -> b]: accurate for a log peak at ``m``."""
    gs, gsw = _graded()
    lo, hi = _rule(piece, m, a, gs, gsw), _rule(piece, m, b, gs, gsw)
    return tuple(np.concatenate(x) for x in zip(lo, hi))


def _mode_velocity(obs: np.ndarray, r: np.ndarray, z: np.ndarray, w: np.ndarray,
                   m: int) -> np.ndarray:
    """``8 pi eta`` times the velocity at ``obs`` (3,) of unit traction modes on rings.

    Source rings at ``r``, ``z`` (shape (q,)) with weights ``w`` (ds * r). Returns
    (q, 2, k): lab-frame x and z velocity per unit amplitude of the k basis tractions
    (the equations need no y component),
    ``m = 0``: e_r, e_z; ``m = 1``: cos e_r, -sin e_phi, cos e_z (azimuth from x).
    The azimuthal integral runs over both halves of the ring from the observation
    azimuth, each half in ``phi = c sinh(v)`` (``c = delta / sqrt(r r')``), which
    makes the ``1/rho`` and ``delta^2/rho^3`` peaks at ``phi = 0`` smooth in ``v``.
    """
    x, y, zo = obs
    rho_obs = np.hypot(x, y)
    phi_obs = np.arctan2(y, x)
    v, vw = _gauss(_N_PHI)
    r_, z_, w_ = r[:, None], z[:, None], w[:, None]
    dz = zo - z_
    delta = np.sqrt((rho_obs - r_) ** 2 + dz**2)
    c = np.maximum(delta / np.sqrt(np.maximum(rho_obs * r_, 1e-300)), 1e-14)
    vmax = np.arcsinh(np.pi / c)
    phi = c * np.sinh(vmax * v)
    jac = (vmax * vw * c * np.cosh(vmax * v)) * w_
    k = 2 if m == 0 else 3
    out = np.zeros((len(r), 2, k))
    for sign in (1.0, -1.0):
        ph = phi_obs + sign * phi
        cp, sp = np.cos(ph), np.sin(ph)
        d = (x - r_ * cp, y - r_ * sp, np.broadcast_to(dz, cp.shape))
        inv = 1.0 / np.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
        inv3 = inv**3
        zero = np.zeros_like(cp)
        if m == 0:
            basis = ((cp, sp, zero), (zero, zero, zero + 1.0))
        else:
            basis = ((cp * cp, cp * sp, zero), (sp * sp, -sp * cp, zero), (zero, zero, cp))
        for col, f in enumerate(basis):
            dot = (d[0] * f[0] + d[1] * f[1] + d[2] * f[2]) * inv3
            for row, comp in enumerate((0, 2)):
                out[:, row, col] += ((f[comp] * inv + d[comp] * dot) * jac).sum(axis=1)
    return out


def _matrix(panels, obs: np.ndarray, m: int) -> np.ndarray:
    """(n_obs, n_panels, 2, k): x and z velocity at each observation point from each panel's
    modes.

    ``obs[i]`` lies at the azimuth of the row but at the (r, z) of panel i's midpoint:
    the panel itself is integrated graded towards that point, its neighbours graded
    towards the shared end, the rest with regular Gauss points.
    """
    n = len(panels)
    g, gw = _gauss(_N_T)
    reg = [_rule(piece, a, b, g, gw) for piece, a, b in panels]
    gs, gsw = _graded()
    k = 2 if m == 0 else 3
    out = np.empty((len(obs), n, 2, k))
    for i, x in enumerate(obs):
        rules = list(reg)
        piece, a, b = panels[i]
        rules[i] = _split(piece, a, 0.5 * (a + b), b)
        for j, edge in ((i - 1, 1), (i + 1, 0)):
            if 0 <= j < n:
                pj, aj, bj = panels[j]
                near, far = (bj, aj) if edge else (aj, bj)
                mid = 0.5 * (aj + bj)
                rules[j] = tuple(np.concatenate(t) for t in zip(
                    _rule(pj, near, mid, gs, gsw), _rule(pj, mid, far, g, gw)))
        sizes = [len(q[0]) for q in rules]
        r, z, w = (np.concatenate([q[t] for q in rules]) for t in range(3))
        vel = _mode_velocity(x, r, z, w, m)
        out[i] = np.add.reduceat(vel, np.cumsum([0] + sizes[:-1]), axis=0)
    return out


def _ring_moments(panels):
    """Per panel: int r ds, int r z ds, int r^2 ds (exact to Gauss order)."""
    g, gw = _gauss(_N_T)
    mom = np.empty((len(panels), 3))
    for j, (piece, a, b) in enumerate(panels):
        r, z, w = _rule(piece, a, b, g, gw)
        mom[j] = w.sum(), (w * z).sum(), (w * r).sum()
    return mom


def axisym_friction(curve: Curve, n: int, eta: float = 1.0) -> AxisymFriction:
    """Axial, transverse and rotational friction of the body, about n panels in all."""
    panels = _panels(curve, n)
    mids = np.array([[float(q[0]), float(q[1])] for q in
                     (piece(np.array(0.5 * (a + b))) for piece, a, b in panels)])
    ring, zring, rring = _ring_moments(panels).T
    scale = 8.0 * np.pi * eta
    npan = len(panels)
    at0 = np.column_stack([mids[:, 0], np.zeros(npan), mids[:, 1]])     # azimuth 0
    at90 = np.column_stack([np.zeros(npan), mids[:, 0], mids[:, 1]])    # azimuth pi/2

    # m = 0: u_r = 0, u_z = 1 at every midpoint (azimuth 0, where e_r = e_x).
    v0 = _matrix(panels, at0, 0)
    a0 = np.empty((2 * npan, 2 * npan))
    a0[0::2], a0[1::2] = v0[:, :, 0, :].reshape(npan, -1), v0[:, :, 1, :].reshape(npan, -1)
    rhs = np.zeros(2 * npan)
    rhs[1::2] = scale
    f0 = np.linalg.solve(a0, rhs).reshape(npan, 2)
    axial = 2.0 * np.pi * float((f0[:, 1] * ring).sum())

    # m = 1: u_r = a cos, u_phi = -b sin, u_z = c cos. Rows: u_r, u_z at azimuth 0
    # (e_r = e_x) and -u_phi at azimuth pi/2 (e_phi = -e_x there, so -u_phi = u_x).
    v1, v2 = _matrix(panels, at0, 1), _matrix(panels, at90, 1)
    a1 = np.empty((3 * npan, 3 * npan))
    a1[0::3] = v1[:, :, 0, :].reshape(npan, -1)
    a1[1::3] = v2[:, :, 0, :].reshape(npan, -1)
    a1[2::3] = v1[:, :, 1, :].reshape(npan, -1)
    # translation along x: a = b = 1, c = 0; rotation about y at unit rate,
    # u = (z, 0, -x): a = b = z, c = -r.
    rhs = np.zeros((3 * npan, 2))
    rhs[0::3, 0] = rhs[1::3, 0] = scale
    rhs[0::3, 1] = rhs[1::3, 1] = scale * mids[:, 1]
    rhs[2::3, 1] = -scale * mids[:, 0]
    f1 = np.linalg.solve(a1, rhs).reshape(npan, 3, 2)
    # F_x = pi sum (f_r + f_phi) int r ds;  T_y = pi sum [(f_r + f_phi) int r z ds - f_z int r^2 ds]
    transverse = np.pi * float(((f1[:, 0, 0] + f1[:, 1, 0]) * ring).sum())
    rotation = np.pi * float(((f1[:, 0, 1] + f1[:, 1, 1]) * zring - f1[:, 2, 1] * rring).sum())
    return AxisymFriction(axial, transverse, rotation, npan)
