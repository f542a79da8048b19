"""The handsheet scene kind: validation naming the field, the load search, and a tiny
sheet formed and pulled (formation + elongation) with its summary."""
import copy
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from pyfiberlmp.cli import main
from pyfiberlmp.results import read_dump
from pyfiberlmp.scenes import load_scene, parse_scene, run_scene
from pyfiberlmp.scenes.handsheet import HandsheetScene, choose_load
from pyfiberlmp.scenes.handsheet_sweep import repeats

INPUTS = Path(__file__).resolve().parents[2] / "inputs"
BENCH = INPUTS.parent / "benchmarks"

# seven 3-segment rods (r_p 10) in a 1.5 L cell: at load 2 they rest as a sheet about
# 4 diameters thick (phi ~ 0.068) after 15 b/u_p of draining, about a second of run
TINY = {
    "scene": {"name": "tiny", "kind": "handsheet"},
    "fibers": {"n_seg": 3, "aspect_ratio": 10.0, "stiffness": 1.0},
    "contacts": {"F0": 10.0, "a": 200.0, "h_cut": 0.05, "mu_s": 0.5, "mu_k": 0.3, "kt": 50.0},
    "sheet": {"phi": 0.068, "phi_tol": 0.005, "zeta": 1.5, "thickness": 3.5},
    "formation": {"load": 2.0, "max_time": 40.0},
    "elongation": {"strain": 0.04, "grip_inset": 0.2, "snapshots": 2, "modulus_strain": 0.02},
}


def tiny(**over) -> dict:
    t = copy.deepcopy(TINY)
    for key, v in over.items():
        table, field = key.split("__")
        if v is None:
            t[table].pop(field)
        else:
            t.setdefault(table, {})[field] = v
    return t


def test_shipped_scene_checks():
    scene = load_scene(INPUTS / "handsheet.toml")
    assert isinstance(scene, HandsheetScene)
    assert scene.sheet.phi == 0.05 and scene.sheet.phi_tol == 0.005 and scene.sheet.zeta == 2.0
    assert main(["check", str(INPUTS / "handsheet.toml")]) == 0


def test_sheet_of_the_study_size_checks():
    """benchmarks/handsheet_sheet.toml: r_p 75 in a 2 L x 2 L cell, 12 diameters at phi 0.05:
    n = phi zeta^2 t / (pi b^2) with t = 24 b, b = 1/150; its sweep's four groups."""
    scene = load_scene(BENCH / "handsheet_sheet.toml")
    b = 1 / 150
    assert scene.fibers.radius == pytest.approx(b) and scene.sheet.zeta == 2.0
    assert scene.n_fibers == round(0.05 * 4 * 24 * b / (math.pi * b**2)) == 229
    assert scene.z_of(0.05) / (2 * b) == pytest.approx(12.0, rel=2e-3)
    assert [g.name for g in scene.sweep.groups] == ["shape", "aspect ratio", "friction", "stiffness"]
    cases = scene.cases()
    # 9 distinct: the base case is in three groups, and the aspect-ratio group's r_p 75 U of
    # radius 2 L is the shape group's theta_eq = (L / 5) / 2 L = 0.1
    assert len(cases) == 12 and repeats(cases) == [None, None, None, None, 1, None, None, 0, None, None, 0, None]
    # aspect ratios at a fixed E_Y I: S_eff r_p is the same, the U's curvature radius too
    rp = [reps[0].fibers for v, reps in cases if "fibers.aspect_ratio" in v]
    assert [f.stiffness * f.aspect_ratio for f in rp] == pytest.approx([75.0] * 3)
    assert [f.bend * f.n_seg for f in rp] == pytest.approx([0.5] * 3)     # 1 / R with R = 2 L
    assert main(["check", str(BENCH / "handsheet_sheet.toml")]) == 0


