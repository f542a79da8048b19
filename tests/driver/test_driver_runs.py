"""Shortened end-to-end runs of every catalog scene, deck equivalence (lmp, Python
module, mpirun -np 2), resume from a checkpoint, the demo."""
import json
import math
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from pyfiberlmp.cli import main
from pyfiberlmp.results import read_dump, read_stress
from pyfiberlmp.runner import run_lmp, run_python
from pyfiberlmp.scenes import load_scene, parse_scene, run_scene, sweep_scene
from pyfiberlmp.scenes.shear import write_folder
from pyfiberlmp.star_floc import Bisection, mu_crit

INPUTS = Path(__file__).resolve().parents[2] / "inputs"


def short(name, **over):
    return load_scene(INPUTS / name, over)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["floc_helix.toml", "floc_straight.toml", "floc_frictionless.toml",
                                  "floc_flexible.toml"])
def test_floc_scene_short(tmp_path, name):
    """Each floc scene end to end, to strain 0.25 (1250 steps, six outputs, one dump and checkpoint)."""
    scene = short(name, run={"strain": 0.25, "output_every": 0.05, "dump_every": 0.25, "checkpoint_every": 0.25})
    res = run_scene(scene, tmp_path / "o", quiet=True)
    for f in ("summary.json", f"{scene.scene.name}.in", f"{scene.scene.name}.data", f"{scene.scene.name}.dump",
              f"{scene.scene.name}.stress", f"{scene.scene.name}-snapshot.png"):
        assert (tmp_path / "o" / f).exists(), f
    assert res["n_fibers"] == 160
    # fibers only dissipate: the shear stress they add is positive
    assert res["eta_sp"] > 0
    assert 1 <= res["largest_cluster"] <= res["n_fibers"]


def test_star_floc_short(tmp_path):
    """The scene file, shortened to strain 2: the woven floc holds at the scene's
    friction (every fiber touching a neighbour, all within L of the centre)."""
    scene = short("star_floc.toml", floc={"strain": 2.0})
    out = tmp_path / "o"
    res = run_scene(scene, out, quiet=True)
    assert res["intact"] is True and res["breakup_strain"] is None
    assert res["strain"] >= 2.0 and res["spread"] < 1.0
    # five fibers connected need at least four contacting pairs
    assert res["contacts"] >= 4
    series = np.genfromtxt(out / res["series"], delimiter=",", names=True)
    assert series["strain"][0] == 0 and np.all(series["connected"] == 1)
    assert (out / "star_floc-floc.png").stat().st_size > 1000 and (out / "fibers.data").exists()


def test_bisection_brackets_a_threshold():
    """Bracket of a known threshold: the upper end doubles until above it, then halves."""
    threshold = 7.3
    r = mu_crit(lambda mu: mu >= threshold, Bisection(mu_low=0.0, mu_high=2.0, iterations=8))
    assert r.low < threshold <= r.high and r.high - r.low == pytest.approx(4.0 / 2**8)
    # 0 (dispersed), 2, 4 (dispersed), 8 (intact), then 8 halvings
    assert [mu for mu, _ in r.trials[:4]] == [0.0, 2.0, 4.0, 8.0] and len(r.trials) == 12
    assert all(ok == (mu >= threshold) for mu, ok in r.trials)
    never = mu_crit(lambda mu: False, Bisection(mu_high=2.0, doublings=3))
    assert never.high is None and never.low == 16.0 and never.estimate is None
    always = mu_crit(lambda mu: True, Bisection())
    assert always.low is None and always.high == 0.0 and len(always.trials) == 1


@pytest.mark.slow
def test_star_sweep_cli_brackets_mu_crit(tmp_path):
    """pyfiberlmp sweep on the star scene, strain 1 and a coarse search: every trial is
    a star run, and the bracket is consistent with the trials' outcomes."""
    scene = tmp_path / "star.toml"
    text = (INPUTS / "star_floc.toml").read_text()
    for old, new in (("mu_high = 2.0", "mu_high = 0.5"), ("iterations = 5", "iterations = 1"),
                     ("doublings = 4", "doublings = 1")):
        assert old in text
        text = text.replace(old, new)
    scene.write_text(text)
    out = tmp_path / "sw"
    # without friction the floc comes apart by strain ~5 (test_star_floc)
    assert main(["sweep", str(scene), "--strain", "6", "--out", str(out)]) == 0
    res = json.loads((out / "sweep.json").read_text())
    assert res["strain"] == 6.0 and res["trials"][0] == dict(mu_s=0.0, intact=False, folder="mu-00")
    for t in res["trials"]:
        summary = json.loads((out / t["folder"] / "summary.json").read_text())
        assert summary["intact"] is t["intact"] and summary["mu_s"] == t["mu_s"]
    low, high = res["bracket"]
    assert all(t["intact"] for t in res["trials"] if high is not None and t["mu_s"] >= high)
    assert all(not t["intact"] for t in res["trials"] if low is not None and t["mu_s"] <= low)


