"""The results folder: its layout, file names, column lists and readers.

Every scene kind writes one folder (``pyfiberlmp run SCENE --out DIR``):
``scene.toml`` (the scene file as given), ``summary.json`` (the measured outcome),
and for the kinds that run a deck ``NAME.data``, ``NAME.in`` (runs unchanged with
``lmp -in NAME.in`` from inside the folder), ``NAME.log``, the stress series
``NAME.stress``, the trajectory ``NAME.dump``, the final state ``NAME.final.dump``,
checkpoints ``NAME.SCENEID.STEP.restart`` (``SCENEID``: :func:`scene_id` of the scene
that wrote it) and ``system.json`` (what was built).  The names are owned here: the deck
writer (:class:`pyfiberlmp.deck.Program`), the runner, render and analysis all take them
from :class:`RunFiles`.  A folder holds one run: :func:`claim_folder` refuses a folder
with another run's files unless it is cleared or resumed.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .fibers import quat_axes

# rows of ``fix ave/time`` on v_progress c_fstress[*]: step, strain, the particle
# stress (xx yy zz xy xz yz, units eta0 gammadot), eta_sp, N1, N2; the file's second
# header line names them (STRESS_HEADER)
STRESS_COLUMNS = ("step", "strain", "sxx", "syy", "szz", "sxy", "sxz", "syz", "eta_sp", "N1", "N2")
STRESS_HEADER = "# " + " ".join(STRESS_COLUMNS)
# per-segment columns of every dump the driver writes; atom_style bpm/sphere has no
# dump keyword for quat, so the orientations are the Segments properties d_q*
SEGMENT_COLUMNS = ("d_qw", "d_qx", "d_qy", "d_qz", "radius", "d_hl")
DUMP_COLUMNS = ("id", "mol", "type", "x", "y", "z") + SEGMENT_COLUMNS


_SAFE_PATH = re.compile(r"^[A-Za-z0-9_./+-]+$")


def safe_path(path: str | Path) -> str:
    """``path`` as deck text, or ValueError if it holds LAMMPS or shell metacharacters."""
    s = str(path)
    if not _SAFE_PATH.match(s):
        raise ValueError(f"file name {s!r} may only contain letters, digits and _ . / + -")
    return s


_SAFE_NAME = re.compile(r"^[A-Za-z0-9_-]+$")


def safe_name(name: str, where: str) -> str:
    """A bare file stem (letters, digits, _ and -), or ValueError naming ``where``."""
    if not isinstance(name, str) or not _SAFE_NAME.match(name):
        raise ValueError(f"{where}: {name!r} may only contain letters, digits, _ and -")
    return name


def scene_id(scene) -> str:
    """12 hex digits of the SHA-256 of the validated scene (its dataclass ``repr``, floats
    exact): the scene a checkpoint belongs to."""
    return hashlib.sha256(repr(scene).encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Checkpoint:
    """A restart file ``NAME.SCENE.STEP.restart``: written at ``step`` by scene ``scene``
    (:func:`scene_id`; empty for files without one)."""

    step: int
    path: Path
    scene: str


@dataclass(frozen=True)
class RunFiles:
    """The files of run ``name`` of the scene ``scene_id`` (:func:`scene_id`) in folder
    ``out``.  Deck text uses the bare names (``.name``): LAMMPS runs inside the folder."""

    out: Path
    name: str
    scene_id: str = ""

    def path(self, suffix: str) -> Path:
        return Path(self.out) / f"{self.name}{suffix}"

    # the run's own files, NAME + suffix
    data = property(lambda self: self.path(".data"))
    deck = property(lambda self: self.path(".in"))
    resume_deck = property(lambda self: self.path(".resume.in"))
    log = property(lambda self: self.path(".log"))
    stress = property(lambda self: self.path(".stress"))
    dump = property(lambda self: self.path(".dump"))
    final = property(lambda self: self.path(".final.dump"))
    # LAMMPS puts the step at the *
    restart_pattern = property(lambda self: f"{self.name}.{self.scene_id or 'unknown'}.*.restart")
    # the folder's
    summary = property(lambda self: Path(self.out) / "summary.json")
    scene = property(lambda self: Path(self.out) / "scene.toml")
    system = property(lambda self: Path(self.out) / "system.json")
    sweep = property(lambda self: Path(self.out) / "sweep.json")

    def checkpoints(self) -> list[Checkpoint]:
        """Every checkpoint of run ``name`` in the folder, whichever scene wrote it, oldest first."""
        pat = re.compile(re.escape(self.name) + r"\.(?:([0-9a-f]{12}|unknown)\.)?(\d+)\.restart$")
        found = [Checkpoint(int(m.group(2)), p, m.group(1) or "") for p in Path(self.out).glob(f"{self.name}.*restart")
                 if (m := pat.match(p.name))]
        return sorted(found, key=lambda c: (c.step, c.path.name))

    def own_checkpoints(self) -> list[Checkpoint]:
        """This scene's checkpoints, oldest first; ValueError if the folder holds another
        scene's (a resume would continue a different run)."""
        ckpts = self.checkpoints()
        other = [c for c in ckpts if c.scene != self.scene_id]
        if other:
            raise ValueError(f"{self.out}: checkpoint {other[-1].path.name} was written by another scene "
                             f"({other[-1].scene or 'no scene id'}), this scene is {self.scene_id}: "
                             "run without --resume and with --overwrite, or use another --out")
        if not ckpts:
            raise FileNotFoundError(f"{self.out}: no checkpoint {self.name}.{self.scene_id}.STEP.restart to resume")
        return ckpts


def _writable_folder(out: Path) -> None:
    """ValueError naming ``out`` if it cannot be a folder this process writes into (tried:
    permission bits do not tell for root, nor for read-only file systems)."""
    for parent in (out, *out.parents):
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"--out {out}: {parent} is a file, not a folder")
            try:
                os.rmdir(tempfile.mkdtemp(dir=parent))
            except OSError as e:
                raise ValueError(f"--out {out}: cannot write into {parent} ({e.strerror})") from None
            return


def claim_folder(out: str | Path, resume: bool = False, overwrite: bool = False) -> Path:
    """Check that ``out`` can be the folder of one new run (or of a resumed one: its
    checkpoints are checked when resuming); the kind's run makes it.

    A folder that holds files already belongs to another run: it is refused, unless
    ``resume`` (continue the run in it) or ``overwrite`` (clear it first; only a results
    folder, i.e. one with a ``scene.toml``, is ever cleared)."""
    out = Path(safe_path(out))
    _writable_folder(out)
    if resume:
        return out
    held = sorted(p.name for p in out.iterdir()) if out.is_dir() else []
    if held and not overwrite:
        shown = ", ".join(held[:3]) + (" ..." if len(held) > 3 else "")
        raise ValueError(f"--out {out} holds another run's files ({shown}): give --overwrite to clear it, "
                         "--resume to continue it, or another --out")
    if held:
        if not (out / "scene.toml").is_file():
            raise ValueError(f"--overwrite: {out} is not a results folder (no scene.toml), not clearing it")
        _clear(out)
    return out


def _clear(out: Path) -> None:
    for p in out.iterdir():
        shutil.rmtree(p) if p.is_dir() and not p.is_symlink() else p.unlink()


def results_folder(out: str | Path, name: str, scene_text: str = "") -> RunFiles:
    """The files of run ``name`` in results folder ``out`` (checked like every name that
    reaches a deck), made, with the scene file's text in it."""
    files = RunFiles(Path(safe_path(out)), name)
    files.out.mkdir(parents=True, exist_ok=True)
    if scene_text:
        files.scene.write_text(scene_text)
    return files


# what a sweep's folder and each of its runs' folders were written by: {"scene": name,
# "scene_id": scene_id(scene)}, checked by --resume
SCENE_RECORD = "scene_id.json"