def test_implicit_walls_and_contacts_leave_only_the_wall_friction_spring_to_bound_the_step():
    """formation.implicit_walls writes 'implicit yes' on screen and piston; with
    implicit segment contacts too, the contact law's step limits are gone but for the
    walls' (explicit) friction spring; with explicit segment contacts they all stay."""
    from pyfiberlmp.handsheet import Former
    from pyfiberlmp.scenes.shear_limits import contact_step_limits
    ref = parse_scene(tiny())
    big = 20 * min(contact_step_limits(ref.fibers.radius, ref.fibers.rest_shape().segment_drag, ref.contacts).values())
    with pytest.raises(ValueError, match=r"formation\.dt"):
        parse_scene(tiny(formation__implicit_walls=True, formation__dt=big))
    scene = parse_scene(tiny(formation__implicit_walls=True, contacts__scheme="implicit", formation__dt=2e-3))
    assert list(scene.step_limits()) == [k for k in contact_step_limits(
        scene.fibers.radius, scene.fibers.rest_shape().segment_drag, scene.contacts) if "friction" in k]
    walls = Former(scene, None, None).walls(1.0, 2.0)
    assert all(w.endswith(" implicit yes") for w in walls) and " piston " in walls[1]


BAD = [
    ({"fibers__shape": "spiral"}, "fibers.shape"),
    ({"fibers__shape": "U", "fibers__theta_eq": 0.1, "fibers__curvature_radius": 1.0}, "fibers.curvature_radius"),
    ({"fibers__shape": "U", "fibers__curvature_radius": 0.01}, "fibers.curvature_radius"),   # bend >= pi
    ({"fibers__shape": "helix", "fibers__theta_eq": 0.3}, "fibers.phi_eq"),      # a helix needs a twist
    ({"fibers__aspect_ratio": 2.0}, "fibers.aspect_ratio"),
    ({"sheet__phi": 0.6}, "sheet.phi"),                                          # above rods' close packing
    ({"sheet__phi": 0.01, "sheet__phi_tol": 0.001, "sheet__thickness": 30.0}, "sheet.phi"),   # the cell's own
    ({"sheet__phi_tol": 0.1}, "sheet.phi_tol"),
    ({"sheet__zeta": 1.0}, "sheet.zeta"),
    ({"elongation__grip_inset": 0.3}, "elongation.grip_inset"),                  # gauge shorter than L
    ({"formation__factor": 1.0}, "formation.factor"),
    ({"contacts__mu_k": 0.9}, "contacts.mu_k"),
    ({"sweep__parameters": {"fibers.stiffness": [1.0]}, "sweep__replicates": 1}, "sweep.replicates"),
    ({"sweep__parameters": {"fibers.colour": [1.0]}}, "sweep.parameters.fibers.colour"),
    ({"sweep__parameters": {"sheet.phi": [0.9]}}, "sheet.phi"),
]


@pytest.mark.parametrize("over,field", BAD)
def test_bad_values_are_refused_naming_the_field(over, field, tmp_path):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        parse_scene(tiny(**over))


def test_impossible_target_fails_before_anything_runs(tmp_path):
    # phi r_p = 6 is above the close packing of rods (5.4)
    text = (INPUTS / "handsheet.toml").read_text().replace("\nphi = 0.05\n", "\nphi = 0.6\n")
    assert "phi = 0.6" in text
    (tmp_path / "s.toml").write_text(text)
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()


