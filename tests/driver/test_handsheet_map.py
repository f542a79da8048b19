"""The handsheet's snapshot maps (render.sheet_map): x-displacements matched by atom id in
the cut cell, the binned profile over the grips' displacement against prescribed fields
(a uniform stretch lies on the affine line, a split sheet steps at the cut), and the
pictures written."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pyfiberlmp.render import (affine_profile, displacement_profile, grip_shift, sheet_map, sheet_reference,
                               x_displacement)
from pyfiberlmp.results import DUMP_COLUMNS, read_dump
from pyfiberlmp.scenes.handsheet_report import snapshot_maps

# the study sheet's cell after the cut: x in [-1, 1], grips 0.4 inside (gauge 1.2), y periodic
HALF, GRIPS, N_SEG, HL = 1.0, (-0.6, 0.6), 5, 0.1


def fibers(n: int, seed: int) -> dict[str, np.ndarray]:
    """``n`` straight fibers of ``N_SEG`` segments lying in the plane, at random in the cell
    (their ends may stick out in x, as the cut leaves them; y wrapped into the cell)."""
    rng = np.random.default_rng(seed)
    theta = rng.uniform(0, np.pi, n)
    p = np.column_stack([np.cos(theta), np.sin(theta), np.zeros(n)])
    centre = np.column_stack([rng.uniform(-HALF, HALF, n), rng.uniform(-HALF, HALF, n), rng.uniform(0.01, 0.1, n)])
    s = (np.arange(N_SEG) - (N_SEG - 1) / 2) * 2 * HL
    x = (centre[:, None, :] + s[None, :, None] * p[:, None, :]).reshape(-1, 3)
    # body z onto p: a quarter turn about e_z x p
    axis = np.column_stack([-p[:, 1], p[:, 0], np.zeros(n)])
    q = Rotation.from_rotvec(np.pi / 2 * axis).as_quat(scalar_first=True)
    return dict(x=x, q=np.repeat(q, N_SEG, axis=0), mol=np.repeat(np.arange(1, n + 1), N_SEG))


def write_frame(path, seg: dict, x: np.ndarray, rng, boundary: str = "mm pp ff") -> None:
    """A dump frame of ``seg`` at positions ``x`` (y wrapped into the cell), rows shuffled
    (read_dump sorts them by id)."""
    x = x.copy()
    x[:, 1] -= 2 * HALF * np.floor((x[:, 1] + HALF) / (2 * HALF))
    n = len(x)
    rows = np.column_stack([np.arange(1, n + 1), seg["mol"], np.ones(n), x, seg["q"], np.full(n, 1 / 150),
                            np.full(n, HL)])[rng.permutation(n)]
    lo, hi = float(x[:, 0].min()) - HL, float(x[:, 0].max()) + HL
    head = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(n), f"ITEM: BOX BOUNDS {boundary}",
            f"{lo!r} {hi!r}", f"{-HALF!r} {HALF!r}", "0.0 0.5", "ITEM: ATOMS " + " ".join(DUMP_COLUMNS)]
    path.write_text("\n".join(head + [" ".join(f"{v:.17g}" for v in r) for r in rows]) + "\n")


@pytest.fixture(scope="module")
def sheet():
    return fibers(60, seed=3)


def pulled(tmp_path, seg: dict, u: np.ndarray, name: str):
    """The reference frame and the frame displaced by ``u`` along x (and by 0.37 L along y,
    which wraps segments through the periodic y faces), read back from dumps."""
    rng = np.random.default_rng(5)
    write_frame(tmp_path / "ref.dump", seg, seg["x"], rng)
    moved = seg["x"] + np.column_stack([u, np.full(len(u), 0.37), np.zeros(len(u))])
    write_frame(tmp_path / f"{name}.dump", seg, moved, rng)
    return read_dump(tmp_path / "ref.dump")[-1], read_dump(tmp_path / f"{name}.dump")[-1]


def test_uniform_stretch_lies_on_the_affine_line(tmp_path, sheet):
    # every point between the grips stretched by 1 + strain about the middle, beyond them carried by the grip
    strain = 0.2
    shift = grip_shift(strain, GRIPS)
    assert shift == pytest.approx(strain * 1.2 / 2, rel=1e-15)    # each plane moves half the gauge's change
    x0 = sheet["x"][:, 0]
    u = np.clip(strain * x0, -shift, shift)
    ref, frame = pulled(tmp_path, sheet, u, "stretch")
    d = x_displacement(frame, ref)
    assert np.abs(d - u).max() < 1e-15
    xs, us = displacement_profile(ref.columns["x"], d, GRIPS, shift)
    assert len(xs) > 20 and np.all(np.diff(xs) > 0)
    assert np.abs(us - np.clip(xs / 0.6, -1, 1)).max() < 1e-12
    assert np.abs(us - affine_profile(xs, GRIPS)).max() < 1e-12


def test_a_split_sheet_steps_at_the_cut(tmp_path, sheet):
    # the left half moved by -d, the right one by +d: no segment between, a jump of 2 d / shift at x = 0
    strain, d = 0.1, 0.025
    shift = grip_shift(strain, GRIPS)
    x0 = sheet["x"][:, 0]
    ref, frame = pulled(tmp_path, sheet, np.where(x0 < 0, -d, d), "split")
    xs, us = displacement_profile(ref.columns["x"], x_displacement(frame, ref), GRIPS, shift)
    left, right = xs < 0, xs > 0
    assert left.sum() >= 8 and right.sum() >= 8 and left.sum() + right.sum() == len(xs)
    assert np.abs(us[left] + d / shift).max() < 1e-12 and np.abs(us[right] - d / shift).max() < 1e-12
    jump = np.diff(us)
    k = int(np.argmax(np.abs(jump)))
    assert xs[k] < 0 < xs[k + 1] and jump[k] == pytest.approx(2 * d / shift, rel=1e-12)
    assert np.abs(np.delete(jump, k)).max() < 1e-12


def test_displacement_needs_the_same_atoms_and_a_cut_cell(tmp_path, sheet):
    rng = np.random.default_rng(1)
    write_frame(tmp_path / "ref.dump", sheet, sheet["x"], rng)
    write_frame(tmp_path / "periodic.dump", sheet, sheet["x"], rng, boundary="pp pp ff")
    fewer = {k: v[:-N_SEG] for k, v in sheet.items()}
    write_frame(tmp_path / "fewer.dump", fewer, fewer["x"], rng)
    ref = read_dump(tmp_path / "ref.dump")[-1]
    assert ref.periodic == (False, True, False)
    with pytest.raises(ValueError, match="x_displacement: x is periodic"):
        x_displacement(read_dump(tmp_path / "periodic.dump")[-1], ref)
    with pytest.raises(ValueError, match="x_displacement: the frame and its reference hold different atoms"):
        x_displacement(read_dump(tmp_path / "fewer.dump")[-1], ref)
    with pytest.raises(ValueError, match="sheet_map: the grips have not moved"):
        sheet_map(ref, ref, tmp_path / "none.png", GRIPS, 0.0)


def test_snapshot_maps_write_the_reference_and_the_maps(tmp_path, sheet):
    strain = 0.1
    u = np.where(sheet["x"][:, 0] < 0, -1, 1) * grip_shift(strain, GRIPS)
    ref, frame = pulled(tmp_path, sheet, u, "split")
    pictures = snapshot_maps("sheet", [(0.0, ref), (strain, frame)], GRIPS, lambda suffix: tmp_path / f"sheet{suffix}")
    assert [p.name for p in pictures] == ["sheet-strain-0.png", "sheet-strain-1.png"]
    assert all(p.stat().st_size > 10_000 for p in pictures)
    assert sheet_reference(ref, tmp_path / "r.png", GRIPS).stat().st_size > 10_000
