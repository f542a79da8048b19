"""Rigid-particle hydrodynamics (RPY bead shell) against analytic results.

References are docs/validation.md ("Rigid-particle hydrodynamics (RPY bead-shell)"),
docs/model.md section 3 (Kim & Karrila spheroid functions) and, for cylinders, the
boundary-integral solution of pyfiberlmp.rigid.axisym (checked here on the exact bodies).
"""

from __future__ import annotations

import argparse
import functools
import json

import numpy as np
import pytest

from pyfiberlmp.rigid import axisym, cli, measures, orbits, shapes
from pyfiberlmp.rigid.beads import BeadShell, spheroid_shell, tube_shell
from pyfiberlmp.rigid.resistance import (
    GrandResistance,
    shell_resistance,
    spheroid_resistance,
    to_five,
    tube_resistance,
)
from pyfiberlmp.rigid.rpy import rpy_mobility
from pyfiberlmp.scenes import parse_scene

Z = np.array([0.0, 0.0, 1.0])


def rel(a, b):
    return abs(a / b - 1.0)


@pytest.fixture(scope="module")
def spheroids():
    """Extrapolated resistances of the sphere and prolate spheroids p = 2, 5 (b = 1)."""
    return {p: spheroid_resistance(float(p), 1.0).resistance for p in (1, 2, 5)}


def kk_exact(p):
    """Kim & Karrila resistance functions, written out from docs/model.md section 3."""
    e = np.sqrt(1.0 - 1.0 / p**2)
    le = np.log((1 + e) / (1 - e))
    return dict(
        XA=8 / 3 * e**3 / (-2 * e + (1 + e**2) * le),
        YA=16 / 3 * e**3 / (2 * e + (3 * e**2 - 1) * le),
        XC=4 / 3 * e**3 * (1 - e**2) / (2 * e - (1 - e**2) * le),
        YC=4 / 3 * e**3 * (2 - e**2) / (-2 * e + (1 + e**2) * le),
        YH=4 / 3 * e**5 / (-2 * e + (1 + e**2) * le),
    )


# --- RPY mobility -------------------------------------------------------------------

def test_rpy_pair_blocks_match_wajnryb_formulas():
    s, eta = 0.7, 1.3
    for r in (3.0 * s, 2.0 * s, 1.2 * s):
        m = rpy_mobility(np.array([[0.0, 0.0, 0.0], [r, 0.0, 0.0]]), s, eta)
        if r >= 2 * s:
            c_i = (1 + 2 * s**2 / (3 * r**2)) / (8 * np.pi * eta * r)
            c_r = (1 - 2 * s**2 / r**2) / (8 * np.pi * eta * r)
        else:
            c_i = (1 - 9 * r / (32 * s)) / (6 * np.pi * eta * s)
            c_r = (3 * r / (32 * s)) / (6 * np.pi * eta * s)
        expected = c_i * np.eye(3) + c_r * np.diag([1.0, 0.0, 0.0])
        assert np.allclose(m[:3, 3:], expected, rtol=1e-12)
        assert np.allclose(m[:3, :3], np.eye(3) / (6 * np.pi * eta * s), rtol=1e-12)


def test_rpy_positive_definite_for_overlapping_beads():
    rng = np.random.default_rng(1)
    x = rng.uniform(0.0, 1.0, (60, 3))  # radius 0.3: most pairs overlap
    assert np.linalg.eigvalsh(rpy_mobility(x, 0.3)).min() > 0.0


# --- sphere -------------------------------------------------------------------------

def test_sphere_friction_and_einstein_viscosity(spheroids):
    res = spheroids[1]
    assert max(rel(f, 6 * np.pi) for f in np.diag(res.A)) < 0.005
    assert max(rel(f, 8 * np.pi) for f in np.diag(res.C)) < 0.01
    q = orbits.quat_aligning(Z, [1.0, 1.0, 0.0])
    assert rel(orbits.intrinsic_viscosity_orbit(res, q, 1.0), 2.5) < 0.01


def test_resistance_is_objective_under_rotation():
    """Building the shell rotated equals rotating the body-frame resistance."""
    shell = spheroid_shell(2.0, 1.0, 0.5)
    rot = orbits.quat_to_matrix(orbits.quat_aligning(Z, [1.0, 2.0, 0.5]))
    turned = BeadShell(shell.positions @ rot.T, shell.radius, shell.centre,
                       shell.volume, shell.area)
    body = GrandResistance(shell_resistance(shell), 1.0, shell.volume, shell.centre)
    assert np.allclose(body.rotated(rot).matrix, shell_resistance(turned), rtol=1e-9,
                       atol=1e-9 * np.abs(body.matrix).max())