def test_load_search_converges_on_a_monotone_model():
    """phi(M) = 0.1 M / (1 + M) reaches 0.05 +/- 1e-4 at M = 1: the schedule grows the
    load from 0.01 by at most 3 a trial until it overshoots, then interpolates inside the
    bracket; every press starts from the state of the last load below the band."""
    calls = []

    def press(load, state):
        calls.append((load, state))
        return 0.1 * load / (1 + load), load

    r = choose_load(press, None, 0.05, 1e-4, 0.01, 3.0, 40)
    assert abs(r.phi - 0.05) <= 1e-4 and r.load == pytest.approx(1.0, rel=5e-3)
    loads = [m for m, _ in r.trials]
    upto = next((k + 1 for k, (_, p) in enumerate(r.trials) if p > 0.05), len(loads))
    growth = np.diff(loads[:upto]) / np.array(loads[:upto - 1])
    assert loads[:2] == pytest.approx([0.01, 0.03]) and np.all((growth > 0) & (growth <= 2 + 1e-12))
    for k, (_, start) in enumerate(calls):
        below = [m for m, p in r.trials[:k] if p < 0.05]
        assert start == (below[-1] if below else None)
    # fewer trials than the growth by 3 and geometric bisection it replaced
    bisected, lo, hi = [0.01], 0.0, math.inf
    while abs(0.1 * bisected[-1] / (1 + bisected[-1]) - 0.05) > 1e-4:
        m = bisected[-1]
        lo, hi = (m, hi) if 0.1 * m / (1 + m) < 0.05 else (lo, m)
        bisected.append(3 * m if math.isinf(hi) else math.sqrt(lo * hi))
    assert len(r.trials) < len(bisected)


def test_load_search_on_a_power_law_needs_one_trial_past_two_rests():
    """A network whose pressure goes as phi^3 (van Wyk) rests at phi = 0.03 (M / 16)^(1/3):
    from the fast stage's rest (16, 0.03) and one trial at 32 the power law through both
    gives the target's load 16 (0.05 / 0.03)^3 = 74.07 exactly; bracketed, it interpolates
    to the same load."""
    law = lambda m, state: (0.03 * (m / 16) ** (1 / 3), m)     # noqa: E731
    r = choose_load(law, "fast", 0.05, 1e-9, 32.0, 3.0, 3, known=(16.0, 0.03))
    assert [m for m, _ in r.trials] == pytest.approx([32.0, 16 * (5 / 3) ** 3], rel=1e-12)
    assert r.phi == pytest.approx(0.05, rel=1e-12)
    # capped at the factor: 32 -> 64 -> the law's load
    r = choose_load(law, "fast", 0.05, 1e-9, 32.0, 2.0, 3, known=(16.0, 0.03))
    assert [m for m, _ in r.trials] == pytest.approx([32.0, 64.0, 16 * (5 / 3) ** 3], rel=1e-12)
    # from above: 120 overshoots, 40 is below, then the line between them
    r = choose_load(law, None, 0.05, 1e-9, 120.0, 3.0, 3)
    assert [m for m, _ in r.trials] == pytest.approx([120.0, 40.0, 16 * (5 / 3) ** 3], rel=1e-12)
    # a bracket's ends are kept off: 200 and 200 / 3 (its 10% in log M at 74.41, the law's 74.07)
    r = choose_load(law, None, 0.05, 0.001, 200.0, 3.0, 3)
    assert [m for m, _ in r.trials] == pytest.approx([200.0, 200 / 3, 200 / 3 * 3**0.1], rel=1e-12)


def test_load_search_reports_a_target_between_a_jump():
    """A pile that collapses from phi 0.04 to 0.09 at M = 2 has no load for 0.05 +/- 0.005."""
    with pytest.raises(ValueError, match="formation.max_trials"):
        choose_load(lambda m, s: (0.04 if m < 2 else 0.09, s), None, 0.05, 0.005, 1.0, 2.0, 8)


