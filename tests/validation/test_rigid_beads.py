"""Bead shells of curved and kinked rigid tubes (a U once lost the beads on the inside of
its bend) and the sweep's extrapolation guards.

Geometry: the tube of radius b around a polyline is the set of points at distance b
from it (union of capsules), so "on the surface", "inside" and "covered" are checked
against that distance, with surface points sampled independently of the bead builder.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from pyfiberlmp.rigid import shapes, sweep
from pyfiberlmp.rigid.beads import polyline_nearest, tube_shell
from pyfiberlmp.rigid.resistance import extrapolate

# Spacings (units of b) of the shipped scene and of the default series.
SPACINGS = (0.7, 0.55, 0.45)

# A few shapes spanning the catalog's range: the tight U at r_p = 5 (arc 180), an
# almost closed arc, a coil whose curvature radius is close to b, sharp kinks, r_p = 50.
CASES = [
    ("arc180", lambda: shapes.Centreline.arc(1.0, np.pi), 5.0),
    ("arc330", lambda: shapes.Centreline.arc(1.0, np.deg2rad(330.0)), 5.0),
    ("helix", lambda: shapes.Centreline.helix(1.0, 0.08, 0.35), 5.0),
    ("kinked", lambda: shapes.Centreline.kinked(1.0, [0.33, 0.66], np.deg2rad([40.0, -60.0])), 10.0),
    ("kink120", lambda: shapes.Centreline.kinked(1.0, [0.5], [np.deg2rad(120.0)]), 10.0),
    ("arc90", lambda: shapes.Centreline.arc(1.0, np.pi / 2), 50.0),
]


def surface_points(c, b, density, rng):
    """Random points on the tube surface: on every segment's cylinder and the spheres of
    the ends and kinks, kept when no other part of the tube is closer than b."""
    out = []
    for p0, p1 in zip(c.points[:-1], c.points[1:]):
        length = np.linalg.norm(p1 - p0)
        t = (p1 - p0) / length
        n1 = np.cross(t, [0.3, 0.5, 0.8])
        n1 /= np.linalg.norm(n1)
        n2 = np.cross(t, n1)
        k = max(4, int(density * 2 * np.pi * b * length))
        u, ph = rng.random(k) * length, rng.random(k) * 2 * np.pi
        out.append(p0 + u[:, None] * t + b * (np.cos(ph)[:, None] * n1 + np.sin(ph)[:, None] * n2))
    # joint spheres at the ends and sharp vertices (elsewhere the cylinders meet)
    sharp = np.concatenate([[True], c.turning_angles() > np.deg2rad(10.0), [True]])
    g = rng.normal(size=(sharp.sum(), max(4, int(density * 4 * np.pi * b * b)), 3))
    out.append((c.points[sharp, None] + b * g / np.linalg.norm(g, axis=-1, keepdims=True))
               .reshape(-1, 3))
    x = np.vstack(out)
    return x[polyline_nearest(x, c.points)[1] >= b * (1 - 1e-9)]


@pytest.fixture(scope="module")
def shells():
    out = {}
    for name, build, rp in CASES:
        c = build()
        b = c.length / (2 * rp)
        out[name] = (c, b, [tube_shell(c, b, h * b) for h in SPACINGS])
    return out


@pytest.mark.parametrize("name", [n for n, _, _ in CASES])
def test_bead_count_grows_as_inverse_spacing_squared(shells, name):
    _, _, sh = shells[name]
    for (h1, s1), (h2, s2) in zip(zip(SPACINGS, sh), zip(SPACINGS[1:], sh[1:])):
        assert (s2.n / s1.n) / (h1 / h2) ** 2 == pytest.approx(1.0, abs=0.10)


@pytest.mark.parametrize("name", [n for n, _, _ in CASES])
def test_beads_on_surface_none_inside(shells, name):
    c, b, sh = shells[name]
    for s in sh:
        d = polyline_nearest(s.positions, c.points)[1]
        assert np.all(np.abs(d / b - 1.0) < 1e-9)


@pytest.mark.parametrize("name", [n for n, _, _ in CASES])
def test_beads_cover_the_surface(shells, name):
    c, b, sh = shells[name]
    rng = np.random.default_rng(7)
    for h, s in zip(SPACINGS, sh):
        y = surface_points(c, b, 20.0 / (h * b) ** 2, rng)
        gap = cKDTree(s.positions).query(y)[0].max()
        assert gap < h * b


def test_u_keeps_its_inner_beads(shells):
    """The U at r_p = 5, whose shells once lost the beads on the inside of the bend, gains
    beads like the straight fiber does."""
    _, b, sh = shells["arc180"]
    straight = [tube_shell(shapes.Centreline.straight(1.0), b, h * b).n for h in SPACINGS]
    assert sh[1].n / sh[0].n == pytest.approx(straight[1] / straight[0], rel=0.05)


# --- extrapolation guards ---------------------------------------------------------------

@pytest.fixture(scope="module")
def rod_shells():
    """A short rod (r_p = 2.5) at three spacings, and its finest shell with the beads of
    one side removed: what the old rule did on the inside of bends. The radius follows
    from the bead count, as for any shell."""
    c = shapes.Centreline.straight(1.0)
    b = 0.2
    sh = [tube_shell(c, b, h * b) for h in (0.9, 0.75, 0.6)]
    fine = sh[-1]
    keep = fine.positions[:, 1] > -0.5 * b
    broken = type(fine)(fine.positions[keep], 0.5 * np.sqrt(fine.area / keep.sum()),
                        fine.centre, fine.volume, fine.area)
    return sh, broken


def test_guard_passes_a_smooth_extrapolation(rod_shells):
    fit = extrapolate(rod_shells[0], order=1)
    assert fit.residual < sweep.RESIDUAL_TOL and fit.step < sweep.STEP_TOL
    assert sweep.check_result("straight", fit, 0.9, 3.0) == []


def test_guard_flags_a_shell_that_lost_beads(rod_shells):
    sh, broken = rod_shells
    fit = extrapolate(sh[:-1] + [broken], order=1)
    assert fit.residual > sweep.RESIDUAL_TOL
    assert "residual" in sweep.check_result("straight", fit, 0.9, 3.0)
    two = extrapolate([sh[1], broken], order=1)  # exactly determined: the step guards
    assert two.residual is None
    assert sweep.check_result("straight", two, 0.9, 3.0) == ["step"]


def test_guard_flags_implausible_b_and_eta(rod_shells):
    fit = extrapolate(rod_shells[0], order=1)
    assert sweep.check_result("arc", fit, -0.99, 3.0) == ["B"]
    assert sweep.check_result("arc", fit, 0.7, 0.56) == ["eta"]


def test_sweep_warns_and_marks_row(rod_shells, monkeypatch):
    from pyfiberlmp.scenes import parse_scene
    sh, broken = rod_shells
    monkeypatch.setattr(sweep, "tube_resistance",
                        lambda *a, **k: extrapolate([sh[1], broken], order=1))
    scene = parse_scene({
        "model": {"spacings": [0.75, 0.6], "aspect_ratios": [2.5]},
        "ensemble": {"orientations": 4, "replicates": 2, "periods": 0.5, "dstrain": 0.1},
        "shapes": [{"name": "rod", "kind": "straight"}]})
    with pytest.warns(sweep.ImplausibleResultWarning, match="rod r_p=2.5: failed"):
        (row,) = sweep.sweep_shapes(scene)
    # the broken extrapolation is not even positive definite: no orbits are run on it
    assert row["flags"] == ["not_positive", "step"] and row["fit_residual"] is None
    assert np.isnan(row["intrinsic_viscosity"])
    assert row["n_beads"] == [sh[1].n, broken.n] and len(row["shell_seconds"]) == 2