# --- prolate spheroids ----------------------------------------------------------------

@pytest.mark.parametrize("p", [2, 5])
def test_spheroid_resistance_matches_kim_karrila(spheroids, p):
    res, k, a = spheroids[p], kk_exact(float(p)), float(p)
    assert rel(res.A[2, 2], 6 * np.pi * a * k["XA"]) < 0.01
    assert rel(res.A[0, 0], 6 * np.pi * a * k["YA"]) < 0.01
    assert rel(res.C[2, 2], 8 * np.pi * a**3 * k["XC"]) < 0.01
    assert rel(res.C[0, 0], 8 * np.pi * a**3 * k["YC"]) < 0.01
    # Torque on the fixed body in strain E = e_x e_z + e_z e_x: 8 pi a^3 YH p x (E p).
    e = np.zeros((3, 3))
    e[0, 2] = e[2, 0] = 1.0
    torque = res.coupling_torque_strain @ to_five(e)
    assert rel(torque[1], 8 * np.pi * a**3 * k["YH"]) < 0.01


@pytest.mark.parametrize("p", [2, 5])
def test_spheroid_jeffery_period(spheroids, p):
    assert rel(orbits.orbit_period(spheroids[p], dstrain=0.02),
               2 * np.pi * (p + 1.0 / p)) < 0.01


@pytest.mark.parametrize("p, tumbling, rolling, isotropic",
                         [(2, 2.818, 2.174, 2.573), (5, 3.548, 2.035, 2.936)])
def test_spheroid_intrinsic_viscosity(spheroids, p, tumbling, rolling, isotropic):
    res = spheroids[p]
    period = 2 * np.pi * (p + 1.0 / p)  # one exact period: the window of the average
    q_tumble = orbits.quat_aligning(Z, [1.0, 0.0, 0.0])
    q_roll = orbits.quat_aligning(Z, Z)
    assert rel(orbits.intrinsic_viscosity_orbit(res, q_tumble, period, 0.02), tumbling) < 0.02
    assert rel(orbits.intrinsic_viscosity_orbit(res, q_roll, 1.0, 0.02), rolling) < 0.02
    est = orbits.intrinsic_viscosity_ensemble(res, strain=period, n_per_replicate=64,
                                              dstrain=0.02)
    assert rel(est.mean, isotropic) < 0.02
    assert 0.0 < est.stderr < 0.01 * isotropic


@pytest.mark.parametrize("p, i3", [(1, 1.0), (2, 0.873), (5, 0.753)])
def test_i3_of_spheroid_shells(spheroids, p, i3):
    assert rel(measures.friction_invariant_i3(spheroids[p].A), i3) < 0.01


@pytest.mark.parametrize("p, i3", [(2, 0.873), (5, 0.753), (10, 0.6945)])
def test_i3_of_exact_spheroid_friction(p, i3):
    k = kk_exact(float(p))
    assert measures.friction_invariant_i3(np.diag([k["YA"], k["YA"], k["XA"]])) == \
        pytest.approx(i3, abs=6e-4)  # validation values are rounded to 3-4 digits


# --- boundary-integral reference (pyfiberlmp.rigid.axisym) -------------------------------

@pytest.mark.parametrize("p", [1, 2, 5])
def test_boundary_integral_reference_is_exact_on_sphere_and_spheroids(p):
    """The axisymmetric single-layer solver, 24 panels: sphere and prolate spheroids
    (Kim & Karrila) within 3e-4 (measured <= 1.3e-4)."""
    f = axisym.axisym_friction(axisym.spheroid_curve(float(p), 1.0), 24)
    if p == 1:
        exact = (6 * np.pi, 6 * np.pi, 8 * np.pi)
    else:
        k, a = kk_exact(float(p)), float(p)
        exact = (6 * np.pi * a * k["XA"], 6 * np.pi * a * k["YA"], 8 * np.pi * a**3 * k["YC"])
    for got, ref in zip((f.axial, f.transverse, f.rotation), exact):
        assert rel(got, ref) < 3e-4


@functools.lru_cache(maxsize=None)
def cylinder_bem(p):
    """Boundary-integral friction of the flat-ended cylinder p = L/d (radius 1), 48 panels
    (measured at most 4e-4 from the converged value, benchmarks/bench_rigid.py). Cached per
    p rather than a fixture so that no single test pays for all three (~0.5 s each)."""
    return axisym.axisym_friction(axisym.cylinder_curve(2.0 * p, 1.0), 48)