def test_a_press_past_the_band_stops_there_and_the_search_comes_back(tmp_path):
    """The tiny sheet rests at phi 0.072 under load 2 and 0.094 under 4: a search from
    load 8 stops each press above the band at the first check past the band's top height
    (not at rest), and presses 8 / 2 and then 2 from the fast stage's state, where the
    piston rests in the band with its load carried by the screen (within 1%)."""
    import contextlib
    from pyfiberlmp.handsheet import Former, build
    from pyfiberlmp.results import RunFiles
    scene = parse_scene(tiny(formation__fast_load=4.0, formation__fast_until=0.7, formation__load=8.0))
    rests = []

    def press(load, state):
        phi, rest = former.press(load, state)
        rests.append(rest)
        return phi, rest

    with contextlib.chdir(tmp_path):
        files = RunFiles(Path(), "t")
        former = Former(scene, files, build(scene, files))
        fast = former.fast_stage()
        search = choose_load(press, fast, 0.068, 0.005, 8.0, 2.0, 4)
    top = scene.z_of(0.073)
    assert [m for m, _ in search.trials] == [8.0, 4.0, 2.0]
    for rest, entry in zip(rests[:2], former.log[1:3]):
        assert entry["over"] and not rest.rested and rest.phi > 0.073 and entry["start"] == fast.restart
        assert rest.samples[-1, 1] < top <= rest.samples[-2, 1]
        assert entry["steps"] == round((rest.time - fast.time) / scene.formation.dt)    # no halving here
    final = search.state
    assert final.rested and not former.log[-1]["over"] and abs(final.phi - 0.068) <= 0.005
    assert final.samples[-1, 3] == pytest.approx(2.0, rel=0.01)     # the screen carries the load
    assert final.min_gap_screen > 0 and final.min_gap_piston > 0


def test_tiny_sheet_forms_and_is_pulled(tmp_path):
    # with the fast stage: load 4 down to the height of phi 0.7 x 0.068, the search from there
    scene = parse_scene(tiny(formation__fast_load=4.0, formation__fast_until=0.7))
    res = run_scene(scene, tmp_path / "o")
    fast, *trials = res["presses"]
    assert fast["fast"] and fast["load"] == 4.0 and not any(t["fast"] for t in trials)
    assert fast["z_piston"] <= scene.z_of(0.7 * 0.068) and fast["phi"] < 0.068 - 0.005
    assert trials[0]["start"] == fast["restart"] and trials[0]["load"] == 2.0
    on_disk = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert on_disk == json.loads(json.dumps(res, default=float))
    # formation: the search hit the band, at rest, and no segment reached through screen or piston
    assert abs(res["phi"] - 0.068) <= 0.005 and res["piston_rested"]
    assert res["phi"] == pytest.approx(res["n_fibers"] * math.pi * 0.05**2 / (1.5**2 * res["z_piston"]), rel=1e-12)
    assert res["min_gap_screen"] > 0 and res["min_gap_piston"] > 0
    assert res["screen_force_over_load"] == pytest.approx(1.0, abs=0.01)
    assert res["piston_push_over_load"] == pytest.approx(1.0, abs=0.01)
    for key in ("modulus_EY", "modulus_eta", "strength_EY", "strength_eta", "strain_at_strength",
                "contacts_per_fiber", "thickness_diameters", "wall_seconds"):
        assert math.isfinite(res[key])
    # the two normalisations of T differ by E_Y b^2 / (eta0 u_p L) = 4 S / (pi b^3)
    assert res["strength_eta"] / res["strength_EY"] == pytest.approx(4 / (math.pi * 0.05**3), rel=1e-12)
    assert res["strain"] == pytest.approx(0.04, abs=0.002)
    curve = np.loadtxt(tmp_path / "o" / "tiny-curve.csv", delimiter=",", skiprows=1)
    assert np.all(np.diff(curve[:, 0]) > 0) and len(curve) == 3       # bins of 0.02 up to 0.04
    profile = np.loadtxt(tmp_path / "o" / "tiny-profile.csv", delimiter=",", skiprows=1)
    dz = profile[1, 0] - profile[0, 0]
    # the profile holds the fibers' volume between screen and piston (their caps aside)
    assert profile[:, 1].sum() * dz / res["z_piston"] == pytest.approx(res["phi"], rel=0.02)
    assert [s["strain"] for s in res["snapshots"]] == pytest.approx([0.0, res["strain"]])
    assert all((tmp_path / "o" / s["picture"]).exists() for s in res["snapshots"])
    # the cut kept every fiber whole: along x (no longer periodic) its segments meet tip to tip
    assert 0 <= res["cut_x"] < 1.5
    for shot in res["snapshots"]:
        frame = read_dump(tmp_path / "o" / shot["dump"])[-1]
        c, p = frame.columns, frame.axes
        tip = c["x"][:-1] + c["d_hl"][:-1] * p[:-1, 0] - (c["x"][1:] - c["d_hl"][1:] * p[1:, 0])
        assert np.abs(tip[c["mol"][1:] == c["mol"][:-1]]).max() < 1e-12


