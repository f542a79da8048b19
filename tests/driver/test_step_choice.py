"""The contact scheme of a scene file (``[contacts] scheme``, ``tol``) and the step the
driver takes when ``[run] dt`` is left out (docs/driver.md, "Step choice"): implicit
contacts take the accuracy step ``dt = 1 / (a gammadot l_seg)`` (the flow moves a
segment's ends apart by one decay length 1/a of the repulsion per step), explicit
contacts half their smallest stable or monotone step, both rounded down to whole steps
per ``output_every``."""
import math
from pathlib import Path

import pytest

from pyfiberlmp.cli import main
from pyfiberlmp.deck import Contacts, Deck, Dynamics
from pyfiberlmp.model import SegmentDrag
from pyfiberlmp.scenes import load_scene

from explicit_floc import EXPLICIT, explicit_text

INPUTS = Path(__file__).resolve().parents[2] / "inputs"
HELIX = INPUTS / "floc_helix.toml"      # n_seg 5, r_p 75, F0 1, a 1500, kt 1000, mu_s 20
# a small box of the same scene, so that building it (placing fibers) is quick
SMALL = {"suspension": {"nL3": 2.0, "box": [1.25, 1.25, 1.25]},
         "run": {"strain": 2.0, "dump_every": 0.0, "checkpoint_every": 0.0}}


def scene(contacts=None, run=None, base=HELIX):
    """floc_helix with ``contacts`` and ``run`` overrides, on the explicit path unless
    ``contacts`` asks for another scheme."""
    return load_scene(base, {"run": dict(run or {}), "contacts": {**EXPLICIT, **(contacts or {})}})


def fix_line(deck_text: str) -> str:
    (line,) = [ln for ln in deck_text.splitlines() if ln.startswith("fix dyn ")]
    return line


@pytest.mark.parametrize("contacts,field,why", [
    ({"scheme": "semi"}, "contacts.scheme", "must be 'explicit' or 'implicit', got 'semi'"),
    ({"scheme": 1}, "contacts.scheme", "expected a string"),
    ({"tol": 1e-8}, "contacts.tol", "scheme = 'implicit'"),
    ({"scheme": "implicit", "tol": 1.5}, "contacts.tol", "must be in (0, 1)"),
    ({"scheme": "implicit", "tol": 0.0}, "contacts.tol", "must be in (0, 1)"),
])
def test_bad_scheme_or_tol_is_one_line_naming_the_field(tmp_path, capsys, contacts, field, why):
    text = explicit_text(HELIX.name)
    lines = "".join(f"{k} = {v!r}\n".replace("'", '"') for k, v in contacts.items())
    path = tmp_path / "s.toml"
    path.write_text(text.replace("[contacts]\n", "[contacts]\n" + lines))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip().replace('"', "'")
    assert len(err.splitlines()) == 1 and f"error: {field}:" in err and why in err


def test_deck_writes_implicit_contacts_first_order():
    """One writer of fix fiber/stokes: implicit contacts add ``contacts implicit`` (and
    ``tol``) and force ``order 1`` over the default order 2; explicit writes neither."""
    law = dict(F0=1.0, a=1500.0, h_cut=0.0067, mu_s=20.0, mu_k=20.0, kt=1000.0)
    dyn = Dynamics(1.0, 1e-3, 1.2, shear_rate=1.0)
    explicit = fix_line("\n".join(Deck("f.data", [], dyn, contacts=Contacts(**law)).setup_commands()))
    assert "contacts" not in explicit and "order" not in explicit
    implicit = fix_line("\n".join(Deck("f.data", [], dyn, contacts=Contacts(**law, scheme="implicit"))
                                  .setup_commands()))
    assert implicit.split()[5:] == ["order", "1", "contacts", "implicit"]
    tol = fix_line("\n".join(Deck("f.data", [], dyn, contacts=Contacts(**law, scheme="implicit", tol=1e-8))
                             .setup_commands()))
    assert tol.endswith(" order 1 contacts implicit tol 1e-08")


def test_shear_scene_deck_asks_for_implicit_contacts_at_the_chosen_step():
    """From the scene file to the deck: ``scheme = "implicit"`` without ``run.dt``
    writes ``contacts implicit``, ``order 1`` and the accuracy step as ``timestep``."""
    s = load_scene(HELIX, {**SMALL, "contacts": {"scheme": "implicit", "tol": None}, "run": {**SMALL["run"], "dt": None}})
    text = s.build().program.text()
    assert fix_line(text).endswith(" order 1 contacts implicit")
    assert f"timestep {1 / 300!r}" in text.splitlines()


