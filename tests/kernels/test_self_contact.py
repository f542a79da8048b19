"""Self-contact exclusion rule (fiber_selfcontact.h, docs/model.md section 5.1): pairs
of one fiber whose surface gap in the rest shape is below h_cut + the smaller radius
never interact, adjacent pairs always excluded.  Checked against the straight
fiber's closed form and, for helices, arcs and kinks, against gaps of the rest shape
computed here by dense sampling of the segment axes."""
from __future__ import annotations

import numpy as np
import pytest

from pyfiberlmp.fibers import from_joint_angles
from pyfiberlmp.model import self_contact_exclusions

L, B, H = 3.0, 0.04, 0.02          # the 3 mm x 80 um fiber (mm), cutoff 20 um


@pytest.mark.parametrize("n", [2, 5, 10, 30, 37, 50, 100])
def test_straight_fiber_excludes_pairs_within_cutoff_plus_radius(n):
    """Segments m apart on a straight fiber: gap 2l (m - 1) - 2b."""
    l = L / (2 * n)
    got = set(self_contact_exclusions([l] * n, B, 0.0, 0.0, H))
    want = {(i, j) for i in range(n) for j in range(i + 1, n)
            if j == i + 1 or 2 * l * (j - i - 1) - 2 * B < H + B}
    assert got == want
    if n == 30:     # gap 20 um (the cutoff) two apart: excluded; 120 um three apart: kept
        assert (0, 2) in got and (0, 3) not in got


def sampled_gap(f, i: int, j: int, samples: int = 2001) -> float:
    """Points of axis i against their exact closest points on axis j."""
    p = f.axes
    a = f.centres[i] + np.outer(np.linspace(-1, 1, samples) * f.half_length[i], p[i])
    t = np.clip((a - f.centres[j]) @ p[j], -f.half_length[j], f.half_length[j])
    d = np.linalg.norm(a - f.centres[j] - np.outer(t, p[j]), axis=1).min()
    return d - f.radius[i] - f.radius[j]


@pytest.mark.parametrize("n,theta,phi", [(12, 0.9, 0.8), (40, 0.25, 0.2), (100, 0.1, 0.08), (20, 0.3, 0.0)])
def test_curved_rest_shapes_exclude_exactly_the_close_pairs(n, theta, phi):
    """Helices (phi != 0) and an arc: the rule against the sampled rest-shape gaps,
    skipping pairs within sampling error of the threshold."""
    l = L / (2 * n)
    f = from_joint_angles([l] * n, B, theta, phi)
    got = set(self_contact_exclusions([l] * n, B, theta, phi, H))
    tol = 2 * l / 2000
    checked = 0
    for i in range(n):
        for j in range(i + 2, n):
            far = np.linalg.norm(f.centres[i] - f.centres[j]) - 2 * l - 2 * B
            g = far if far > 2 * (H + B) else sampled_gap(f, i, j)
            if abs(g - (H + B)) < 2 * tol:
                continue
            assert ((i, j) in got) == (g < H + B), (i, j, g)
            checked += 1
    assert checked > 0 and all((i, i + 1) in got for i in range(n - 1))


def test_kink_excludes_the_pairs_it_brings_close():
    """A sharp kink (170 deg) brings the segments either side of it together at rest:
    they are excluded; the same pairs on the straight fiber are not."""
    n, l = 10, 0.15
    thetas = np.zeros(n - 1)
    thetas[4] = np.radians(170.0)
    kinked = set(self_contact_exclusions([l] * n, B, thetas, 0.0, H))
    straight = set(self_contact_exclusions([l] * n, B, 0.0, 0.0, H))
    assert (3, 6) in kinked and (3, 6) not in straight
    assert straight < kinked