@pytest.mark.slow
def test_rheology_sweep_short(tmp_path):
    scene = short("rheology.toml", run={"strain": 0.4, "output_every": 0.02, "checkpoint_every": 0.0},
                  sweep={"replicates": 2, "steady_from": 0.0,
                         "parameters": {"suspension.nL3": [5.0, 20.0], "fibers.stiffness": None,
                                        "fibers.theta_eq": None}})
    res = sweep_scene(scene, tmp_path / "sw", quiet=True)
    a, b = res["points"]
    assert a["replicates"] == 2 and math.isfinite(a["eta_sp_ci95"])
    # dilute: eta_sp grows with the number of fibers, ~ linearly
    assert 2.0 < b["eta_sp"] / a["eta_sp"] < 6.0
    assert (tmp_path / "sw" / "sweep.json").exists()


def read_trajectory(path: Path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {k: data[k] for k in data.dtype.names}


def pivot_time(model, theta: float) -> float:
    """Time for the sticking pivot to turn from theta0 to theta: the integral of
    dtheta / (dtheta/dt)."""
    return quad(lambda th: 1.0 / float(model.rate(th)), model.theta0, theta, epsabs=0, epsrel=1e-10)[0]


def test_two_fiber_contact_scene_pivots_slips_and_leaves(tmp_path):
    """The scene file run by the CLI: pivot, slip where tan(theta_s) = mu_s / (1 +
    zeta_perp e_s^2 / zeta_rot) with the chain's coefficients, then it slides off."""
    out = tmp_path / "o"
    assert main(["run", str(INPUTS / "two_fiber_contact.toml"), "--out", str(out)]) == 0
    scene = load_scene(INPUTS / "two_fiber_contact.toml")
    res = json.loads((out / "summary.json").read_text())
    for f in ("scene.toml", "fibers.data", "two_fiber_contact-trajectory.csv"):
        assert (out / f).exists(), f
    assert (out / "two_fiber_contact-trajectory.png").stat().st_size > 1000
    c = scene.two_fiber()
    assert c.dt == pytest.approx(0.5 * c.stable_dt, rel=1e-12) and res["dt"] == pytest.approx(c.dt, rel=1e-12)
    assert res["stability_margin"] == pytest.approx(2.0)
    assert res["slip_time"] < res["end_time"] <= res["departure_time"]
    assert res["phases"] == {"pivot": [0.0, res["slip_time"]], "slide": [res["slip_time"], res["end_time"]],
                             "leave": [res["end_time"], res["departure_time"]]}
    model = c.pivot_model()
    mu_s, e_s = scene.contact.mu_s, res["slip_position"]
    slip = math.atan(mu_s / (1 + model.zeta_perp * e_s**2 / model.zeta_rot))
    tol = math.radians(0.5)
    assert abs(math.radians(res["slip_angle_deg"]) - slip) < tol
    # the pivot reaches theta_s at the slip time, within the angle tolerance's worth of time
    assert res["slip_time"] == pytest.approx(pivot_time(model, slip), abs=tol / float(model.rate(slip)))
    assert res["slip_time"] < res["departure_time"] < scene.run.time
    assert res["departure_angle_deg"] > res["slip_angle_deg"] > scene.contact.angle
    tr = read_trajectory(out / res["trajectory"])
    assert tr["time_s"][0] == 0 and tr["angle_deg"][0] == pytest.approx(scene.contact.angle, abs=1e-9)
    assert tr["time_s"][np.argmax(tr["sliding"] == 1)] == res["slip_time"]
    assert tr["time_s"][-1] == res["departure_time"] and tr["contacts"][-1] == 0
    # it leaves over its end: the contact has slid past the half-length
    assert tr["position_m"][-1] > scene.fibers.length / 2
    stick = tr["time_s"] < res["slip_time"]
    turned = np.radians(tr["angle_deg"][stick]) - c.theta0
    assert np.max(np.abs(np.radians(tr["angle_deg"][stick]) - model.angle(tr["time_s"][stick]))) < 0.01 * turned[-1]


def test_two_fiber_contact_scene_short(tmp_path):
    """Run length honoured: stopped at half the pivot's slip time, still sticking."""
    full = load_scene(INPUTS / "two_fiber_contact.toml")
    model = full.two_fiber().pivot_model()
    t_end = 0.5 * pivot_time(model, model.slip_angle(full.contact.mu_s))
    scene = short("two_fiber_contact.toml", run={"time": t_end})
    res = run_scene(scene, tmp_path / "o", quiet=True)
    assert res["slip_time"] is None and res["departure_time"] is None
    tr = read_trajectory(tmp_path / "o" / res["trajectory"])
    sample = scene.two_fiber().dt * scene.run.sample_steps
    assert t_end <= tr["time_s"][-1] < t_end + sample + 1e-12
    assert res["steps"] == (len(tr["time_s"]) - 1) * scene.run.sample_steps
    assert not tr["sliding"].any() and (tr["contacts"] >= 1).all()


SMALL = tomllib.loads((INPUTS / "floc_helix.toml").read_text())


def small_scene(strain=0.4, checkpoint=0.2):
    t = dict(SMALL)
    t = {**t, "suspension": {**t["suspension"], "nL3": 6.0, "box": [1.5, 1.5, 1.5]},
         "run": {"strain": strain, "dt": 0.002, "output_every": 0.02, "dump_every": 0.1,
                 "checkpoint_every": checkpoint}}
    return parse_scene(t)


def stress_array(folder, scene):
    s = read_stress(Path(folder) / f"{scene.scene.name}.stress")
    return np.column_stack([s[k] for k in ("sxx", "syy", "szz", "sxy", "sxz", "syz")])


def final_positions(folder, scene):
    c = read_dump(Path(folder) / f"{scene.scene.name}.final.dump")[-1].columns
    return np.column_stack([c["x"], c["y"], c["z"], c["d_qw"], c["d_qx"], c["d_qy"], c["d_qz"]])


@pytest.fixture(scope="module")
def small_full(tmp_path_factory):
    """small_scene() run uninterrupted by ``lmp`` (checkpoints at steps 100 and 200), read
    by the deck, resume and dump tests."""
    scene = small_scene(strain=0.4, checkpoint=0.2)
    out = tmp_path_factory.mktemp("small") / "full"
    run_scene(scene, out, quiet=True)
    return scene, out


@pytest.mark.mpi
def test_same_deck_lmp_python_mpirun(tmp_path, small_full):
    """The deck run by lmp (the shared run: run_scene writes the folder and runs lmp), by
    the Python module and by mpirun -np 2 lmp."""
    scene, full = small_full
    system = scene.build()
    runs = {"lmp": (stress_array(full, scene), final_positions(full, scene))}
    for how in ("python", "mpirun"):
        files = write_folder(system, tmp_path / how)
        if how == "python":
            run_python(files, system.program, quiet=True)
        else:
            run_lmp(files, system.program, np_=2, quiet=True)
        runs[how] = (stress_array(tmp_path / how, scene), final_positions(tmp_path / how, scene))
    ref_s, ref_x = runs["lmp"]
    assert len(ref_s) == 21
    for how in ("python", "mpirun"):
        s, x = runs[how]
        np.testing.assert_allclose(s, ref_s, rtol=1e-8, atol=1e-8 * np.abs(ref_s).max())
        np.testing.assert_allclose(x, ref_x, rtol=1e-8, atol=1e-10)


def test_resume_reproduces_uninterrupted(tmp_path, small_full):
    scene, full = small_full
    # interrupted after the first checkpoint: the folder as it was then
    system = scene.build()
    files = write_folder(system, tmp_path / "cut")
    (ckpt,) = full.glob(f"{scene.scene.name}.*.100.restart")
    shutil.copy(ckpt, tmp_path / "cut")
    res = run_scene(scene, tmp_path / "cut", resume=True, quiet=True)
    assert res["strain"] == pytest.approx(0.4)
    np.testing.assert_allclose(final_positions(tmp_path / "cut", scene), final_positions(full, scene),
                               rtol=1e-8, atol=1e-10)
    s_full, s_cut = stress_array(full, scene), stress_array(tmp_path / "cut", scene)
    np.testing.assert_allclose(s_cut[-10:], s_full[-10:], rtol=1e-8, atol=1e-8 * np.abs(s_full).max())
    assert files.resume_deck.exists() and "read_restart" in files.resume_deck.read_text()


def test_resume_from_latest_checkpoint_in_place(tmp_path, small_full):
    scene, full = small_full
    out = tmp_path / "o"
    shutil.copytree(full, out)
    ref = final_positions(out, scene)
    for p in out.glob("*.200.restart"):
        p.unlink()
    res = run_scene(scene, out, resume=True, quiet=True)
    np.testing.assert_allclose(final_positions(out, scene), ref, rtol=1e-8, atol=1e-10)
    assert res["eta_sp"] > 0


def test_dump_readable_by_mdanalysis(small_full):
    import MDAnalysis as mda
    scene, full = small_full
    u = mda.Universe(str(full / f"{scene.scene.name}.dump"), format="LAMMPSDUMP")
    n_atoms = sum(f.n_seg for f in scene.build().fibers)
    # a frame every 0.1 to strain 0.4
    assert u.atoms.n_atoms == n_atoms and len(u.trajectory) == 5


def test_demo_cli(short_demo):
    """``pyfiberlmp demo`` (its scene shortened to strain 1: tests/driver/conftest.py)."""
    out = short_demo
    summary = json.loads((out / "summary.json").read_text())
    assert summary["eta_sp"] > 0 and summary["n_fibers"] == 33
    assert (out / "demo-stress.png").stat().st_size > 1000
    assert (out / "demo-snapshot.png").stat().st_size > 1000
