"""Fiber-level drag ('drag fiber', fiber_drag.h, docs/model.md section 3.4): a rigid
straight chain of any n_seg has the translational drag, rotational drag and Jeffery
period of the spheroid of the whole fiber (semi-axes L/2, b).  The chain's totals
are summed here from the C API's per-segment coefficients as the rigid chain sums
them (docs/model.md section 3.3: sum zt, K + sum zr_perp with K = sum zt_perp s_k^2,
B = (K + sum yh)/(K + sum zr_perp)); the targets come from the spheroid resistance
functions of the whole fiber and, for slender fibers, from slender-body theory."""
from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest

from pyfiberlmp._runtime import fibercore

D = ctypes.c_double
EPS = np.finfo(float).eps


def segment_drag(model: int, eta: float, semiaxis: float, l: float, b: float, L: float, t: float) -> np.ndarray:
    """zt_par zt_perp zr_par zr_perp yh s0 s1 s2 of one segment, its tail at contour position t."""
    out = (D * 8)()
    fibercore().fibercore_segment_drag(model, D(eta), D(semiaxis), D(l), D(b), D(L), D(t), out)
    return np.array(out)


def spheroid(a: float, b: float) -> dict[str, float]:
    out = (D * 8)()
    fibercore().fibercore_spheroid(D(a), D(b), out)
    return dict(zip(("XA", "YA", "XC", "YC", "YH"), list(out)[:5]))


def rigid_chain(model: int, eta: float, n: int, L: float, b: float, semiaxis: float = 1.0):
    """zeta_par, zeta_perp, zeta_rot and B of a rigid straight chain of n equal segments."""
    l = L / (2 * n)
    c = np.array([segment_drag(model, eta, semiaxis, l, b, L, 2 * k * l) for k in range(n)])
    s = (np.arange(n) - (n - 1) / 2) * 2 * l
    K = float((c[:, 1] * s**2).sum())
    return c[:, 0].sum(), c[:, 1].sum(), K + c[:, 3].sum(), (K + c[:, 4].sum()) / (K + c[:, 3].sum())


def jeffery_period(B: float) -> float:
    """gammadot T = 2 pi (r_e + 1/r_e), r_e^2 = (1 + B)/(1 - B)."""
    r_e = math.sqrt((1 + B) / (1 - B))
    return 2 * math.pi * (r_e + 1 / r_e)


@pytest.mark.parametrize("r_p", [5.0, 18.75, 75.0])
def test_rigid_chain_has_the_whole_fibers_drag_for_every_n_seg(r_p):
    eta, b = 1.3, 0.7
    L = 2 * r_p * b
    A = L / 2
    f = spheroid(A, b)
    target = (6 * math.pi * eta * A * f["XA"], 6 * math.pi * eta * A * f["YA"], 8 * math.pi * eta * A**3 * f["YC"])
    # the spheroid's Jeffery period: r_e = A/b exactly
    T_target = 2 * math.pi * (r_p + 1 / r_p)
    for n in range(1, 51):
        if L / (2 * n) <= b and n > 1:
            break
        zp, zq, zr, B = rigid_chain(1, eta, n, L, b)
        # the segments' shares add up to the whole fiber's drag exactly: the totals,
        # sums of n positive terms, agree to round-off, n eps (a factor 10 of margin)
        for got, want in zip((zp, zq, zr), target):
            assert got == pytest.approx(want, rel=10 * n * EPS)
        # T depends on 1 - B (r_e^2 = (1 + B)/(1 - B)): B's round-off n eps grows by 1/(1 - B)
        assert jeffery_period(B) == pytest.approx(T_target, rel=10 * n * EPS / (1 - B))


def test_slender_limit_is_batchelors_slender_body_drag():
    """For L/b -> infinity: 2 pi eta L/(ln 2r - 1/2) along, 4 pi eta L/(ln 2r + 1/2)
    across, pi eta L^3/(3 (ln 2r - 1/2)) end over end; the next terms are O(1/ln^3),
    under 0.3% of the leading ones at r = 1e6."""
    eta, b, r = 1.0, 1.0, 1e6
    L = 2 * r * b
    zp, zq, zr, _ = rigid_chain(1, eta, 40, L, b)
    ln = math.log(2 * r)
    assert zp == pytest.approx(2 * math.pi * eta * L / (ln - 0.5), rel=3e-3)
    assert zq == pytest.approx(4 * math.pi * eta * L / (ln + 0.5), rel=3e-3)
    assert zr == pytest.approx(math.pi * eta * L**3 / (3 * (ln - 0.5)), rel=3e-3)


