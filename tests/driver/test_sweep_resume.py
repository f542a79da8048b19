"""pyfiberlmp sweep --resume: a sweep stopped part-way and resumed writes what the
uninterrupted sweep writes and runs only what was missing: finished runs kept, the
cut-off run continued from its latest checkpoint (rheology) or run again from its start
(kinds without checkpoints), the rest run; a folder of another scene is refused."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pyfiberlmp.cli import main
from pyfiberlmp.results import SCENE_RECORD, RunFiles, read_stress, results_folder, write_json
from pyfiberlmp.scenes import contact, handsheet, load_scene, shear, star, sweep_scene
from pyfiberlmp.scenes.handsheet_sweep import REPORTED

INPUTS = Path(__file__).resolve().parents[2] / "inputs"

# two points x two replicates of 6 and 10 three-segment arcs, 100 implicit steps each,
# checkpoints at steps 50 and 100
RHEOLOGY = """
[scene]
name = "tiny"
kind = "rheology"

[fibers]
n_seg = 3
aspect_ratio = 30.0
shape = "arc"
theta_eq = 0.3
stiffness = 0.5

[suspension]
nL3 = 3.0
box = [1.25, 1.25, 1.25]
seed = 3

[contacts]
F0 = 1.0
a = 1500.0
h_cut = 0.0067
scheme = "implicit"
tol = 1e-4

[run]
strain = 0.2
dt = 0.002
output_every = 0.02
checkpoint_every = 0.1

[sweep]
replicates = 2
steady_from = 0.1

[sweep.parameters]
"suspension.nL3" = [3.0, 5.0]
"""


class Stopped(BaseException):
    """The sweep's process ends here (a session ends, the machine reboots): nothing in the
    sweep catches it, not even a handsheet replicate's failure handler."""


class Runs:
    """The kind's runner, counted: ``calls`` lists (run name, resumed) of every run;
    ``cut`` is the 1-based call that stops the sweep: ``kill(scene, request)`` then leaves
    its folder as an interrupted run leaves it, and the sweep's process ends (:class:`Stopped`)."""

    def __init__(self, run, cut: int = 0, kill=None):
        self.run, self.cut, self.kill, self.calls = run, cut, kill, []

    def __call__(self, scene, request, *args, **kw):
        self.calls.append((scene.scene.name, request.resume))
        if len(self.calls) == self.cut:
            self.kill(scene, request, *args, **kw)
            raise Stopped
        return self.run(scene, request, *args, **kw)


def without_walls(value):
    """The sweep's record without its wall times (a resumed sweep ran for another time)."""
    if isinstance(value, dict):
        return {k: without_walls(v) for k, v in value.items() if not k.startswith("wall_seconds")}
    if isinstance(value, list):
        return [without_walls(v) for v in value]
    return value


def sweep_json(out: Path) -> dict:
    return json.loads((out / "sweep.json").read_text())


def test_rheology_sweep_resumed_from_a_cut_replicate_equals_the_uninterrupted_one(tmp_path, monkeypatch, capsys):
    """Stopped in the second replicate after its checkpoint at step 50: resumed, the first
    replicate is kept, the second continues from step 50, the second point runs; sweep.json
    is the uninterrupted sweep's, number for number, and so is the continued run's stress."""
    scene = tmp_path / "tiny.toml"
    scene.write_text(RHEOLOGY)
    shear_run = shear.run
    full = Runs(shear_run)
    monkeypatch.setattr(shear, "run", full)
    assert main(["sweep", str(scene), "--out", str(tmp_path / "full")]) == 0
    assert full.calls == [(f"tiny-p{i}-r{r}", False) for i in (0, 1) for r in (0, 1)]

    def killed_after_step_50(one, request):
        shear_run(one, request)
        files = RunFiles(request.out, one.scene.name)
        for c in files.checkpoints():
            if c.step > 50:
                c.path.unlink()
        files.summary.unlink()
        files.final.unlink()

    cut = Runs(shear_run, cut=2, kill=killed_after_step_50)
    monkeypatch.setattr(shear, "run", cut)
    with pytest.raises(Stopped):
        main(["sweep", str(scene), "--out", str(tmp_path / "cut")])
    assert not (tmp_path / "cut" / "sweep.json").exists() and not (tmp_path / "cut" / "tiny-p1-r0").exists()

    resumed = Runs(shear_run)
    monkeypatch.setattr(shear, "run", resumed)
    assert main(["sweep", str(scene), "--out", str(tmp_path / "cut"), "--resume"]) == 0
    assert resumed.calls == [("tiny-p0-r1", True), ("tiny-p1-r0", False), ("tiny-p1-r1", False)]
    err = capsys.readouterr().err
    assert "tiny-p0-r0: finished, kept" in err and "tiny-p0-r1: cut off, continuing from its latest checkpoint" in err
    assert sweep_json(tmp_path / "cut") == sweep_json(tmp_path / "full")
    s_cut = read_stress(tmp_path / "cut" / "tiny-p0-r1" / "tiny-p0-r1.stress")
    s_full = read_stress(tmp_path / "full" / "tiny-p0-r1" / "tiny-p0-r1.stress")
    assert len(s_cut["step"]) == 11
    for key, col in s_full.items():
        np.testing.assert_array_equal(s_cut[key], col, err_msg=key)