def test_sweep_groups_give_their_cases_in_order_and_repeats_run_once():
    """[[sweep.groups]]: each group's cases from the base scene (a paired group's fields
    of one table applied at once, mu_s 0 with mu_k 0); the base case of two groups is
    the same case, which runs once."""
    table = tiny()
    table["sweep"] = {"replicates": 2, "groups": [
        {"name": "friction", "paired": True, "parameters": {"contacts.mu_s": [0.0, 0.5], "contacts.mu_k": [0.0, 0.3]}},
        {"name": "stiffness", "parameters": {"fibers.stiffness": [1.0, 3.0]}}]}
    scene = parse_scene(table)
    assert scene.sweep.points() == [("friction", {"contacts.mu_s": 0.0, "contacts.mu_k": 0.0}),
                                    ("friction", {"contacts.mu_s": 0.5, "contacts.mu_k": 0.3}),
                                    ("stiffness", {"fibers.stiffness": 1.0}), ("stiffness", {"fibers.stiffness": 3.0})]
    cases = scene.cases()
    assert cases[0][1][0].contacts.mu_s == 0.0 and cases[3][1][1].fibers.stiffness == 3.0
    assert [r.scene.name for r in cases[2][1]] == ["tiny-c2-r0", "tiny-c2-r1"]
    assert repeats(cases) == [None, None, 1, None]      # mu_s 0.5 / stiffness 1 are the base scene
    # a U given by its curvature radius is the U of the joint bend it makes, (L / n_seg) / R
    table_u = dict(table, fibers=dict(table["fibers"], shape="U", n_seg=4), sweep={"replicates": 2, "groups": [
        {"name": "shape", "parameters": {"fibers.theta_eq": [0.125]}},
        {"name": "radius", "parameters": {"fibers.curvature_radius": [2.0, 1.0]}}]})
    assert repeats(parse_scene(table_u).cases()) == [None, 0, None]
    for bad, field in [({"parameters": {"fibers.stiffness": [1.0]}}, "sweep.groups"),
                       ({"paired": True}, "sweep.paired")]:
        with pytest.raises(ValueError, match=field.replace(".", r"\.")):
            parse_scene(dict(table, sweep=dict(table["sweep"], **bad)))


def test_shipped_scene_sweep_table_is_valid():
    table = tomllib.loads((INPUTS / "handsheet.toml").read_text())
    table["sweep"] = {"parameters": {"fibers.shape": ["straight", "U"], "fibers.theta_eq": [0.1]},
                      "replicates": 2}
    with pytest.raises(ValueError, match="fibers.shape"):    # a straight fiber takes no theta_eq
        parse_scene(table)
    table["sweep"]["parameters"] = {"contacts.mu_s": [0.0, 0.5]}
    table["contacts"]["mu_k"] = 0.0
    cases = parse_scene(table).cases()
    assert [c for c, _ in cases] == [{"contacts.mu_s": 0.0}, {"contacts.mu_s": 0.5}]
    assert [r.sheet.seed for r in cases[0][1]] == [table["sheet"].get("seed", 1) + k for k in (0, 1)]
    # aspect ratios at a fixed E_Y I: S_eff = E_Y I / (eta0 (u_p / b) L^4) goes with b = L / (2 r_p)
    table["sweep"] = {"parameters": {"fibers.aspect_ratio": [10.0, 20.0], "fibers.stiffness": [1.0, 0.5]},
                      "paired": True}
    cases = parse_scene(table).cases()
    assert [c for c, _ in cases] == [{"fibers.aspect_ratio": 10.0, "fibers.stiffness": 1.0},
                                     {"fibers.aspect_ratio": 20.0, "fibers.stiffness": 0.5}]
    table["sweep"]["parameters"]["fibers.stiffness"] = [1.0]
    with pytest.raises(ValueError, match="sweep.paired"):
        parse_scene(table)


