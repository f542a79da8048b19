"""``pyfiberlmp check`` on the star and handsheet kinds, judged before LAMMPS runs them:
the step in use, each stable step of the contact law (a segment pushed by F0 moves less
than two radii, dt F0 / zt_perp < 2 b; the friction spring dt kt / zt_par <= 10, fix
fiber/stokes's limit), the piston's dt a load / drag < 1, step counts and sizes; an
unstable step given to a handsheet is refused naming the field."""
import math
import tomllib
from pathlib import Path

import pytest

from pyfiberlmp.cli import main
from pyfiberlmp.model import SegmentDrag
from pyfiberlmp.scenes import load_scene

from explicit_floc import EXPLICIT_DT, explicit_file, explicit_text

INPUTS = Path(__file__).resolve().parents[2] / "inputs"


def check_lines(capsys, path: Path) -> str:
    assert main(["check", str(path)]) == 0
    return capsys.readouterr().out


def test_check_star_prints_its_derived_step_and_limits(capsys):
    out = check_lines(capsys, INPUTS / "star_floc.toml")
    c = tomllib.loads((INPUTS / "star_floc.toml").read_text())["floc"]
    b, l = 1 / (2 * c["aspect_ratio"]), 1 / (2 * c["n_seg"])
    d = SegmentDrag.of(1.0, l, b)
    preload = load_scene(INPUTS / "star_floc.toml").weave.preload    # star_floc.weave of the scene's floc
    # dt k mobility = stability for the stiffer spring, k = F / (min(decay, slack) b),
    # mobility of a free segment's end, F at least the viscous scale 1
    force = max(float(preload.max()), 1.0)
    dt = c["stability"] * b * min(c["decay"], c["slack"]) / ((1 / d.zt_par + l**2 / d.zr_perp) * force)
    f_pre = float(preload.mean())
    F0, kt = f_pre * math.exp(c["rest_gap"] / c["decay"]), f_pre / (c["slack"] * b)
    assert f"dt {dt:.6g} derived from the contact law" in out
    assert f"dt {dt:.6g} <= {2 * b * d.zt_perp / F0:.4g}: contact repulsion" in out
    assert f"dt {dt:.6g} <= {10 * d.zt_par / kt:.4g}: the friction spring" in out
    steps = round(c["sample_strain"] / dt)
    n = math.ceil(c["strain"] / (steps * dt))
    assert f"{n * steps} steps ({n} samples of {steps})" in out
    assert f"5 fibers, {5 * c['n_seg']} segments" in out