@pytest.mark.parametrize("a,n_seg,output_every", [(1500.0, 5, 1.0), (1234.0, 5, 1.0), (800.0, 4, 0.5)])
def test_implicit_default_step_is_the_accuracy_step(a, n_seg, output_every):
    """dt = 1 / (a gammadot l_seg) in strain (gammadot = 1, l_seg = L / n_seg), rounded
    down to n = ceil(output_every / dt) steps per output: floc_helix (a = 1500/L,
    l_seg = L/5) takes 1/300 = 3.3e-3."""
    s = load_scene(HELIX, {"fibers": {"n_seg": n_seg}, "contacts": {"scheme": "implicit", "a": a},
                           "run": {"dt": None, "output_every": output_every, "strain": 10.0,
                                   "dump_every": 0.0, "checkpoint_every": 0.0}})
    dt_acc = 1 / (a * 1.0 * (1 / n_seg))
    n = math.ceil(output_every / dt_acc - 1e-9)
    assert s.dt == pytest.approx(output_every / n, rel=1e-14) and s.dt <= dt_acc
    assert s.stepped_run.program_counts()["chunk_steps"] == n
    if (a, n_seg) == (1500.0, 5):
        assert s.dt == pytest.approx(1 / 300, rel=1e-14)


def test_explicit_default_step_is_half_the_smallest_explicit_limit():
    """Explicit: half the smallest of the stable steps (2 b zt_perp / F0, 10 zt_par / kt)
    and the monotone ones (zt_perp / (a F0), zt_par / kt), at most the accuracy step; for
    floc_helix the monotone relaxation binds (0.5 x 4.29e-4, near its own 2e-4)."""
    s = scene(run={"dt": None})
    b, l = 1 / 150, 0.1
    d = SegmentDrag.of(1.0, l, b)
    F0, a, kt = 1.0, 1500.0, 1000.0
    limits = [2 * b * d.zt_perp / F0, 10 * d.zt_par / kt, d.zt_perp / (a * F0), d.zt_par / kt]
    target = min(0.5 * min(limits), 1 / (a * 0.2))
    assert s.dt == pytest.approx(1.0 / math.ceil(1.0 / target), rel=1e-14)
    assert 2e-4 < s.dt < 2.2e-4


def test_no_contacts_keeps_the_flow_step():
    """Without contacts nothing in the contact law sets the step: 1e-3, the default before."""
    s = load_scene(HELIX, {"contacts": None, "run": {"dt": None}})
    assert s.dt == 1e-3


def test_a_given_step_is_kept():
    assert scene({"scheme": "implicit"}, {"dt": 0.0025}).dt == 0.0025
    assert scene(run={"dt": 2e-4}).dt == 2e-4


def test_rheology_points_take_the_scheme_and_their_own_step():
    """A rheology sweep of contacts.a: every point implicit, each at its own accuracy step."""
    s = load_scene(INPUTS / "rheology.toml", {"contacts": {"scheme": "implicit"},
                                               "run": {"dt": None, "checkpoint_every": 0.0},
                                               "sweep": {"parameters": {"contacts.a": [1000.0, 1500.0],
                                                                        "suspension.nL3": None,
                                                                        "fibers.stiffness": None,
                                                                        "fibers.theta_eq": None}}})
    points = s.points()
    assert [p[0].contacts.scheme for p in points] == ["implicit", "implicit"]
    assert [p[0].dt for p in points] == pytest.approx([1 / 200, 1 / 300], rel=1e-14)


def test_handsheet_shares_the_contact_table_and_keeps_the_wall_limit(tmp_path):
    """The handsheet's [contacts] is the same table: implicit reaches its deck through the
    one writer; screen and piston (fix fiber/wall) still push explicitly with the law, so
    a formation.dt beyond the explicit repulsion limit stays refused."""
    from pyfiberlmp import handsheet
    from pyfiberlmp.results import RunFiles

    s = load_scene(INPUTS / "handsheet.toml", {"contacts": {"scheme": "implicit"}})
    deck = handsheet.build(s, RunFiles(tmp_path, "h"))
    assert fix_line("\n".join(deck.setup_commands())).endswith(" order 1 contacts implicit")
    with pytest.raises(ValueError, match="formation.dt: .*contact repulsion"):
        load_scene(INPUTS / "handsheet.toml", {"contacts": {"scheme": "implicit"}, "formation": {"dt": 0.05}})