OPENED = "ERROR on proc 0: fix fiber/stokes: joint 1-2 of fiber 1 opened by 0.6 radii"
PASSED = ("ERROR on proc 0: fix fiber/wall piston: the axis of segment 25 (fiber 5) passed the plane at step "
          "6746 (cap gap -1.02 radii)")


class FakeLammps:
    """Runs nothing: logs the commands, and stops the runs listed in ``stops`` (by their
    order) with ``error`` (as fix fiber/stokes does on an opened joint)."""

    def __init__(self, log, stops, name, error=OPENED):
        self.log, self.stops, self.name, self.error = log, stops, name, error

    def command(self, cmd):
        self.log.append((self.name, cmd))
        if cmd.startswith("run") and sum(c.startswith("run") for _, c in self.log) in self.stops:
            raise Exception(self.error)

    def close(self):
        self.log.append((self.name, "close"))


def test_spans_halve_the_step_on_an_opened_joint_and_double_it_back():
    """The stopped span runs again from the state kept last, at half the step and twice
    the steps (the same time); CALM_BLOCKS spans later the step doubles back; other
    errors, and a stop on several ranks, pass through."""
    from pyfiberlmp.handsheet import CALM_BLOCKS, Spans
    log, reopened = [], []

    def reopen(restart, dt):
        reopened.append((restart, dt))
        return FakeLammps(log, {2}, f"lmp{len(reopened)}")

    halvings = []
    spans = Spans(FakeLammps(log, {2}, "lmp0"), 0.1, reopen, "s", None, halvings, start="start.restart")
    times = []
    for _ in range(CALM_BLOCKS + 2):
        times.append(spans.run(10))
        spans.keep()
    assert times[0] == pytest.approx(1.0) and times[1] == pytest.approx(1.0)    # 20 steps of 0.05
    assert reopened == [("s.span-0.restart", 0.05)] and len(halvings) == 1 and halvings[0]["dt"] == 0.05
    runs = [c for _, c in log if c.startswith("run")]
    assert runs[:3] == ["run 10 post no", "run 10 post no", "run 20 post no"]   # after a restart: set up
    assert ("lmp0", "close") in log
    assert ("lmp1", "timestep 0.1") in log and runs[-1] == "run 10 post no"
    assert spans.dt == 0.1
    # a stop before any state was kept reruns from the start; other errors pass through
    first = Spans(FakeLammps(log, {len([c for _, c in log if c.startswith("run")]) + 1}, "a"), 0.1, reopen, "t",
                  None, [], start=None)
    first.run(5)
    assert reopened[-1] == (None, 0.05)
    on_ranks = Spans(FakeLammps(log, {len([c for _, c in log if c.startswith("run")]) + 1}, "b"), 0.1, reopen,
                     "u", object(), [], start="x")
    with pytest.raises(Exception, match="opened by"):
        on_ranks.run(5)
    # a segment's axis through a wall plane is a stop of the step too; another error is not
    count = len([c for _, c in log if c.startswith("run")]) + 1
    wall = Spans(FakeLammps(log, {count}, "c", PASSED), 0.1, reopen, "v", None, [], start="y")
    wall.run(5)
    assert reopened[-1] == ("y", 0.05)
    count = len([c for _, c in log if c.startswith("run")]) + 1
    other = Spans(FakeLammps(log, {count}, "d", "ERROR: fix fiber/grip: bad argument"), 0.1, reopen, "w", None,
                  [], start="z")
    with pytest.raises(Exception, match="bad argument"):
        other.run(5)