@pytest.mark.parametrize("p", [2, 3, 5])
def test_boundary_integral_cylinder_is_converged(p):
    """Halving the panels changes the cylinder's friction by < 3e-3 (measured <= 2.3e-3).
    The error falls as ~1/N^3 past 24 panels (observed orders 2.9-3.0 for p = 2-5 over
    24-192 panels, benchmarks/bench_rigid.py), so the 48-panel value is within a third
    of that change, 1e-3, of the limit (measured: 4e-4)."""
    coarse = axisym.axisym_friction(axisym.cylinder_curve(2.0 * p, 1.0), 24)
    for k in ("axial", "transverse", "rotation"):
        assert rel(getattr(coarse, k), getattr(cylinder_bem(p), k)) < 3e-3


# --- straight cylinders: bead shell against the boundary-integral reference -------------

# The shell model's stated accuracy, default series: 0.5% (docs/rigid.md; measured on the
# exact sphere and spheroids p = 2-10, at most 0.3%). The 48-panel reference adds 1e-3.
_CYLINDER_TOL = 0.005 + 1e-3


@pytest.fixture(scope="module")
def cylinders():
    """Flat-ended cylinders, diameter 2, p = L/d = 2, 3, 5 (axis x)."""
    return {p: tube_resistance(shapes.Centreline.straight(2.0 * p), 1.0, caps="flat").resistance
            for p in (2, 3, 5)}


@pytest.mark.parametrize("p", [2, 3, 5])
def test_cylinder_friction_vs_boundary_integral(cylinders, p):
    """Axial, transverse, orientation-averaged (3/tr A^-1) translational and end-over-end
    rotational friction of the bead shell against the boundary-integral solution of the
    same cylinder (measured: within 0.35%; the Tirado-Garcia de la Torre fits are up to 2.7%
    below both, docs/validation.md)."""
    res, ref = cylinders[p], cylinder_bem(p)
    assert rel(res.A[0, 0], ref.axial) < _CYLINDER_TOL
    assert rel(res.A[1, 1], ref.transverse) < _CYLINDER_TOL
    assert rel(res.A[2, 2], ref.transverse) < _CYLINDER_TOL
    assert rel(3.0 / np.trace(np.linalg.inv(res.A)), ref.mean_translation) < _CYLINDER_TOL
    assert rel(res.C[1, 1], ref.rotation) < _CYLINDER_TOL
    assert rel(res.C[2, 2], ref.rotation) < _CYLINDER_TOL


# --- shape measures -------------------------------------------------------------------

@pytest.mark.parametrize("alpha", [np.pi / 2, np.pi, 1.3])
def test_curl_index_of_arc(alpha):
    exact = alpha / (2 * np.sin(alpha / 2)) - 1
    # the polyline chord length is short by (2 deg)^2/24 relative
    assert measures.curl_index(shapes.Centreline.arc(3.0, alpha)) == pytest.approx(exact, abs=1e-4)


def test_curl_index_check_values():
    assert measures.curl_index(shapes.Centreline.arc(1.0, np.pi / 2)) == pytest.approx(0.11072, abs=1e-4)
    assert measures.curl_index(shapes.Centreline.arc(1.0, np.pi)) == pytest.approx(0.57080, abs=1e-4)
    assert measures.curl_index(shapes.Centreline.straight(2.0)) == 0.0


def test_kink_index_counts_classes():
    # one kink per class (weights 1..4) plus one of 5 deg that does not count
    angles = np.deg2rad([15.0, -30.0, 60.0, 5.0, 120.0])
    c = shapes.Centreline.kinked(2.5, [0.15, 0.3, 0.5, 0.7, 0.85], angles)
    assert c.length == pytest.approx(2.5)
    assert measures.kink_index(c) == pytest.approx((1 + 2 + 3 + 4) / 2.5)
    assert measures.kink_index(shapes.Centreline.arc(1.0, np.pi)) == 0.0
    assert measures.kink_index(shapes.Centreline.helix(2.0, 0.2, 0.3)) == 0.0


def test_tube_shell_beads_lie_on_the_surface():
    """Right-angle kink: every bead at distance b from the L-shaped axis, none inside."""
    c = shapes.Centreline.kinked(4.0, [0.5], [np.deg2rad(90.0)])
    sh = tube_shell(c, 0.3, 0.1)
    corner, (a, b) = c.points[1], (c.points[0], c.points[2])

    def seg_dist(x, p0, p1):
        u = np.clip((x - p0) @ (p1 - p0) / ((p1 - p0) @ (p1 - p0)), 0.0, 1.0)
        return np.linalg.norm(x - p0 - u[:, None] * (p1 - p0), axis=1)

    dist = np.minimum(seg_dist(sh.positions, a, corner), seg_dist(sh.positions, corner, b))
    assert np.allclose(dist, 0.3, atol=1e-9)
    nn = np.sort(np.linalg.norm(sh.positions[:, None] - sh.positions[None], axis=-1), 1)[:, 1]
    assert nn.min() > 0.059  # thinning keeps beads apart (0.6 of the spacing)


