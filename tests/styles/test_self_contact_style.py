"""pair_style fiber/contact between segments of one fiber (docs/model.md section 5.1):
a straight or helical fiber at rest has no contacts with itself at any n_seg (its
rest-shape pairs are excluded), a fiber folded onto itself does."""
from __future__ import annotations

import numpy as np
import pytest

from pyfiberlmp.datafile import Box
from pyfiberlmp.deck import Contacts, Dynamics
from pyfiberlmp.fibers import Fiber, JointType, from_points, from_rest_shape
from pyfiberlmp.model import self_contact_exclusions
from pyfiberlmp.system import FiberSystem

L, B, H = 3.0, 0.04, 0.02          # the 3 mm x 80 um fiber of the two-fiber scene (mm), cutoff 20 um
LAW = Contacts(F0=1.0, a=1.0 / 0.001, h_cut=H, mu_s=0.5, mu_k=0.4, kt=100.0)


def contacts_at_rest(tmp_path, fiber: Fiber, joint: JointType) -> np.ndarray:
    dyn = Dynamics(eta=1.0, dt=1e-6, ghost_cutoff=L + 1, drag="fiber")
    fs = FiberSystem(tmp_path, [fiber], [joint], dyn, Box.cube(2 * L + 2), contacts=LAW)
    try:
        fs.evaluate()
        return fs.contact_rows()
    finally:
        fs.close()


@pytest.mark.parametrize("n", [5, 30, 40, 100])
@pytest.mark.parametrize("bend,twist", [(0.0, 0.0), (2.0, 1.5)])     # straight; helix (rad per mm)
def test_fiber_at_rest_does_not_touch_itself(tmp_path, n, bend, twist):
    l = L / (2 * n)
    theta, phi = bend * 2 * l, twist * 2 * l
    joint = JointType(1.0, 1.0, theta, phi)
    rows = contacts_at_rest(tmp_path, from_rest_shape(n, l, B, theta, phi), joint)
    assert len(rows) == 0
    # n = 30: segments two apart sit at the cutoff; n >= 38 they overlap at rest
    if bend == 0.0 and n >= 30:
        assert (0, 2) in self_contact_exclusions([l] * n, B, theta, phi, H)


def test_folded_fiber_touches_itself(tmp_path):
    """A hairpin: two straight legs of 2l = 0.09 mm segments 0.09 mm apart (gap 10 um
    < h_cut), joined by one segment; the rest shape is straight.  Only the pairs the
    rest shape brings close (at most 2 apart along the chain) are excluded: each leg
    segment but the last faces one of the other leg along its length (the last pair is
    two apart across the bend).  Where two legs' joints face each other the segments
    also touch end to end, the end of those line contacts: counted once (section 5.1)."""
    m, step = 8, 0.09
    leg = [(step * k, 0.0, 0.0) for k in range(m + 1)]
    back = [(step * (m - k), step, 0.0) for k in range(m + 1)]
    fiber = from_points(np.array(leg + back), B)
    n = fiber.n_seg
    rows = contacts_at_rest(tmp_path, fiber, JointType(1.0, 1.0))
    assert len(rows) == m - 1
    pairs = {tuple(sorted((int(r[0]) - 1, int(r[1]) - 1))) for r in rows}
    excluded = set(self_contact_exclusions(fiber.half_length, B, 0.0, 0.0, H))
    assert pairs and not pairs & excluded
    assert all(j - i > 2 for i, j in pairs) and max(j - i for i, j in pairs) == n - 1
