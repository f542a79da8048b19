"""Results folders hold one run, so every file in one is that run's: a folder with
another run's files is refused unless --overwrite or --resume; checkpoints name the
scene that wrote them; --resume falls back past unreadable checkpoints; a resumed
folder equals the uninterrupted one, file for file."""
import re
import shutil
from pathlib import Path

import pytest

from pyfiberlmp.cli import main
from pyfiberlmp.results import RunFiles, read_stress

INPUTS = Path(__file__).resolve().parents[2] / "inputs"
NAME = "floc_helix"


def scene_file(folder: Path, strain: float = 0.3, seed: int = 1) -> Path:
    """floc_helix, 20 fibers in a box of 1.5 L, ``strain`` in outputs of 0.02 (10 steps),
    checkpoint and dump every 0.1 (50 steps)."""
    text = (INPUTS / f"{NAME}.toml").read_text()
    text = text.replace("nL3 = 20.0", "nL3 = 6.0").replace("box = [2.0, 2.0, 2.0]", "box = [1.5, 1.5, 1.5]")
    text = text.replace("seed = 1", f"seed = {seed}")
    text = text[:text.index("[run]")] + (f"[run]\nstrain = {strain}\ndt = 0.002\noutput_every = 0.02\n"
                                          "dump_every = 0.1\ncheckpoint_every = 0.1\n")
    path = folder / f"scene-{strain}-{seed}.toml"
    path.write_text(text)
    return path


def run(*args: str) -> int:
    return main(["run", *map(str, args)])


def outputs(folder: Path) -> dict[str, list[list[str]]]:
    """What a run writes that must not depend on an interruption (not the log, the wall
    time): the stress file, the dump and the final dump, as lines of tokens."""
    return {s: [ln.split() for ln in (folder / f"{NAME}{s}").read_text().splitlines()]
            for s in (".stress", ".dump", ".final.dump")}


def assert_same_files(got: dict, want: dict) -> None:
    """Line for line and token for token; numbers to round-off (a restart file re-reads
    the positions, which LAMMPS remaps into the box: up to an ulp apart)."""
    for suffix, lines in want.items():
        assert len(got[suffix]) == len(lines), suffix
        for k, (a, b) in enumerate(zip(got[suffix], lines)):
            assert len(a) == len(b), (suffix, k)
            for x, y in zip(a, b):
                if x != y:
                    assert abs(float(x) - float(y)) <= 1e-13 * max(1.0, abs(float(y))), (suffix, k, x, y)


@pytest.fixture(scope="module")
def full(tmp_path_factory) -> tuple[Path, Path]:
    """The scene and its uninterrupted run: checkpoints at steps 50, 100 and 150."""
    tmp = tmp_path_factory.mktemp("full")
    scene = scene_file(tmp)
    assert run(scene, "--out", tmp / "full") == 0
    return scene, tmp / "full"


def interrupted(full_dir: Path, out: Path, killed_after: int) -> RunFiles:
    """The folder as a run killed after writing step ``killed_after`` leaves it: later
    checkpoints absent, the stress file and the dump cut at that step (mid-line, as a
    kill leaves them), no final dump, no summary."""
    shutil.copytree(full_dir, out)
    files = RunFiles(out, NAME)
    for c in files.checkpoints():
        if c.step > killed_after:
            c.path.unlink()
    for f in (files.final, files.summary):
        f.unlink()
    stress = files.stress.read_text()
    cut = stress.find(f"\n{killed_after + 10} ")
    if cut >= 0:
        files.stress.write_text(stress[:cut + 12])    # and part of the next row
    dump = files.dump.read_text()
    frame = [m.start() for m in re.finditer(r"^ITEM: TIMESTEP\n(\d+)$", dump, re.M)
             if int(m.group(1)) > killed_after]
    files.dump.write_text(dump[:frame[0] + 40] if frame else dump)
    return files


@pytest.mark.parametrize("how", [[], ["--python"]], ids=["lmp", "in-process"])
def test_resume_after_kill_writes_what_the_uninterrupted_run_writes(full, tmp_path, how):
    """Killed at step 130, resumed from the checkpoint at 100 (by lmp or in this process):
    stress file, dump and final dump are line for line the uninterrupted run's (one
    header, no repeated row or frame)."""
    scene, full_dir = full
    files = interrupted(full_dir, tmp_path / "cut", 130)
    assert run(scene, "--out", files.out, "--resume", *how) == 0
    assert_same_files(outputs(files.out), outputs(full_dir))
    text = files.stress.read_text()
    assert text.count("# ") == 2 and len(read_stress(files.stress)["step"]) == 16


def test_resume_falls_back_past_unreadable_checkpoints(full, tmp_path, capsys):
    """The newest checkpoint empty, the one before truncated (killed while writing the
    last checkpoint, after an earlier crash): --resume says so and continues from the
    newest readable one (step 50), with the same result."""
    scene, full_dir = full
    files = interrupted(full_dir, tmp_path / "cut", 150)
    ckpts = {c.step: c.path for c in files.checkpoints()}
    ckpts[150].write_bytes(b"")
    ckpts[100].write_bytes(ckpts[100].read_bytes()[:5000])
    assert run(scene, "--out", files.out, "--resume") == 0
    err = capsys.readouterr().err
    assert f"resuming from {ckpts[50].name}" in err
    assert ckpts[150].name in err and ckpts[100].name in err
    assert_same_files(outputs(files.out), outputs(full_dir))


def test_checkpoints_name_their_scene_and_step(full):
    scene, full_dir = full
    ckpts = RunFiles(full_dir, NAME).checkpoints()
    assert [c.step for c in ckpts] == [50, 100, 150]
    assert len({c.scene for c in ckpts}) == 1 and re.fullmatch(r"[0-9a-f]{12}", ckpts[0].scene)


def test_folder_of_another_run_refused_unless_overwrite(full, tmp_path, capsys):
    """A second scene into a used folder: refused, nothing touched; with --overwrite the
    folder holds only the new run (no checkpoint of the old one is left)."""
    _, full_dir = full
    out = tmp_path / "reuse"
    shutil.copytree(full_dir, out)
    before = sorted(p.name for p in out.iterdir())
    short = scene_file(tmp_path, strain=0.1, seed=2)
    assert run(short, "--out", out) == 2
    err = capsys.readouterr().err
    assert "another run's files" in err and "--overwrite" in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in out.iterdir()) == before
    assert run(short, "--out", out, "--overwrite") == 0
    assert [c.step for c in RunFiles(out, NAME).checkpoints()] == [50]
    assert read_stress(out / f"{NAME}.stress")["step"][-1] == 50


def test_resume_refuses_checkpoints_of_another_scene(full, tmp_path, capsys):
    """--resume with a different scene (here: another seed) on a folder of checkpoints."""
    _, full_dir = full
    out = tmp_path / "other"
    shutil.copytree(full_dir, out)
    before = outputs(out)
    assert run(scene_file(tmp_path, seed=2), "--out", out, "--resume") == 2
    err = capsys.readouterr().err
    assert "written by another scene" in err and len(err.strip().splitlines()) == 1
    assert outputs(out) == before


def test_overwrite_clears_only_results_folders(tmp_path, capsys):
    """--overwrite never clears a folder that is not a results folder (no scene.toml)."""
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("keep me")
    assert run(scene_file(tmp_path, strain=0.1), "--out", out, "--overwrite") == 2
    assert "not a results folder" in capsys.readouterr().err
    assert (out / "thesis.tex").read_text() == "keep me"
