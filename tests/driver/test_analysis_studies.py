"""The studies' command: the --quick variants of the seeds' scenes are valid scenes
of the intended size, and a study name outside the list is refused."""
from pathlib import Path

import pytest

from pyfiberlmp.cli import main
from pyfiberlmp.scenes import load_scene
from pyfiberlmp.studies import FLOC_SCENES, QUICK, RHEOLOGY, STAR_STIFFNESS, rheology_scene
from pyfiberlmp.tables import merge

INPUTS = Path(__file__).resolve().parents[2] / "inputs"


def test_quick_studies_are_valid_small_scenes():
    for name in FLOC_SCENES:
        scene = load_scene(INPUTS / f"{name}.toml", QUICK["floc"])
        full = load_scene(INPUTS / f"{name}.toml")
        assert scene.run.strain == 1.0 and full.run.strain == 1500.0
        assert scene.suspension.nL3 == full.suspension.nL3 and scene.contacts == full.contacts
        assert scene.suspension.n_fibers < full.suspension.n_fibers
    for variant, (_, key) in RHEOLOGY.items():
        quick, full = rheology_scene(INPUTS, variant, True), rheology_scene(INPUTS, variant, False)
        assert list(quick.sweep.parameters) == list(full.sweep.parameters) == [key]
        assert [len(r) for r in quick.points()] == [2, 2] and full.sweep.replicates == 3
        assert quick.contacts == full.contacts and (quick.contacts.mu_s == 20.0) == variant.endswith("mu20")
    rigid = rheology_scene(INPUTS, "rigid_straight_mu0")
    # one segment of length L: the accuracy step 1 / (a gammadot L) of implicit contacts
    assert rigid.fibers.n_seg == 1 and rigid.points()[0][0].dt == pytest.approx(1 / rigid.contacts.a, rel=1e-12)
    assert max(STAR_STIFFNESS[False]) == 10.0    # beyond the explicit literature's reach
    for quick in (False, True):
        for s in STAR_STIFFNESS[quick]:
            over = {"floc": {"stiffness": s}}
            star = load_scene(INPUTS / "star_floc.toml", merge(over, QUICK["star"]) if quick else over)
            assert star.floc.stiffness == s and star.floc.strain == (6.0 if quick else 100.0)


def test_unknown_study_is_refused(capsys):
    with pytest.raises(SystemExit):
        main(["study", "nonsense"])
    assert "invalid choice" in capsys.readouterr().err


def test_a_stopped_floc_study_resumes_with_its_finished_runs_kept(tmp_path, monkeypatch, capsys):
    """Two quick floc scenes shortened to strain 0.2: the study stops in its second run;
    again without --resume it is refused in one line; with --resume the first run is kept
    as it was (its summary untouched, reported with its own wall time) and only the
    second runs."""
    import dataclasses
    import json

    from pyfiberlmp import studies
    from pyfiberlmp.scenes import kind_of

    monkeypatch.setattr(studies, "FLOC_SCENES", ("floc_straight", "floc_frictionless"))
    monkeypatch.setitem(studies.QUICK, "floc", merge(QUICK["floc"], {"run": {"strain": 0.2, "dump_every": 0.1}}))
    ran = []

    def counted(scene):
        def run(scene, request):
            ran.append(scene.scene.name)
            if scene.scene.name == "floc_frictionless" and len(ran) == 2:
                raise RuntimeError("stopped")
            return kind_of(scene).run(scene, request)
        return dataclasses.replace(kind_of(scene), run=run)

    monkeypatch.setattr(studies, "kind_of", counted)
    out = tmp_path / "study"
    with pytest.raises(RuntimeError, match="stopped"):
        studies.run_study("floc", INPUTS, out, quick=True)
    first = out / "floc_straight" / "summary.json"
    kept = first.read_text()
    assert main(["study", "floc", "--quick", "--inputs", str(INPUTS), "--out", str(out)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    report = studies.run_study("floc", INPUTS, out, quick=True, resume=True)
    assert ran == ["floc_straight", "floc_frictionless", "floc_frictionless"]
    assert first.read_text() == kept
    wall = json.loads(kept)["wall_seconds"]
    assert f"| [floc_straight](floc_straight/report.md) | {wall:.4g} |" in report.read_text()
    assert (out / "floc_frictionless" / "summary.json").is_file()
