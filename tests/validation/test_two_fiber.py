"""Two-fiber contact (SI units): a stiff CAP fiber settling across a fixed fiber in
silicone oil pivots about the contact as the rigid-chain solution says, slips where
its tangential weight first exceeds mu_s times the normal load, and every time of
the run scales as eta / ((rho_p - rho_f) g).  Analytic values from the chain's own
segment coefficients (pyfiberlmp.two_fiber.PivotModel, docs/contacts_scenes.md), in
the fiber-level drag (the default) and the seeds' per-segment drag."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from pyfiberlmp.model import SegmentDrag, spheroid_functions
from pyfiberlmp.scenes import load_scene, run_scene
from pyfiberlmp.two_fiber import TwoFiberContact, run

HALF = 1.5e-3      # L/2 of the 3 mm fiber
INPUT = Path(__file__).resolve().parents[2] / "inputs" / "two_fiber_contact.toml"


def chain_coefficients(c: TwoFiberContact) -> tuple[float, float]:
    """zeta_perp = sum zt_perp, zeta_rot = sum zt_perp s_k^2 + sum zr_perp, recomputed here."""
    segs = [SegmentDrag.in_model(c.drag, c.eta, c.half_length, c.radius, c.length, 2 * k * c.half_length)
            for k in range(c.n_seg)]
    s = [(k - (c.n_seg - 1) / 2) * 2 * c.half_length for k in range(c.n_seg)]
    return (sum(d.zt_perp for d in segs),
            sum(d.zt_perp * x * x for d, x in zip(segs, s)) + sum(d.zr_perp for d in segs))


def test_pivot_follows_the_rigid_chain_rolling_on_the_fixed_fiber(tmp_path):
    c = TwoFiberContact(e0=0.35 * HALF, theta0=math.radians(5.0), mu_s=0.5, mu_k=0.4)
    r = run(tmp_path, c, t_end=40.0, stop_at_slip=True)
    assert r.slip_index is not None and r.slip_index > 100
    stick = slice(1, r.slip_index)
    model = c.pivot_model()
    zeta_perp, zeta_rot = chain_coefficients(c)
    assert model.zeta_perp == pytest.approx(zeta_perp, rel=1e-12)
    assert model.zeta_rot == pytest.approx(zeta_rot, rel=1e-12)
    assert model.weight == pytest.approx(272.0 * 9.81 * math.pi * 40e-6**2 * 3e-3, rel=1e-12)
    # the axes stay 2b + h apart with h the gap at the pivot's normal load
    assert 2 * c.radius < model.roll_radius < 2 * c.radius + c.contact.rest_gap + c.contact.decay_length
    theta = model.angle(r.t)
    turned = theta[stick] - c.theta0
    assert turned[-1] > math.radians(10.0)
    assert np.max(np.abs(r.angle[stick] - theta[stick]) / turned) < 0.01
    # the contact moves along the fiber by -d dtheta (rolling), ~25 um here
    rolled = model.roll_radius * turned
    assert np.max(np.abs(r.position[stick] - model.position(r.angle[stick]))) < 0.01 * rolled[-1]
    assert r.position[r.slip_index - 1] < c.e0 - 0.5 * rolled[-1]


@pytest.mark.parametrize("e_frac,mu_s,drag", [(0.2, 0.5, "fiber"), (0.35, 0.5, "fiber"), (0.35, 0.8, "fiber"),
                                               (0.35, 0.5, "segment")])
def test_slip_where_tangential_weight_first_beats_static_friction(tmp_path, e_frac, mu_s, drag):
    c = TwoFiberContact(e0=e_frac * HALF, theta0=math.radians(3.0), mu_s=mu_s, mu_k=0.8 * mu_s, drag=drag)
    r = run(tmp_path, c, t_end=80.0, stop_at_slip=True)
    assert r.slip_angle is not None
    zeta_perp, zeta_rot = chain_coefficients(c)
    e_s = r.slip_position
    # normal load W cos(theta) zeta_rot / (zeta_rot + zeta_perp e^2), tangential W sin(theta)
    expected = math.atan(mu_s / (1.0 + zeta_perp * e_s**2 / zeta_rot))
    assert abs(r.slip_angle - expected) < math.radians(0.5)
    assert abs(r.slip_angle - c.pivot_model().slip_angle(mu_s)) < math.radians(0.5)
    if drag == "fiber":
        # the whole fiber's spheroid: zeta_perp / zeta_rot = 6 pi eta A YA / (8 pi eta A^3 YC), A = L/2
        f = spheroid_functions(HALF, c.radius)
        assert zeta_perp / zeta_rot == pytest.approx(6 * f["YA"] / (8 * HALF**2 * f["YC"]), rel=1e-10)
    else:
        # line drag would give 1 + 12 e^2 / L^2: the chain's end-over-end drag is close to it
        assert zeta_perp * e_s**2 / zeta_rot == pytest.approx(12 * e_s**2 / (2 * HALF) ** 2, rel=0.02)


def test_times_scale_as_viscosity_over_density_difference(tmp_path):
    base = TwoFiberContact(e0=0.3 * HALF, theta0=math.radians(5.0), mu_s=0.4, mu_k=0.3)
    variants = [base, dataclasses.replace(base, kinematic_viscosity=2.0 * base.kinematic_viscosity),
                dataclasses.replace(base, rho_fiber=base.rho_fluid + 1.7 * base.drho)]
    runs = [run(tmp_path / str(k), c, t_end=20.0 * c.time_scale) for k, c in enumerate(variants)]
    ref, c0 = runs[0], variants[0]
    assert ref.slip_time is not None and ref.departure_time is not None
    assert ref.departure_angle > ref.slip_angle > base.theta0
    for r, c in zip(runs[1:], variants[1:]):
        factor = (c.eta / c.drho) / (c0.eta / c0.drho)
        assert factor != pytest.approx(1.0, abs=0.1)
        assert r.slip_time == pytest.approx(factor * ref.slip_time, rel=1e-3)
        assert r.departure_time == pytest.approx(factor * ref.departure_time, rel=1e-3)
        n = min(len(r.t), len(ref.t))
        assert np.allclose(r.t[:n], factor * ref.t[:n], rtol=1e-9)
        span = ref.angle.max() - ref.angle.min()
        assert np.max(np.abs(r.angle[:n] - ref.angle[:n])) < 1e-3 * span
        assert np.max(np.abs(r.position[:n] - ref.position[:n])) < 1e-3 * HALF


def test_step_from_the_stability_limit_and_the_given_step_checked():
    """The default step is half the limit (chain mobility at the contact, the stiffer of
    the friction spring and the repulsion; or the plugin's per-segment refusal); a given
    step beyond the limit is refused naming it in seconds; longer fibers, which the old
    fixed default step made unstable, get a stable default, and their given step is the
    one checked (before, 4 mm fibers were refused whatever run.dt said)."""
    c = TwoFiberContact(e0=0.5 * HALF, theta0=math.radians(3.0), mu_s=0.5, mu_k=0.4)
    zeta_perp, zeta_rot = chain_coefficients(c)
    d = c.chain_drag()
    k = c.weight / min(c.contact.spring_slack, c.contact.decay_length)
    m = max(1 / d.zeta_par, 1 / zeta_perp + c.e0**2 / zeta_rot)
    assert c.stable_dt <= 1 / (k * m) * (1 + 1e-12)
    assert c.dt == pytest.approx(0.5 * c.stable_dt, rel=1e-12) and c.stability_margin == pytest.approx(2.0)
    too_big = 1.5 * c.stable_dt / c.time_scale
    with pytest.raises(ValueError, match=f"time step {1.5 * c.stable_dt:.3g} s"):
        dataclasses.replace(c, dt_over_tau=too_big)
    for length in (4e-3, 6e-3):
        long = TwoFiberContact(e0=0.3 * length / 2, theta0=0.05, mu_s=0.5, mu_k=0.4, length=length)
        assert long.step_factor == pytest.approx(0.5)
        given = dataclasses.replace(long, dt_over_tau=0.8 * long.stable_dt / long.time_scale)
        assert given.dt == pytest.approx(0.8 * long.stable_dt, rel=1e-12)


def test_scene_file_inputs(tmp_path):
    """Contact position as a fraction of L/2, dt as a fraction of eta L/(drho g b^2),
    the contact law and the drag model from the scene file."""
    law = {"rest_gap": 3e-6, "decay_length": 0.8e-6, "h_cut": 15e-6, "spring_slack": 0.4e-6}
    scene = load_scene(INPUT, {"contact": {"position_fraction": 0.25, "law": law},
                               "run": {"dt_fraction": 2e-5}, "fluid": {"drag": "segment"}})
    c = scene.two_fiber()
    assert c.e0 == pytest.approx(0.25 * HALF, rel=1e-12)
    assert c.dt == pytest.approx(2e-5 * c.eta * c.length / (c.drho * c.gravity * c.radius**2), rel=1e-12)
    assert c.drag == "segment" and dataclasses.asdict(c.contact) == law


@pytest.mark.slow
@pytest.mark.parametrize("n_seg", [30, 50])
def test_fine_chains_have_no_self_contacts_and_a_full_summary(tmp_path, n_seg):
    """At n_seg = 30 segments two apart sit at the cutoff (the fiber used to stick to
    itself, fall through and give an empty summary); at 50 they overlap at rest.  The
    contact starts at 0.65 L/2 (inside a segment at both n_seg), where the fiber leaves
    sooner, sampled every 100 steps: the same phases in 60% of the steps."""
    scene = load_scene(INPUT, {"fibers": {"n_seg": n_seg}, "contact": {"position_fraction": 0.65},
                               "run": {"sample_steps": 100}})
    res = run_scene(scene, tmp_path / "o", quiet=True)
    for key in ("slip_time", "end_time", "departure_time", "slip_angle_deg", "departure_angle_deg"):
        assert res[key] is not None, key
    assert 0 < res["slip_time"] < res["end_time"] <= res["departure_time"]
    assert res["phases"]["slide"] == [res["slip_time"], res["end_time"]]
    assert res["stability_margin"] > 1


def test_slip_and_departure_converge_with_n_seg(tmp_path):
    """Fiber-level drag: the times are the fiber's, not the chain's (with the per-segment
    drag the slip time grew 11.8 -> 22.2 s from n_seg 5 to 25).  The
    scene's contact (0.3 L/2 from the centre) starts inside a segment at n_seg 10 and
    on a joint at n_seg 20, where both segments touch the fixed fiber: one contact
    shared between them (docs/model.md section 5.1) gives the same times.  The
    friction of the case this convergence is asked for, mu_s = mu_k = 0.38 (counted twice,
    the joint's contact slipped 8 % later and 1 deg steeper at n_seg 20)."""
    runs = [run_scene(load_scene(INPUT, {"fibers": {"n_seg": n}, "contact": {"mu_s": 0.38, "mu_k": 0.38}}),
                      tmp_path / str(n), quiet=True) for n in (10, 20)]
    a, b = runs
    assert b["slip_time"] == pytest.approx(a["slip_time"], rel=0.02)
    assert b["departure_time"] == pytest.approx(a["departure_time"], rel=0.02)
    assert abs(b["departure_angle_deg"] - a["departure_angle_deg"]) < 0.5
    assert abs(b["slip_angle_deg"] - a["slip_angle_deg"]) < 0.5
