"""The share of a contact near a joint (contact_joint.h through libfibercore,
docs/model.md section 5.1): one contact on a straight joint and at a convex corner,
two where the feet on the legs are a radius apart, one passed from leg to leg in
between, and continuous where a foot leaves its leg."""
from __future__ import annotations

import ctypes

import numpy as np
import pytest

from pyfiberlmp._runtime import fibercore

TOL, ELL = 1e-9, 0.25


def share(su: float, sw: float, u_lower: bool = True) -> float:
    f = fibercore().fibercore_joint_share
    f.restype = ctypes.c_double
    return f(ctypes.c_double(su), ctypes.c_double(sw), ctypes.c_double(TOL), ctypes.c_double(ELL),
             ctypes.c_int(int(u_lower)))


def ramp(d: float) -> float:
    q = min(1.0, (d - TOL) / ELL)
    return q * q * (3 - 2 * q)


@pytest.mark.parametrize("s", [0.3, 1e-6, 0.0])
def test_straight_joint_and_convex_corner_are_one_contact(s):
    # straight: one foot, s_w = -s_u; corner: both beyond the joint (D < 0); the more
    # interior pair holds it, a tie (both at the joint) the lower ID
    for su, sw in ((s, -s), (-0.1 + s, -0.1 - s)):
        a, b = share(su, sw, True), share(sw, su, False)
        assert a + b == 1.0 and (a == 1.0 if su > sw else s == 0.0 and a == 1.0)


def test_feet_a_radius_apart_are_two_contacts():
    for su in (0.0, 0.1, ELL + TOL, 1.0):
        assert share(su, ELL + TOL - su) == pytest.approx(1.0, abs=1e-12)
        assert share(-0.05, ELL + 0.06) == 1.0    # a foot beyond its end, the other a radius away


@pytest.mark.parametrize("d", [0.01, 0.1, 0.2])
def test_closer_feet_share_one_contact_in_proportion_to_their_positions(d):
    rho = ramp(d)
    for su in np.linspace(0.0, d, 7):
        a, b = share(su, d - su), share(d - su, su, False)
        assert a == pytest.approx(rho + (1 - rho) * su / d, rel=1e-12)
        assert a + b == pytest.approx(1 + rho, rel=1e-12)


def test_the_share_is_continuous_where_a_foot_leaves_its_leg():
    # su through 0 with D fixed (the foot on u's line passes the joint): rho on both sides
    d = 0.1
    eps = np.array([-1e-9, -1e-12, 0.0, 1e-12, 1e-9])
    values = np.array([share(e, d - e) for e in eps])
    assert np.allclose(values, ramp(d), rtol=0, atol=2e-8)
    # D through tol with su > sw: the straight rule's 1 meets rho + (1 - rho) * 1 = 1
    assert share(0.05, -0.05 + 0.5 * TOL) == 1.0 and share(0.05, -0.05 + 2 * TOL) == pytest.approx(1.0, abs=1e-12)
