"""Unit tests of the plugin's small kernels (fiber_math.h, banded_solver.h)
through libfibercore, against scipy and numpy."""
import ctypes

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pyfiberlmp._runtime import fibercore

D = ctypes.c_double


def rotate_by(q, v):
    a = (D * 4)(*q)
    fibercore().fibercore_quat_rotate_by(a, (D * 3)(*v))
    return np.array(a[:])


def test_quaternion_rotation_and_axis_match_scipy():
    rng = np.random.default_rng(2)
    for _ in range(100):
        r0 = Rotation.random(random_state=rng)
        v = rng.normal(size=3) * rng.uniform(0, 3)
        q = rotate_by(r0.as_quat(scalar_first=True), v)
        expect = Rotation.from_rotvec(v) * r0      # lab-frame rotation applied after r0
        assert np.allclose(Rotation.from_quat(q, scalar_first=True).as_matrix(), expect.as_matrix(), atol=1e-13)
        p = (D * 3)()
        fibercore().fibercore_quat_axis((D * 4)(*q), p)
        assert np.allclose(p[:], expect.apply([0.0, 0.0, 1.0]), atol=1e-13)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-5, 0.3, 2.0, np.pi - 1e-4, np.pi - 1e-9])
def test_log_map_inverts_the_rotation_up_to_pi(angle):
    rng = np.random.default_rng(int(angle * 1e3))
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        v = angle * axis
        out = (D * 3)()
        fibercore().fibercore_quat_log((D * 4)(*Rotation.from_rotvec(v).as_quat(scalar_first=True)), out)
        assert np.allclose(out[:], v, atol=1e-7 if angle > 3 else 1e-12)


@pytest.mark.parametrize("n, kl, ku", [(60, 11, 11), (40, 3, 7), (40, 7, 0), (30, 0, 5), (12, 0, 0)])
def test_banded_solver_with_pivoting_matches_dense_solve(n, kl, ku):
    # unequal bands and bands without sub- or super-diagonals (the sweeps' runs have
    # kl and kl + ku entries: none for a diagonal system)
    rng = np.random.default_rng(7)
    a = rng.normal(size=(n, n))
    i, j = np.indices((n, n))
    a[(j < i - kl) | (j > i + ku)] = 0.0
    if kl > 0 and ku > 0:
        a[np.arange(0, n, 3), np.arange(0, n, 3)] = 0.0      # zero pivots force row exchanges
    else:    # triangular: regular only with its whole diagonal
        a[np.arange(n), np.arange(n)] += 3.0 * np.sign(a.diagonal())
    x = rng.normal(size=n)
    b = (D * n)(*(a @ x))
    assert fibercore().fibercore_banded_solve(n, kl, ku, (D * (n * n))(*a.ravel()), b) == 1
    assert np.allclose(b[:], x, rtol=1e-10, atol=1e-10)