def test_grip_clashes_counts_gripped_segments_that_overlap():
    """Two fibers crossing the plane x = 0.5 at points 1.5 b apart in z clash; 2.5 b apart
    they do not; segments of one fiber never clash, points 1.5 b apart across periodic y
    do; two segments gripped 0.12 apart in y that cross above each other 1.5 b apart
    in z clash (their overlap is off the plane), 2.5 b apart they do not."""
    from pyfiberlmp.fibers import quat_axes
    from pyfiberlmp.handsheet import grip_clashes
    b, w = 0.01, 2.0
    rot = [0.5 ** 0.5, 0.0, 0.5 ** 0.5, 0.0]        # e_z turned onto e_x: axis along x
    def seg(z_second, mol_second, y_second=0.0):
        return dict(x=np.array([[0.5, 0.0, 0.1], [0.52, y_second, 0.1 + z_second]]), quat=np.array([rot, rot]),
                    d_hl=np.array([0.1, 0.1]), radius=np.array([b, b]), molecule=np.array([1, mol_second]))
    cut = lambda s: s["x"][:, 0]                   # noqa: E731
    one = seg(1.5 * b, 2)
    assert grip_clashes(cut(one), one, (0.5, 1.5), w) == 1
    two = seg(2.5 * b, 2)
    assert grip_clashes(cut(two), two, (0.5, 1.5), w) == 0
    same = seg(1.5 * b, 1)
    assert grip_clashes(cut(same), same, (0.5, 1.5), w) == 0
    wrapped = seg(0.0, 2, y_second=w - 1.5 * b)    # 1.5 b apart through the periodic y
    assert grip_clashes(cut(wrapped), wrapped, (0.5, 1.5), w) == 1
    # axes along x +- y at 45 degrees, centres 0.06 apart in y about the plane: they cross
    # at x = 0.56, off the plane, where the gap is their distance in z less 2 b
    turn = lambda a: [math.cos(a / 2) * 0.5 ** 0.5, -math.sin(a / 2) * 0.5 ** 0.5,    # noqa: E731
                      math.cos(a / 2) * 0.5 ** 0.5, math.sin(a / 2) * 0.5 ** 0.5]
    for dz, clash in ((1.5 * b, 1), (2.5 * b, 0)):
        crossing = dict(x=np.array([[0.53, -0.03, 0.1], [0.53, 0.03, 0.1 + dz]]),
                        quat=np.array([turn(math.pi / 4), turn(-math.pi / 4)]), d_hl=np.array([0.1, 0.1]),
                        radius=np.array([b, b]), molecule=np.array([1, 2]))
        p = quat_axes(crossing["quat"])
        assert np.allclose(p, [[0.5**0.5, 0.5**0.5, 0], [0.5**0.5, -0.5**0.5, 0]])
        assert grip_clashes(cut(crossing), crossing, (0.5, 1.5), w) == clash


