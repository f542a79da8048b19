"""The pair's early rejection (FiberGeometry::farther_than through libfibercore): it
may only reject pairs whose axes are farther apart than the contact reach d, so that
skipping closest_points for them changes no force; and it rejects most pairs that are
(the reason it exists)."""
from __future__ import annotations

import ctypes

import numpy as np

from kernels.test_contact_geometry import exact_distance, random_pairs, unit  # tests/ is on sys.path
from pyfiberlmp._runtime import fibercore

D3 = ctypes.c_double * 3


def farther_than(xi, pi, li, xj, pj, lj, d) -> bool:
    return bool(fibercore().fibercore_segments_farther_than(D3(*xi), D3(*pi), ctypes.c_double(li), D3(*xj), D3(*pj),
                                                            ctypes.c_double(lj), ctypes.c_double(d)))


def test_never_rejects_a_pair_within_reach():
    rng = np.random.default_rng(3)
    for kind, xi, pi, li, xj, pj, lj in random_pairs(rng, 1400):
        dist = exact_distance(xi, pi, li, xj, pj, lj)
        # reaches just above, at and just below the distance, and far either side
        for d in (dist * (1 + 1e-12), dist, dist * (1 - 1e-7), 0.5 * dist, 2 * dist + 0.1):
            if farther_than(xi, pi, li, xj, pj, lj, d):
                assert dist > d, (kind, dist, d)


def test_rejects_most_random_neighbors_of_a_suspension():
    # isotropic segments of half-length 0.1 with centres within 2 l + d of each other
    # (the bounding spheres overlap), contact reach d = 0.02: about one pair in twenty
    # is within reach; the rejection must leave few of the others to closest_points
    rng = np.random.default_rng(4)
    l, d, n = 0.1, 0.02, 1000
    within = kept = 0
    for _ in range(n):
        xi, pi, pj = np.zeros(3), unit(rng.normal(size=3)), unit(rng.normal(size=3))
        xj = unit(rng.normal(size=3)) * (2 * l + d) * rng.uniform() ** (1 / 3)
        within += exact_distance(xi, pi, l, xj, pj, l) <= d
        kept += not farther_than(xi, pi, l, xj, pj, l, d)
    assert kept >= within
    assert kept < 0.1 * n and kept < 2 * within
