"""Outputs that need no guessing (read without knowing the deck that wrote them): the
stress file names its columns, and the thermo output prints sums as they are
(thermo_modify norm no), so the log and the stress file agree."""
from pathlib import Path

import numpy as np

from pyfiberlmp.results import STRESS_COLUMNS, read_stress
from pyfiberlmp.runner import run_lmp
from pyfiberlmp.scenes import load_scene
from pyfiberlmp.scenes.shear import write_folder

INPUTS = Path(__file__).resolve().parents[2] / "inputs"


def test_stress_header_names_columns_and_thermo_is_not_normalised(tmp_path):
    scene = load_scene(INPUTS / "floc_straight.toml",
                       {"suspension": {"nL3": 1.0}, "run": {"strain": 0.04, "output_every": 0.02,
                                                            "dump_every": 0.0, "checkpoint_every": 0.0}})
    build = scene.build()
    files = write_folder(build, tmp_path / "o")
    assert "thermo_modify norm no" in files.deck.read_text()
    run_lmp(files, build.program, quiet=True)
    header = [ln for ln in files.stress.read_text().splitlines() if ln.startswith("#")]
    assert header[-1].split()[1:] == list(STRESS_COLUMNS)
    table = np.genfromtxt(files.stress, names=header[-1].split()[1:])
    assert table.dtype.names == STRESS_COLUMNS and len(table) == 3
    # thermo prints step, strain, eta_sp, N1, N2 every output (and again at the setup of
    # the next run, not in the file): the same numbers as the file
    rows = [ln.split() for ln in files.log.read_text().splitlines()]
    first = {}
    for r in rows:
        if len(r) == 5 and r[0].isdigit():
            first.setdefault(int(r[0]), [float(v) for v in r])
    thermo = np.array(list(first.values()))
    s = read_stress(files.stress)
    np.testing.assert_allclose(thermo[:, 2:], np.column_stack([s["eta_sp"], s["N1"], s["N2"]]), rtol=1e-5)
    assert abs(s["eta_sp"]).max() > 0