def record_scene(out: Path, name: str, ident: str) -> None:
    """Record in folder ``out`` (made) that scene ``name`` with :func:`scene_id` ``ident`` writes it."""
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / SCENE_RECORD, dict(scene=name, scene_id=ident))


def check_scene(out: Path, name: str, ident: str) -> None:
    """ValueError unless folder ``out`` was recorded (:func:`record_scene`) for scene ``ident``."""
    try:
        held = json.loads((out / SCENE_RECORD).read_text())
    except (OSError, ValueError):
        held = None
    if not isinstance(held, dict) or "scene_id" not in held:
        raise ValueError(f"--resume: {out} holds no sweep run to resume (no {SCENE_RECORD}): "
                         "run the sweep without --resume (with --overwrite if the folder holds files)")
    if held["scene_id"] != ident:
        raise ValueError(f"--resume: {out} was written by scene {held.get('scene')!r} {held['scene_id']}, "
                         f"not by this scene {name!r} {ident} (another scene or other parameters): "
                         "resume it with its own scene file, or give --overwrite or another --out")


def sweep_folder(out: str | Path, name: str, ident: str, scene_text: str = "", resume: bool = False) -> RunFiles:
    """The folder of a sweep of scene ``name`` (:func:`scene_id` ``ident``): as
    :func:`results_folder`, recorded as that scene's; resuming, first checked to be its."""
    if resume:
        check_scene(Path(safe_path(out)), name, ident)
    files = results_folder(out, name, scene_text)
    if not resume:
        record_scene(files.out, name, ident)
    return files


def sweep_run(out: Path, name: str, ident: str, resume: bool, checkpoints: bool = False) -> tuple[dict | None, bool]:
    """Open folder ``out`` of one run of a sweep (scene ``name``, :func:`scene_id` ``ident``):
    (the summary of a finished run to keep, or None; whether to continue the run from its
    checkpoints).  Resuming, a finished run (its ``summary.json``) is kept; a run that was
    cut off continues from its checkpoints if it writes them (``checkpoints``: ``NAME.
    SCENEID.STEP.restart``) and has any, else it runs again from its start in the folder
    cleared (said on stderr); a folder of another scene is refused.  A run that starts is
    recorded as the scene's first."""
    out = Path(out)
    if resume and out.is_dir() and any(out.iterdir()):
        check_scene(out, name, ident)
        files = RunFiles(out, name, ident)
        if files.summary.is_file():
            print(f"pyfiberlmp sweep: {out}: finished, kept", file=sys.stderr, flush=True)
            return json.loads(files.summary.read_text()), False
        if checkpoints and files.checkpoints():
            print(f"pyfiberlmp sweep: {out}: cut off, continuing from its latest checkpoint", file=sys.stderr,
                  flush=True)
            return None, True
        why = "before its first checkpoint" if checkpoints else "(its runs write no checkpoints)"
        print(f"pyfiberlmp sweep: {out}: cut off or failed {why}, running it again from its start",
              file=sys.stderr, flush=True)
        _clear(out)
    record_scene(out, name, ident)
    return None, False


def write_json(path: Path, value: dict) -> dict:
    """``value`` as indented JSON (numpy scalars as floats); returns it."""
    Path(path).write_text(json.dumps(value, indent=2, default=float) + "\n")
    return value


def read_stress(path: str | Path, columns: tuple[str, ...] = STRESS_COLUMNS) -> dict[str, np.ndarray]:
    """The stress series, one row per output step (the first, as :func:`tidy_stress` keeps)."""
    rows: dict[int, list[float]] = {}
    for ln in Path(path).read_text().splitlines():
        if ln.strip() and not ln.startswith("#"):
            v = [float(x) for x in ln.split()]
            rows.setdefault(int(v[0]), v)
    data = np.array([rows[k] for k in sorted(rows)]).reshape(-1, len(columns))
    return {c: data[:, k] for k, c in enumerate(columns)}


