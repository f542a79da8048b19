"""Shared test helpers on top of pyfiberlmp.system and pyfiberlmp.model."""
from __future__ import annotations

import subprocess
import sys

from pathlib import Path

import numpy as np

from pyfiberlmp.datafile import Box
from pyfiberlmp.deck import Dynamics
from pyfiberlmp.fibers import Fiber, JointType
from pyfiberlmp.model import SegmentDrag, spheroid_functions  # noqa: F401  (re-exported for the tests)
from pyfiberlmp.fibers import quat_axes as axes  # noqa: F401  (segment axes of quaternions)
from pyfiberlmp.system import FiberSystem, local_by_id

PI = np.pi


def segment_drag(eta: float, a: float, b: float) -> dict[str, float]:
    """Segment resistances and resistance functions as one dict."""
    d = SegmentDrag.of(eta, a, b)
    return {"zt_par": d.zt_par, "zt_perp": d.zt_perp, "zr_par": d.zr_par, "zr_perp": d.zr_perp,
            "B_s": d.B_s, **spheroid_functions(a, b)}


def make_lammps(tmp_path: Path, fibers: list[Fiber], joint_types: list[JointType], dynamics: Dynamics,
                box: Box, extra: list[str] = (), forces: list[str] = ()):
    """The LAMMPS instance of a FiberSystem (thermo energies are totals)."""
    return FiberSystem(tmp_path, fibers, joint_types, dynamics, box, list(extra), forces=list(forces)).lmp


def state(lmp) -> tuple[np.ndarray, np.ndarray]:
    """Positions and quaternions ordered by atom ID (serial runs)."""
    return local_by_id(lmp, "x"), local_by_id(lmp, "quat")


def run_under_mpirun(script: Path, ranks: int, *args: str, timeout: float = 300.0) -> None:
    """``script`` run by this Python under the venv's ``mpirun -np ranks`` (raises if it fails)."""
    mpirun = Path(sys.executable).parent / "mpirun"
    subprocess.run([str(mpirun), "-np", str(ranks), sys.executable, str(script), *args], check=True, timeout=timeout,
                   capture_output=True)
