"""The analysis on real runs: its contacts equal the plugin's (compute
fiber/contacts/atom) segment by segment on the frames of a sheared suspension,
and ``pyfiberlmp analyze`` on a short demo-sized run writes the report with
pictures that show something (plots drawn, fibers visible in the snapshots)."""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from matplotlib.image import imread

from pyfiberlmp.analysis import Contacts, load_universe
from pyfiberlmp.cli import main
from pyfiberlmp.datafile import Box
from pyfiberlmp.deck import Contacts as ContactLaw
from pyfiberlmp.deck import Dynamics, ghost_cutoff
from pyfiberlmp.fibers import JointType, from_rest_shape
from pyfiberlmp.placement import place
from pyfiberlmp.report import analyze_run, analyze_sweep
from pyfiberlmp.system import FiberSystem

from analysis_lab import COLUMNS

ATOM, VECTOR = 1, 1    # LAMMPS style / type codes of a per-atom vector compute


def test_contacts_equal_the_plugins_count(tmp_path):
    """40 arcs placed at random with no minimum gap (some start within h_cut) in
    shear with frictionless contacts: after 0, 150, 300 and 450 steps the state is
    evaluated (run 0), dumped, and compute fiber/contacts/atom read; the analysis of
    the dump gives the same count for every segment."""
    rng = np.random.default_rng(12)
    b, h_cut = 1 / 60, 0.03
    fibers = place([from_rest_shape(5, 0.1, b, theta_eq=0.3)] * 40, Box.cube(1.6, triclinic=True), rng).fibers
    law = ContactLaw(F0=10.0, a=300.0, h_cut=h_cut)
    dyn = Dynamics(1.0, 0.002, ghost_cutoff(1.0, 0.05), shear_rate=1.0, skin=0.05)
    fs = FiberSystem(tmp_path, fibers, [JointType(0.05, 0.033, 0.3)], dyn, Box.cube(1.6, triclinic=True),
                     extra=["compute nc all fiber/contacts/atom"], contacts=law)
    path = tmp_path / "run.dump"
    counts = []
    try:
        for k in range(4):
            if k:
                fs.run(150)
            fs.evaluate()
            nc = np.asarray(fs.lmp.numpy.extract_compute("nc", ATOM, VECTOR))[:fs.lmp.extract_global("nlocal")]
            ids = np.asarray(fs.lmp.numpy.extract_atom("id"))[:len(nc)]
            counts.append(nc[np.argsort(ids)].astype(int))
            fs.lmp.command(f"write_dump all custom {path} {COLUMNS} modify sort id format float %.17g"
                           + (" append yes" if k else ""))
        tilt = fs.lmp.extract_box()[2]
    finally:
        fs.close()
    assert tilt != 0.0    # sheared: the frames are in tilted cells
    res = Contacts(load_universe(path).atoms, h_cut).run().results
    assert np.array(counts).sum() >= 8    # enough contacts to compare
    assert res.segment_contacts.tolist() == [c.tolist() for c in counts]


def coloured_fraction(png) -> float:
    """Share of pixels that are coloured (not white, black or grey): drawn fibers and curves."""
    rgb = imread(png)[..., :3]
    return float(np.mean(rgb.max(axis=2) - rgb.min(axis=2) > 0.2))


@pytest.mark.slow    # the analyses and six pictures (the run is shared: tests/driver/conftest.py)
def test_analyze_a_short_demo_run_and_a_sweep(tmp_path, short_demo):
    """The demo scene to strain 1 with a dump every 0.1: the report lists the steady
    stresses, contacts and the flocculation verdict; every picture it links exists and
    shows curves or fibers (coloured pixels), the snapshots many of them.  A sweep
    folder made of copies of the run reports the run's values per point."""
    out = tmp_path / "demo"
    shutil.copytree(short_demo, out)
    assert main(["analyze", str(out)]) == 0
    report = (out / "report.md").read_text()
    for row in ("eta_sp (block-average standard error)", "contacts per fiber", "bending deviation",
                "verdict (95% interval of mean H vs threshold)", "kink index", "run wall time"):
        assert row in report
    pictures = [ln[ln.index("(") + 1:-1] for ln in report.splitlines() if ln.startswith("![")]
    assert len(pictures) == 6
    for name in pictures:
        share = coloured_fraction(out / name)
        assert share > (0.02 if "-report-start" in name or "-report-end" in name else 0.002), (name, share)
    # a sweep folder of two points, each with two replicates copied from this run:
    # every interval is centred on the run's own value with half-width 0
    sweep = tmp_path / "sweep"
    points = []
    for i, nl3 in enumerate((8.0, 16.0)):
        folders = [f"sw-p{i}-r{r}" for r in range(2)]
        for f in folders:
            shutil.copytree(out, sweep / f)
        points.append(dict(parameters={"suspension.nL3": nl3}, folders=folders))
    (sweep / "sweep.json").write_text(json.dumps(dict(scene="sw", points=points)))
    analyze_sweep(sweep, step=5, n_random=4, run_pictures=False)
    table = (sweep / "report.md").read_text()
    eta = analyze_run(sweep / "sw-p0-r0", step=5, n_random=4, pictures=False).values["eta_sp"][0]
    assert table.count(f"| {eta:.4g} +/- 0 (n=2) |") == 2
    plot = sweep / "report-eta_sp-vs-nL3.png"
    assert f"({plot.name})" in table and coloured_fraction(plot) > 0.002