def test_check_handsheet_prints_both_stages_and_the_piston(capsys):
    out = check_lines(capsys, INPUTS / "handsheet.toml")
    t = tomllib.loads((INPUTS / "handsheet.toml").read_text())
    f, c, s, fr, el = t["fibers"], t["contacts"], t["sheet"], t["formation"], t["elongation"]
    b, l = 0.5 / f["aspect_ratio"], 0.5 / f["n_seg"]
    d = SegmentDrag.of(1.0, l, b)
    for stage, dt in (("formation", fr["dt"]), ("elongation", el["dt"])):
        assert f"{stage}: dt {dt:g} <= {2 * b * d.zt_perp / c['F0']:.4g}: contact repulsion" in out
        assert f"{stage}: dt {dt:g} <= {10 * d.zt_par / c['kt']:.4g}: the friction spring" in out
    # the piston's drag is 2 dt a load: dt a load / drag = 1/2 under every load
    assert "formation: piston dt a load / drag = 0.5 < 1" in out
    # a fiber landing at the free fall speed 0.5 / (dt a) on one segment end: its whole drag
    # n_seg zt_perp U at the end's mobility 1 / zt_perp + l^2 / zr_perp, times dt a
    landing = 0.5 * f["n_seg"] * d.zt_perp * (1 / d.zt_perp + l**2 / d.zr_perp)
    assert f"dt a F_N / zeta_end = {landing:.3g} (stable below 2" in out
    # the first press: the piston falls from 2 zeta to the height of phi, dD/dt = M / (drag + sum zeta D / H)
    scene = load_scene(INPUTS / "handsheet.toml")
    H, M = 2 * s["zeta"], fr["load"]
    T = H - scene.n_fibers * math.pi * b**2 / (s["zeta"]**2 * s["phi"])
    drag, drags = fr["dt"] * c["a"] * M / 0.5, scene.n_fibers * f["n_seg"] * d.zt_perp
    assert f"drains in about {(drag * T + drags * T**2 / (2 * H)) / (M * fr['dt']):.3g} steps" in out
    press = round(fr["max_time"] / (100 * fr["dt"])) * 100      # checks of check_steps = 100
    assert f"at most {fr['max_trials']} presses of at most {press} steps" in out
    # grips at +/- u_p = b, a gauge zeta - 2 inset
    gauge = s["zeta"] - 2 * el["grip_inset"]
    pull = math.ceil(el["strain"] * gauge / (2 * b * el["dt"]) / el["sample_steps"]) * el["sample_steps"]
    assert f"elongation: {pull} steps ({pull // el['sample_steps']} samples" in out
    n_fibers = load_scene(INPUTS / "handsheet.toml").n_fibers
    assert f"{n_fibers} fibers, {n_fibers * f['n_seg']} segments" in out and "MB per rank" in out


@pytest.mark.parametrize("replace,field,why", [
    ({"dt = 2e-3": "dt = 0.05"}, "formation.dt", "contact repulsion"),
    ({"dt = 1e-3": "dt = 0.05"}, "elongation.dt", "contact repulsion"),
    # kt 1000 lowers the friction spring's limit below dt 0.015 (the repulsion allows 0.017)
    ({"kt = 50.0": "kt = 1000.0", "dt = 2e-3": "dt = 0.015"}, "formation.dt", "friction spring"),
])
def test_check_refuses_an_unstable_handsheet_step(tmp_path, capsys, replace, field, why):
    text = (INPUTS / "handsheet.toml").read_text()
    for old, new in replace.items():
        assert text.count(old) == 1
        text = text.replace(old, new)
    path = tmp_path / "s.toml"
    path.write_text(text)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert f"{field}:" in err and why in err and "stable step" in err


def test_check_refuses_a_star_sample_over_lammps_int(tmp_path, capsys):
    """S_eff 1e8: the derived step (~8e-14) makes one sample of strain 0.5 more steps than LAMMPS's int."""
    text = (INPUTS / "star_floc.toml").read_text().replace("stiffness = 0.05", "stiffness = 1e8")
    path = tmp_path / "s.toml"
    path.write_text(text)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "floc.sample_strain:" in err and "2147483647" in err


@pytest.mark.parametrize("path", [INPUTS / "rheology.toml", INPUTS.parent / "benchmarks" / "rheology_grid.toml"])
def test_check_rheology_prints_the_limits_of_every_point(capsys, path):
    """Each parameter point of the sweep gets the shear kind's lines: implicit contacts
    have no stable-step limit, and the accuracy step 1 / (a gammadot l_seg) follows each
    point's own segment length (here L / n_seg: the fibers' length is fixed)."""
    out = check_lines(capsys, path)
    t = tomllib.loads(path.read_text())
    sweep = t["sweep"]["parameters"]
    n_points = math.prod(len(v) for v in sweep.values())
    assert f"{n_points} points x {t['sweep']['replicates']} replicates" in out
    assert t["contacts"]["scheme"] == "implicit"
    assert out.count("implicit contacts: no stable-step limit from the contact stiffness") == n_points
    limit = t["fibers"]["n_seg"] / t["contacts"]["a"]
    assert out.count(f"dt {t['run']['dt']:g} <= {limit:.4g}: accuracy") == n_points
    assert "contact repulsion" not in out and "warning" not in out


