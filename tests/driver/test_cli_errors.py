"""Every CLI error is one line on stderr with exit code 2, and ``check`` refuses, before
anything runs, what LAMMPS would fail later: unstable steps, step counts and bin counts
over LAMMPS's int, memory, a contact range over half the box, inexact run lengths."""
import os
import re
import time
from pathlib import Path

import pytest

from pyfiberlmp.cli import main
from pyfiberlmp.model import SegmentDrag
from pyfiberlmp.scenes import load_scene

from explicit_floc import explicit_file, explicit_text

INPUTS = Path(__file__).resolve().parents[2] / "inputs"
BASE = INPUTS / "floc_straight.toml"    # n_seg 5, r_p 75, F0 1, kt 1000, mu_s 20


def with_values(tmp_path: Path, **tables) -> Path:
    """floc_straight.toml on the explicit path with ``key = value`` lines replaced, table by
    table (``run={"dt": 0.01}``)."""
    text = explicit_text(BASE.name)
    for table, values in tables.items():
        head = text.index(f"[{table}]")
        end = text.find("\n[", head + 1)
        end = len(text) if end < 0 else end
        section = text[head:end]
        for key, value in values.items():
            line = f"{key} = {value!r}".replace("(", "[").replace(")", "]")
            section, n = re.subn(rf"^{key} = .*$", line, section, flags=re.M)
            if not n:
                section = section.rstrip("\n") + f"\n{line}\n"
        text = text[:head] + section + text[end:]
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return path


def one_line_error(capsys, *argv) -> str:
    assert main(list(map(str, argv))) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    return lines[0]


def test_folder_as_scene(tmp_path, capsys):
    err = one_line_error(capsys, "check", tmp_path)
    assert str(tmp_path) in err and "folder" in err


def test_scene_not_utf8_names_the_file(tmp_path, capsys):
    path = tmp_path / "latin1.toml"
    path.write_bytes(BASE.read_bytes().replace(b"no curl", b"no curl \xe9t\xe9"))
    err = one_line_error(capsys, "run", path, "--out", tmp_path / "o")
    assert str(path) in err and "UTF-8" in err
    assert not (tmp_path / "o").exists()


def test_out_below_a_file(tmp_path, capsys):
    (tmp_path / "file").write_text("")
    err = one_line_error(capsys, "run", BASE, "--out", tmp_path / "file" / "o")
    assert "is a file" in err


def test_unwritable_out(tmp_path, capsys):
    """/proc takes no new folders, even for root (for whom permission bits do not count)."""
    err = one_line_error(capsys, "run", with_values(tmp_path, run={"strain": 0.02, "output_every": 0.02,
                                                                   "dump_every": 0.0, "checkpoint_every": 0.0}),
                         "--out", "/proc/pyfiberlmp-out")
    assert "/proc/pyfiberlmp-out" in err


def test_resume_and_overwrite_exclusive(tmp_path, capsys):
    assert "give one" in one_line_error(capsys, "run", BASE, "--out", tmp_path, "--resume", "--overwrite")


def test_check_reports_the_stable_steps(tmp_path, capsys):
    """The limits are the model's: a segment pushed by F0 at its centre moves less than
    two radii per step, dt F0 / zt_perp < 2 b, and the friction spring obeys fix
    fiber/stokes's dt kt / zt_par <= 10 (docs/model.md section 5.4)."""
    assert main(["check", str(explicit_file(BASE.name, tmp_path))]) == 0
    out = capsys.readouterr().out
    l, b = 0.1, 1 / 150
    d = SegmentDrag.of(1.0, l, b)
    assert f"<= {2 * b * d.zt_perp / 1.0:.4g}: contact repulsion" in out
    assert f"<= {10 * d.zt_par / 1000.0:.4g}: the friction spring" in out
    assert "7500000 steps" in out and "ending at strain 1500" in out and "800 segments" in out


def test_check_refuses_the_step_that_fails_later(tmp_path, capsys):
    """dt 0.01 (on main: accepted by check, then a blow-up at step 61): refused with the
    smaller limit, the friction spring's 10 zt_par / kt."""
    err = one_line_error(capsys, "check", with_values(tmp_path, run={"dt": 0.01}))
    zt_par = SegmentDrag.of(1.0, 0.1, 1 / 150).zt_par
    assert "run.dt" in err and f"stable step {10 * zt_par / 1000:.4g}" in err and "friction spring" in err


