"""The scene catalog: a kind added through the catalog alone (one Kind, no other
change) is checked, run, overridden and refused by the CLI like the built-in kinds."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import pytest

from pyfiberlmp import scenes
from pyfiberlmp.cli import main
from pyfiberlmp.results import results_folder, write_json
from pyfiberlmp.scenes import Kind, SceneInfo
from pyfiberlmp.tables import check


@dataclass(frozen=True)
class Spin:
    turns: int
    rate: float = 1.0

    def __post_init__(self) -> None:
        check(self.turns >= 1, "turns", f"must be >= 1, got {self.turns}")
        check(self.rate > 0, "rate", f"must be > 0, got {self.rate}")


@dataclass(frozen=True)
class SpinScene:
    scene: SceneInfo
    spin: Spin


def run_spin(scene: SpinScene, request) -> dict:
    files = results_folder(request.out, scene.scene.name, request.scene_text)
    s = scene.spin
    return write_json(files.summary, dict(scene=scene.scene.name, angle=2 * math.pi * s.turns,
                                          time=s.turns / s.rate))


TOY = """[scene]
name = "toy"
kind = "spin"

[spin]
turns = 3
rate = 2.0
"""


@pytest.fixture
def toy(tmp_path):
    scenes.register(Kind("spin", SpinScene, run_spin, run_length=("spin", "rate")))
    path = tmp_path / "toy.toml"
    path.write_text(TOY)
    yield path
    del scenes.CATALOG["spin"]


def test_toy_kind_checks_and_runs(toy, tmp_path, capsys):
    assert main(["check", str(toy)]) == 0
    assert "valid spin scene 'toy'" in capsys.readouterr().out
    out = tmp_path / "o"
    assert main(["run", str(toy), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["angle"] == pytest.approx(6 * math.pi) and summary["time"] == pytest.approx(1.5)
    assert (out / "scene.toml").read_text() == TOY


def test_toy_kind_run_length_override(toy, tmp_path):
    assert main(["run", str(toy), "--out", str(tmp_path / "o"), "--strain", "6.0"]) == 0
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["time"] == pytest.approx(0.5)


def test_toy_kind_bad_value_and_missing_sweep_refused(toy, tmp_path, capsys):
    toy.write_text(TOY.replace("turns = 3", "turns = 0"))
    assert main(["run", str(toy), "--out", str(tmp_path / "o")]) == 2
    assert "spin.turns: must be >= 1" in capsys.readouterr().err
    toy.write_text(TOY)
    assert main(["sweep", str(toy), "--out", str(tmp_path / "s")]) == 2
    assert "'spin' scenes have no sweep" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["toy.toml"]


ROD = """[model]
spacings = [0.9, 0.7]
aspect_ratios = [3.0]

[ensemble]
orientations = 8
replicates = 2
periods = 0.25
dstrain = 0.05

[[shapes]]
name = "rod"
kind = "straight"
"""


def test_rigid_shape_file_is_the_shapes_kind(tmp_path, capsys):
    """A file with [[shapes]] and no [scene] is the catalog's shapes kind: checked, run
    into a results folder (in one process, no run length to override)."""
    scene = tmp_path / "rod.toml"
    scene.write_text(ROD)
    assert main(["check", str(scene)]) == 0
    assert "valid shapes scene" in capsys.readouterr().out
    assert main(["run", str(scene), "--out", str(tmp_path / "o"), "--np", "2"]) == 2
    assert main(["run", str(scene), "--out", str(tmp_path / "o"), "--strain", "1.0"]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rod.toml"]
    assert main(["run", str(scene), "--out", str(tmp_path / "o")]) == 0
    (row,) = json.loads((tmp_path / "o" / "rigid_shapes.json").read_text())["results"]
    assert row["shape"] == "rod" and row["curl_index"] == 0.0 and row["aspect_ratio"] == 3.0
    assert (tmp_path / "o" / "scene.toml").read_text() == ROD