def helix_with(tmp_path: Path, contacts: str = "", dt: float | None = None) -> Path:
    """floc_helix.toml on the explicit path with lines added to [contacts] and its run.dt
    replaced (or removed)."""
    text = explicit_text("floc_helix.toml").replace("[contacts]\n", f"[contacts]\n{contacts}")
    text = text.replace(EXPLICIT_DT, "" if dt is None else f"dt = {dt!r} ")
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def test_check_prints_the_chosen_implicit_step_and_its_limit(tmp_path, capsys):
    """No run.dt, implicit contacts: the accuracy step 1 / (a gammadot l_seg) = 1/300 of
    floc_helix (a = 1500/L, l_seg = L/5), and no stable-step limit."""
    out = check_lines(capsys, helix_with(tmp_path, 'scheme = "implicit"\n'))
    assert f"dt {1 / 300:.6g} chosen (run.dt not given; implicit contacts): the accuracy step" in out
    assert "no stable-step limit" in out and "contact repulsion" not in out and "warning" not in out
    assert f"dt {1 / 300:.6g} <= {1 / 300:.4g}: accuracy" in out
    assert "450000 steps (1500 outputs of 300)" in out


def test_check_warns_beyond_the_implicit_accuracy_step_not_below(tmp_path, capsys):
    """dt 1/200 > 1/300: one warning line, exit 0 (a user may choose the margin), and no
    refusal although it is beyond the explicit friction spring's 4.3e-3; 1/400: none."""
    out = check_lines(capsys, helix_with(tmp_path, 'scheme = "implicit"\n', 0.005))
    warnings = [ln for ln in out.splitlines() if "warning" in ln]
    assert len(warnings) == 1 and warnings[0].strip().startswith(f"warning: dt 0.005 is beyond {1 / 300:.4g}: accuracy")
    assert "dt 0.005 given (run.dt; implicit contacts)" in out
    out = check_lines(capsys, helix_with(tmp_path, 'scheme = "implicit"\n', 0.0025))
    assert "warning" not in out and f"dt 0.0025 <= {1 / 300:.4g}: accuracy" in out


@pytest.mark.parametrize("name", ["floc_helix.toml", "floc_straight.toml", "floc_frictionless.toml",
                                  "floc_flexible.toml"])
def test_shipped_flocculation_scenes_are_implicit_within_the_accuracy_step(capsys, name):
    """The flocculation scenes ship implicit contacts at dt 2e-3, 10x the explicit 2e-4 and
    within the accuracy step 1/300 of their a = 1500/L, l_seg = L/5: no warning."""
    out = check_lines(capsys, INPUTS / name)
    assert f"dt 0.002 <= {1 / 300:.4g}: accuracy" in out and "warning" not in out
    assert "750000 steps" in out


def test_check_warns_beyond_the_explicit_monotone_step(tmp_path, capsys):
    """Explicit: dt 1e-3 is stable (below 2 b zt_perp / F0 and 10 zt_par / kt) but beyond
    the monotone relaxation zt_perp / (a F0) = 4.3e-4 and the spring's zt_par / kt: two
    warnings, exit 0; the scene's own 2e-4 has none."""
    d = SegmentDrag.of(1.0, 0.1, 1 / 150)
    out = check_lines(capsys, helix_with(tmp_path, dt=0.001))
    warnings = [ln.strip() for ln in out.splitlines() if "warning" in ln]
    assert warnings == [f"warning: dt 0.001 is beyond {d.zt_perp / 1500:.4g}: monotone contact relaxation "
                        "(dt a F0 / zt_perp <= 1)",
                        f"warning: dt 0.001 is beyond {d.zt_par / 1000:.4g}: the monotone friction spring "
                        "(dt kt / zt_par <= 1)"]
    assert "warning" not in check_lines(capsys, explicit_file("floc_helix.toml", tmp_path))