def test_check_refuses_unstable_frictionless_contacts(tmp_path, capsys):
    path = with_values(tmp_path, contacts={"mu_s": 0.0, "mu_k": 0.0, "kt": 0.0}, run={"dt": 0.01})
    err = one_line_error(capsys, "check", path)
    assert "run.dt" in err and "contact repulsion" in err


@pytest.mark.parametrize("tables,field,why", [
    ({"run": {"dt": 1e-12}}, "run.dt", "over LAMMPS's limit 2147483647"),
    ({"suspension": {"box": (1e6, 1e6, 1e6), "nL3": 1e-18}}, "suspension.box", "neighbor bins"),
    ({"fibers": {"n_seg": 100000, "aspect_ratio": 1e6}}, "suspension", "GB"),
    ({"contacts": {"h_cut": 1.0}}, "contacts.h_cut", "half the narrowest width of the sheared box"),
    ({"run": {"dt": 0.00015, "output_every": 0.2, "strain": 2.0, "dump_every": 0.0, "checkpoint_every": 0.0}},
     "run.output_every", "whole multiple of dt"),
    ({"run": {"strain": 2.5, "output_every": 1.0, "dump_every": 0.0, "checkpoint_every": 0.0}},
     "run.strain", "whole multiple of output_every"),
])
def test_check_refuses_quickly(tmp_path, capsys, tables, field, why):
    """Each refused in well under a second, before anything is built, naming the field."""
    t0 = time.perf_counter()
    err = one_line_error(capsys, "check", with_values(tmp_path, **tables))
    assert time.perf_counter() - t0 < 1.0
    assert f"error: {field}:" in err and why in err


def test_memory_estimate_is_below_the_machine():
    """The catalog scene fits: its estimate (1 kB per segment and ghost copy) is small."""
    scene = load_scene(BASE)
    assert scene.memory_estimate < 1e8 < os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


@pytest.mark.parametrize("in_process", [False, True])
def test_lammps_error_is_one_line(tmp_path, in_process):
    """A deck LAMMPS refuses (here a damaged data file): the run's error is LAMMPS's own
    ERROR line with the folder and the log, not the last 40 lines of output."""
    from pyfiberlmp.runner import run_lmp, run_python
    from pyfiberlmp.scenes.shear import write_folder

    build = load_scene(with_values(tmp_path, suspension={"nL3": 1.0},
                                   run={"strain": 0.02, "output_every": 0.02, "dump_every": 0.0,
                                        "checkpoint_every": 0.0})).build()
    files = write_folder(build, tmp_path / "o")
    files.data.write_text(files.data.read_text().replace("Atoms", "Atomz"))
    with pytest.raises(RuntimeError) as err:
        if in_process:
            run_python(files, build.program, quiet=True)
        else:
            run_lmp(files, build.program, quiet=True)
    msg = str(err.value)
    assert "\n" not in msg and "ERROR" in msg and str(files.out) in msg and files.log.name in msg


@pytest.mark.parametrize("side,refused", [(2.1, True), (2.3, False)])
def test_check_takes_the_sheared_box_width_for_the_contact_reach(tmp_path, capsys, side, refused):
    """Rigid rods (one segment, l = L/2) reach 2 l + 2 b + h_cut = 1.02 L; at the flip tilt
    (lx / 2) the x faces of a cube of side s are s / sqrt(1.25) apart: 2.1 L gives half of
    0.939 L and is refused, 2.3 L gives 1.029 L and passes."""
    path = with_values(tmp_path, fibers={"n_seg": 1}, suspension={"box": (side, side, side), "nL3": 1.0})
    reach = 2 * 0.5 + 2 / 150 + 0.0067
    assert (0.5 * side / 1.25 ** 0.5 < reach) == refused
    if refused:
        err = one_line_error(capsys, "check", path)
        assert "error: contacts.h_cut:" in err and f"({0.5 * side / 1.25 ** 0.5:.4g} L;" in err
    else:
        assert main(["check", str(path)]) == 0