def test_unequal_segments_sum_to_the_fiber():
    """The split holds for any segment lengths: a chain of 2, 1 and 3 length units has
    the fiber's drags, and its drag moments about the middle of its contour."""
    eta, b, lengths = 1.0, 0.05, np.array([2.0, 1.0, 3.0])
    L = lengths.sum()
    tails = np.cumsum(lengths) - lengths
    c = [segment_drag(1, eta, 1.0, li / 2, b, L, t) for li, t in zip(lengths, tails)]
    s = tails + lengths / 2 - L / 2
    K = sum(ck[1] * sk**2 for ck, sk in zip(c, s))
    f = spheroid(L / 2, b)
    assert sum(ck[1] for ck in c) == pytest.approx(6 * math.pi * eta * L / 2 * f["YA"], rel=1e-12)
    assert K + sum(ck[3] for ck in c) == pytest.approx(8 * math.pi * eta * (L / 2) ** 3 * f["YC"], rel=1e-12)
    assert K + sum(ck[4] for ck in c) == pytest.approx(8 * math.pi * eta * (L / 2) ** 3 * f["YH"], rel=1e-12)


def test_segment_model_drag_grows_with_n_seg():
    """'drag segment' (each segment its own spheroid): the chain's drag across the axis
    against the fiber's slender-body value grows with n_seg (the convergence problem the
    fiber model removes), and one segment is the same spheroid in both models."""
    eta, b, L = 1.0, 40e-6, 3e-3
    r = L / (2 * b)
    sbt_perp = 4 * math.pi * eta * L / (math.log(2 * r) + 0.5)
    ratios = [rigid_chain(0, eta, n, L, b)[1] / sbt_perp for n in (5, 10, 25)]
    assert ratios[0] > 1.4 and ratios[1] > ratios[0] + 0.3 and ratios[2] > ratios[1] + 0.8
    assert np.allclose(segment_drag(0, eta, 1.0, L / 2, b, L, 0.0), segment_drag(1, eta, 1.0, L / 2, b, L, 0.0),
                       rtol=1e-13)


def stresslet(model, eta, l, b, L, t, p, E, dw) -> np.ndarray:
    out = (D * 9)()
    fibercore().fibercore_segment_stresslet(model, D(eta), D(1.0), D(l), D(b), D(L), D(t), (D * 3)(*p),
                                            (D * 9)(*E.ravel()), (D * 3)(*dw), out)
    return np.array(out).reshape(3, 3)


def deviator(S: np.ndarray) -> np.ndarray:
    return S - np.trace(S) / 3 * np.eye(3)


@pytest.mark.parametrize("n", [1, 2, 7, 50])
def test_rigid_chain_stresslet_is_the_whole_fibers(n):
    """A rigid straight chain in a strain E turning at Omega - dw: the moments of its
    segment forces about the centre (as fix fiber/stokes sums them) plus the segments'
    own stresslets equal the stresslet of the whole fiber's spheroid (up to the
    isotropic part, which the pressure takes)."""
    eta, b, L = 0.8, 0.05, 3.0
    rng = np.random.default_rng(n)
    p = rng.normal(size=3)
    p /= np.linalg.norm(p)
    E = rng.normal(size=(3, 3))
    E = 0.5 * (E + E.T)
    E -= np.trace(E) / 3 * np.eye(3)
    dw = rng.normal(size=3)
    l = L / (2 * n)
    S = np.zeros((3, 3))
    for k in range(n):
        zt_par, zt_perp = segment_drag(1, eta, 1.0, l, b, L, 2 * k * l)[:2]
        Zt = zt_par * np.outer(p, p) + zt_perp * (np.eye(3) - np.outer(p, p))
        s_k = (k - (n - 1) / 2) * 2 * l
        f = Zt @ (s_k * (E @ p + np.cross(dw, p)))      # drag on segment k, relative velocity s_k (G p - w x p)
        S += 0.5 * (np.outer(s_k * p, f) + np.outer(f, s_k * p)) + stresslet(1, eta, l, b, L, 2 * k * l, p, E, dw)
    out = (D * 9)()
    fibercore().fibercore_spheroid_stresslet(D(eta), D(L / 2), D(b), (D * 3)(*p), (D * 9)(*E.ravel()),
                                             (D * 3)(*dw), out)
    want = np.array(out).reshape(3, 3)
    assert np.allclose(deviator(S), deviator(want), rtol=0, atol=1e-10 * np.abs(want).max())


def test_cross_axis_drag_grows_towards_the_ends_and_no_own_rotation_in_the_limit():
    """The end correction is an end-weighted line drag c(u) ~ 1 + alpha u^2, not a
    rotational drag of each segment: a segment's own rotational drag vanishes as
    (2l)^3 when the chain is refined (so bending is resisted by c alone), its drag
    across the axis rises towards the ends, and the chain stays symmetric."""
    eta, b, L = 1.0, 0.04, 3.0
    n = 40
    l = L / (2 * n)
    c = np.array([segment_drag(1, eta, 1.0, l, b, L, 2 * k * l) for k in range(n)])
    assert np.allclose(c[:, 1], c[::-1, 1], rtol=1e-12) and c[0, 1] > 2 * c[n // 2, 1]
    assert np.allclose(c[:, 0], c[0, 0], rtol=1e-12)          # along the axis: by length
    fine = segment_drag(1, eta, 1.0, l / 10, b, L, L / 2 - l / 10)[3]
    # (2l)^3 to leading order; the next term is alpha (l/L)^2 relative
    assert fine == pytest.approx(segment_drag(1, eta, 1.0, l, b, L, L / 2 - l)[3] / 1000, rel=2e-3)