def contact_scene(folder: Path, viscosities=(20.0e-6, 50.0e-6)) -> Path:
    """The two-fiber scene, 5 segments, a grid of two viscosities, each run for 1 s."""
    text = (INPUTS / "two_fiber_contact.toml").read_text().replace("n_seg = 10", "n_seg = 5")
    path = folder / f"contact-{len(list(folder.glob('contact-*.toml')))}.toml"
    path.write_text(text.replace("time = 60.0", "time = 1.0")
                    + f'\n[sweep.values]\n"fluid.kinematic_viscosity" = {list(viscosities)}\n')
    return path


def test_contact_sweep_resumed_runs_the_cut_point_again_and_refuses_another_scene(tmp_path, monkeypatch, capsys):
    """The contact kind has no checkpoints: the point cut off runs again from its start,
    said on stderr; the table, plots' data and sweep.json are the uninterrupted sweep's.
    Resuming with another grid, or a run folder of another scene, is refused in one line
    and touches nothing; --resume with --overwrite is refused."""
    scene = contact_scene(tmp_path)
    full = Runs(contact.run)
    monkeypatch.setattr(contact, "run", full)
    assert main(["sweep", str(scene), "--out", str(tmp_path / "full")]) == 0
    assert len(full.calls) == 2

    def killed_in_its_run(one, request):    # its folder made, the run not finished
        results_folder(request.out, one.scene.name)
        (request.out / "fibers.data").write_text("")

    cut = Runs(full.run, cut=1, kill=killed_in_its_run)
    monkeypatch.setattr(contact, "run", cut)
    out = tmp_path / "cut"
    with pytest.raises(Stopped):
        main(["sweep", str(scene), "--out", str(out)])

    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    for other in (contact_scene(tmp_path, (20.0e-6, 60.0e-6)), INPUTS / "two_fiber_sweep.toml"):
        assert main(["sweep", str(other), "--out", str(out), "--resume"]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "another scene or other parameters" in err, err
    assert main(["sweep", str(scene), "--out", str(out), "--resume", "--overwrite"]) == 2
    assert "give one" in capsys.readouterr().err
    assert main(["sweep", str(scene), "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "holds no sweep run to resume" in capsys.readouterr().err
    # a run's folder recorded for another scene
    record = out / "two_fiber_contact-p0" / SCENE_RECORD
    mine = record.read_text()
    record.write_text(mine.replace('"scene_id": "', '"scene_id": "0'))
    assert main(["sweep", str(scene), "--out", str(out), "--resume"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "two_fiber_contact-p0 was written by scene" in err
    record.write_text(mine)
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before

    resumed = Runs(full.run)
    monkeypatch.setattr(contact, "run", resumed)
    assert main(["sweep", str(scene), "--out", str(out), "--resume"]) == 0
    assert resumed.calls == [("two_fiber_contact-p0", False), ("two_fiber_contact-p1", False)]
    assert "two_fiber_contact-p0: cut off or failed (its runs write no checkpoints), running it again" \
        in capsys.readouterr().err
    assert sweep_json(out) == sweep_json(tmp_path / "full")
    assert (out / "sweep.csv").read_text() == (tmp_path / "full" / "sweep.csv").read_text()
    # resumed again when finished: every run kept, the same record
    kept = Runs(full.run)
    monkeypatch.setattr(contact, "run", kept)
    assert main(["sweep", str(scene), "--out", str(out), "--resume"]) == 0
    assert kept.calls == [] and sweep_json(out) == sweep_json(tmp_path / "full")


def star_trial(scene, request, mu_s=None):
    """A star trial's outcome as the real run records it (summary.json), intact from mu_s
    0.37 on: the bisection, not the floc, is under test."""
    results_folder(request.out, scene.scene.name)
    return write_json(request.out / "summary.json", dict(scene=scene.scene.name, mu_s=mu_s, intact=mu_s >= 0.37))


def test_star_bisection_resumes_from_the_trials_it_has(tmp_path, monkeypatch):
    """mu 0 (apart), 0.5 (intact), then halvings 0.25, 0.375, 0.3125: stopped in the third
    trial, the resumed search reads the first two back and runs the last three."""
    scene = load_scene(INPUTS / "star_floc.toml", {"bisection": {"mu_low": 0.0, "mu_high": 0.5, "iterations": 3,
                                                                 "doublings": 2}})
    full = Runs(star_trial)
    monkeypatch.setattr(star, "run", full)
    want = sweep_scene(scene, tmp_path / "full")
    assert [t["mu_s"] for t in want["trials"]] == [0.0, 0.5, 0.25, 0.375, 0.3125]
    assert want["bracket"] == [0.3125, 0.375]
    monkeypatch.setattr(star, "run", Runs(star_trial, cut=3, kill=lambda *a, **k: None))
    with pytest.raises(Stopped):
        sweep_scene(scene, tmp_path / "cut")
    resumed = Runs(star_trial)
    monkeypatch.setattr(star, "run", resumed)
    sweep_scene(scene, tmp_path / "cut", resume=True)
    assert len(resumed.calls) == 3
    assert sweep_json(tmp_path / "cut") == sweep_json(tmp_path / "full")


def handsheet_replicate(scene, request):
    """A handsheet replicate's outcome as numbers of its seed and friction, written as the
    real run writes what the sweep reads (summary.json, NAME-curve.csv)."""
    files = results_folder(request.out, scene.scene.name)
    x = scene.sheet.seed + scene.contacts.mu_s / 3
    np.savetxt(files.path("-curve.csv"), [[0.01, x, x / 7], [0.02, 2 * x, 2 * x / 7]], delimiter=",",
               comments="", header="strain,T_over_eta0_up_L,T_over_EY_b2")
    return write_json(files.summary, dict(scene=scene.scene.name, wall_seconds=1.5,
                                          **{k: x / (j + 1) for j, k in enumerate(REPORTED)}))


def test_handsheet_sweep_resumed_runs_the_cut_replicate_again(tmp_path, monkeypatch, capsys):
    """Cases mu_s 0.5, 0.3 and (a second group) 0.5 again, two replicates: stopped in the
    second replicate of the first case, the resumed sweep keeps the first (counting its
    wall time), runs the second again from its start and the second case; the third is the
    first's results, as in one go."""
    groups = [{"name": "friction", "parameters": {"contacts.mu_s": [0.5, 0.3]}},
              {"name": "again", "parameters": {"contacts.mu_s": [0.5]}}]
    scene = load_scene(INPUTS / "handsheet.toml", {"sweep": {"parameters": None, "groups": groups}})
    full = Runs(handsheet_replicate)
    monkeypatch.setattr(handsheet, "run", full)
    want = sweep_scene(scene, tmp_path / "full")
    assert len(full.calls) == 4 and want["cases"][2]["same_as"] == 0

    monkeypatch.setattr(handsheet, "run", Runs(handsheet_replicate, cut=2,
                                               kill=lambda one, request: results_folder(request.out, "x")))
    with pytest.raises(Stopped):
        sweep_scene(scene, tmp_path / "cut")
    resumed = Runs(handsheet_replicate)
    monkeypatch.setattr(handsheet, "run", resumed)
    got = sweep_scene(scene, tmp_path / "cut", resume=True)
    assert [name for name, _ in resumed.calls] == ["handsheet-c0-r1", "handsheet-c1-r0", "handsheet-c1-r1"]
    err = capsys.readouterr().err
    assert "handsheet-c0-r1: cut off or failed (its runs write no checkpoints), running it again" in err
    assert without_walls(sweep_json(tmp_path / "cut")) == without_walls(sweep_json(tmp_path / "full"))
    assert got["cases"][0]["wall_seconds"] >= 1.5