# --- scene and CLI ----------------------------------------------------------------------

def _scene(**over):
    data = {"model": {"spacings": [0.9, 0.7], "aspect_ratios": [3.0]},
            "ensemble": {"orientations": 8, "replicates": 2, "periods": 1.0,
                         "dstrain": 0.05},
            "shapes": [{"name": "u", "kind": "arc", "angle_deg": 180.0}]}
    for k, v in over.items():
        data[k] = v
    return data


@pytest.mark.parametrize("bad, field", [
    ({"model": {"viscosity": 1.0}}, "model.viscosity"),
    ({"model": {"eta": "1"}}, "model.eta"),
    ({"model": {"length": -1.0}}, "model.length"),
    ({"ensemble": {"orientations": 2.5}}, "ensemble.orientations"),
    ({"shapes": [{"kind": "arc", "angle_deg": -10.0}]}, "shapes[0].angle_deg"),
    ({"shapes": [{"kind": "helix", "coil_radius": 0.1}]}, "shapes[0].pitch"),
    ({"shapes": [{"kind": "straight", "colour": "red"}]}, "shapes[0].colour"),
    ({"shapes": [{"kind": "blob"}]}, "shapes[0].kind"),
    ({"shapes": [{"kind": "straight", "aspect_ratios": [5, -2]}]},
     "shapes[0].aspect_ratios[1]"),
])
def test_scene_validation_names_the_field(bad, field):
    with pytest.raises(ValueError, match=field.replace("[", r"\[").replace("]", r"\]")):
        parse_scene(_scene(**bad))


def test_shipped_scene_is_valid():
    from pathlib import Path
    from pyfiberlmp.scenes import load_scene
    scene = load_scene(Path(__file__).parents[2] / "inputs" / "rigid_shapes.toml")
    assert {s.kind for s in scene.shapes} == {"straight", "arc", "helix", "kinked", "points"}


def test_cli_shape_writes_json_and_plot(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text(
        '[model]\nspacings = [0.9, 0.7]\naspect_ratios = [3.0]\n'
        '[ensemble]\norientations = 8\nreplicates = 2\nperiods = 0.25\ndstrain = 0.05\n'
        '[[shapes]]\nname = "rod"\nkind = "straight"\n')
    parser = argparse.ArgumentParser()
    cli.add_parser(parser.add_subparsers())
    args = parser.parse_args(["shape", str(scene), "--out", str(tmp_path / "o")])
    assert cli.main(args) == 0
    data = json.loads((tmp_path / "o" / "rigid_shapes.json").read_text())
    (row,) = data["results"]
    assert row["shape"] == "rod" and row["curl_index"] == 0.0
    assert (tmp_path / "o" / "rigid_shapes.png").stat().st_size > 0


def test_shipped_scene_runs_shortened():
    """inputs/rigid_shapes.toml end to end at coarse resolution and a short
    ensemble: every shape has a physical outcome ([eta] above the sphere's 2.5,
    I3 in (0, 1], curl index >= 0, zero for the straight fiber)."""
    import dataclasses
    from pathlib import Path
    from pyfiberlmp.scenes import load_scene
    from pyfiberlmp.rigid.sweep import sweep_shapes
    scene = load_scene(Path(__file__).parents[2] / "inputs" / "rigid_shapes.toml")
    short = dataclasses.replace(
        scene, model=dataclasses.replace(scene.model, spacings=(0.9, 0.7)),
        ensemble=dataclasses.replace(scene.ensemble, orientations=8, replicates=2, periods=0.5, dstrain=0.05),
        shapes=tuple(dataclasses.replace(s, aspect_ratios=(5.0,)) for s in scene.shapes))
    rows = sweep_shapes(short)
    assert {r["shape"] for r in rows} == {s.name for s in scene.shapes}
    for r in rows:
        assert r["intrinsic_viscosity"] > 2.5
        assert 0.0 < r["i3"] <= 1.0
        assert r["curl_index"] >= 0.0
    assert next(r for r in rows if r["shape"] == "straight")["curl_index"] == pytest.approx(0.0, abs=1e-12)