def test_a_press_continued_from_its_kept_state_is_the_same_press(tmp_path):
    """The state a span keeps (a restart file, what a halving reruns from) continues the
    press exactly: the last span run again from the state kept before it ends where the
    press ended (piston, the screen's force, every segment), with implicit walls and friction."""
    import contextlib
    import importlib.util
    from pyfiberlmp.handsheet import Former, build, segments_of, vector
    from pyfiberlmp.results import RunFiles
    spec = importlib.util.spec_from_file_location("kind_mpi", Path(__file__).with_name("handsheet_kind_mpi.py"))
    kind = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(kind)
    scene = parse_scene(kind.SCENE)
    with contextlib.chdir(tmp_path):
        files = RunFiles(Path(), "k")
        former = Former(scene, files, build(scene, files))
        rest = former.fast_stage()
        kept = len(rest.samples) - 1                 # a state kept after every span but the last
        assert kept >= 2 and rest.samples[-1, 3] > 0  # fibers rest on the screen
        lmp = former._open(f"k.formation-1.span-{(kept - 1) % 2}.restart", 0.0, scene.formation.fast_load,
                           scene.formation.dt)
        try:
            lmp.command(f"run {scene.formation.check_steps} post no")
            again = [vector(lmp, "piston", k) for k in range(3)] + [vector(lmp, "screen", 2)]
            seg = segments_of(lmp)
        finally:
            lmp.close()
    assert again == pytest.approx([rest.samples[-1, 1], rest.samples[-1, 2], rest.samples[-1, 4],
                                   rest.samples[-1, 3]], rel=1e-12, abs=1e-14)
    assert np.abs(seg["x"] - rest.segments["x"]).max() < 1e-13
    assert np.abs(seg["quat"] - rest.segments["quat"]).max() < 1e-13


def test_a_pull_continued_from_its_kept_state_is_the_same_pull(tmp_path):
    """With implicit contacts, walls and grips: the last span of the pull run again from
    the state kept before it (what a halving reruns from) ends where the pull ended (the
    tensile force, every segment).  The first instance of the pull, from the formation's
    restart, held its top plane moving at the piston's last speed with its plug flow
    until fix fiber/wall stopped handing a piston's state to a plane."""
    import contextlib
    import dataclasses
    import importlib.util
    from pyfiberlmp import lammps_instance
    from pyfiberlmp.handsheet import CONTACT_ROWS, Former, build, elongate, grips, segments_of, vector
    from pyfiberlmp.results import RunFiles
    from pyfiberlmp.walls import Wall
    spec = importlib.util.spec_from_file_location("kind_mpi", Path(__file__).with_name("handsheet_kind_mpi.py"))
    kind = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(kind)
    sc = copy.deepcopy(kind.SCENE)
    sc["contacts"]["scheme"] = "implicit"
    scene = parse_scene(sc)
    el, c, fr = scene.elongation, scene.contacts, scene.formation
    grip = grips(scene)
    assert grip.implicit and grip.command("grip").endswith(" implicit yes")
    with contextlib.chdir(tmp_path):
        files = RunFiles(Path(), "k")
        deck = build(scene, files)
        rest = Former(scene, files, deck).fast_stage()
        pull = elongate(scene, files, deck, rest)
        spans = len(pull.strain) - 1
        assert spans >= 2
        forces = [Wall("zlo", 0.0, c, fr.wall_friction, implicit=fr.implicit_walls).command("screen"),
                  Wall("zhi", rest.z_piston, c, fr.wall_friction, implicit=fr.implicit_walls).command("piston"),
                  grip.command("grip")]
        pulled = dataclasses.replace(deck, dynamics=dataclasses.replace(deck.dynamics, dt=el.dt))
        states = []
        for restart, steps in ((pull.restart, 0), (f"k.elongation.span-{(spans - 1) % 2}.restart", el.sample_steps)):
            lmp = lammps_instance("-log", "none", "-screen", "none", "-nocite")
            try:
                lmp.commands_list(pulled.setup_commands(restart, forces=forces) + [CONTACT_ROWS, f"timestep {el.dt!r}"])
                lmp.command(f"run {steps}")
                states.append((vector(lmp, "grip", 0), vector(lmp, "grip", 3), segments_of(lmp)))
            finally:
                lmp.close()
    (t_end, sep_end, end), (t_again, sep_again, again) = states
    assert t_end == pytest.approx(pull.tension[-1], rel=1e-10)
    assert t_again == pytest.approx(pull.tension[-1], rel=1e-10)
    assert sep_again == pytest.approx(sep_end, rel=1e-14)
    assert np.abs(again["x"] - end["x"]).max() < 1e-12
    assert np.abs(again["quat"] - end["quat"]).max() < 1e-12