def read_bonds(path: str | Path) -> np.ndarray:
    """The ``Bonds`` section of a data file as rows (type, atom1, atom2), sorted by atom1."""
    rows, inside = [], False
    for ln in Path(path).read_text().splitlines():
        words = ln.split("#")[0].split()
        if not words:
            continue
        if words[0].isalpha() or words[0][0].isupper():
            inside = words[0] == "Bonds"
        elif inside:
            rows.append([int(w) for w in words[1:4]])
    out = np.array(rows, dtype=int).reshape(-1, 3)
    return out[np.argsort(out[:, 1], kind="stable")]


def read_deck_command(path: str | Path, command: str) -> list[list[str]]:
    """The arguments of every ``command`` line of a deck (e.g. ``bond_coeff``), in order."""
    return [ln.split()[1:] for ln in Path(path).read_text().splitlines() if ln.split()[:1] == [command]]


@dataclass(frozen=True)
class Frame:
    """One dump frame, rows sorted by atom id."""

    step: int
    box: np.ndarray          # edge matrix, columns a, b, c
    origin: np.ndarray
    columns: dict[str, np.ndarray]
    periodic: tuple[bool, bool, bool]    # the dump's boundary flags ("pp": periodic) along x, y, z

    @property
    def axes(self) -> np.ndarray:
        c = self.columns
        return quat_axes(np.column_stack([c["d_qw"], c["d_qx"], c["d_qy"], c["d_qz"]]))


def read_dump(path: str | Path) -> list[Frame]:
    """Frames of a LAMMPS ``dump custom`` text file (orthogonal or triclinic box)."""
    lines = Path(path).read_text().splitlines()
    frames, i = [], 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        step = int(lines[i + 1])
        n = int(lines[i + 3])
        head = lines[i + 4].split()
        b = np.array([[float(v) for v in lines[i + 5 + k].split()] for k in range(3)])
        tilt = b[:, 2] if "xy" in head else np.zeros(3)
        xy, xz, yz = tilt
        # triclinic dumps give the bounding box: recover lo/hi of the cell
        xlo = b[0, 0] - min(0.0, xy, xz, xy + xz)
        xhi = b[0, 1] - max(0.0, xy, xz, xy + xz)
        ylo, yhi = b[1, 0] - min(0.0, yz), b[1, 1] - max(0.0, yz)
        zlo, zhi = b[2, 0], b[2, 1]
        names = lines[i + 8].split()[2:]
        data = np.array([[float(v) for v in lines[i + 9 + k].split()] for k in range(n)]).reshape(n, len(names))
        order = np.argsort(data[:, names.index("id")])
        cols = {nm: data[order, k] for k, nm in enumerate(names)}
        h = np.array([[xhi - xlo, xy, xz], [0.0, yhi - ylo, yz], [0.0, 0.0, zhi - zlo]])
        frames.append(Frame(step, h, np.array([xlo, ylo, zlo]), cols, tuple(f == "pp" for f in head[-3:])))
        i += 9 + n
    return frames


def tidy_stress(files: RunFiles, last_step: float = float("inf")) -> None:
    """The stress file as one uninterrupted run writes it: its first header, then each
    step's first row, up to ``last_step``.  A resumed ``fix ave/time`` appends a second
    header and the checkpoint step again (evaluated at the setup of the resumed run):
    both go."""
    if not files.stress.exists():
        return
    keep, seen = [], set()
    for ln in files.stress.read_text().splitlines(keepends=True):
        if ln.startswith("#"):
            if not seen:
                keep.append(ln)
            continue
        step = int(float(ln.split()[0]))
        if step <= last_step and step not in seen:
            seen.add(step)
            keep.append(ln)
    files.stress.write_text("".join(keep))


def truncate_after(files: RunFiles, step: int) -> None:
    """Drop output written after checkpoint ``step`` by an interrupted run (the rows and
    frame of ``step`` itself stay: the resumed run does not write them again)."""
    tidy_stress(files, step)
    if files.dump.exists():
        text = files.dump.read_text()
        cut = [m.start() for m in re.finditer(r"^ITEM: TIMESTEP\n(\d+)$", text, re.M) if int(m.group(1)) > step]
        if cut:
            files.dump.write_text(text[:cut[0]])
