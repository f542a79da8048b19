"""Suite-wide settings: the shared helpers at tests/ root are importable from every subfolder
(``import fiberlab``, ``import mpi_trajectory``), and the markers ``slow`` and ``mpi`` are registered.

Layout: ``kernels/`` LAMMPS-free kernels through the C API, ``styles/`` plugin styles in LAMMPS,
``validation/`` physics against analytic values, ``driver/`` the Python driver.
Deselect with ``-m "not slow"`` or ``-m "not mpi"``.

The suite runs on two pytest-xdist workers (pyproject.toml); ``-n 0`` runs it in one process.
"""
import fcntl
import os
import sys
from pathlib import Path

import pytest

# each xdist worker has a core of its own: one BLAS thread each (set before numpy loads)
if "PYTEST_XDIST_WORKER" in os.environ:
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

HERE = str(Path(__file__).resolve().parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: takes more than a few seconds (long runs, sweeps)")
    config.addinivalue_line("markers", "mpi: starts mpirun with more than one rank")


@pytest.fixture(autouse=True)
def _one_mpirun_at_a_time(request, tmp_path_factory):
    """Tests marked ``mpi`` take turns across xdist workers: two 2-rank jobs on two cores
    spin-wait against each other (measured: a 2 s test took 13-15 s)."""
    if "PYTEST_XDIST_WORKER" not in os.environ or request.node.get_closest_marker("mpi") is None:
        yield
        return
    # the workers' temporary folders share this parent
    with open(tmp_path_factory.getbasetemp().parent / "mpirun.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield
