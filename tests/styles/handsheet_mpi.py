"""A short handsheet run, pressing then pulling, saved for comparison between
1 and 2 MPI ranks (test_handsheet_mpi.py).  Usage: handsheet_mpi.py OUTDIR [implicit]
(implicit: the walls' contacts in the fibers' step, fix fiber/wall 'implicit yes', and the
grips' points pinned there, fix fiber/grip 'implicit yes')"""
import sys
from pathlib import Path

import numpy as np
from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from handsheet_lab import LAW, LAW_TEXT, bounded_lammps, layered_fibers  # noqa: E402
from pyfiberlmp.datafile import Box  # noqa: E402
from pyfiberlmp.deck import Contacts, Dynamics  # noqa: E402
from pyfiberlmp.fibers import JointType  # noqa: E402
from pyfiberlmp.handsheet import cut_cell  # noqa: E402

FRICTION = "friction 0.5 0.3 50.0"


def local_ids(lmp) -> list[int]:
    return np.asarray(lmp.numpy.extract_atom("id"))[:lmp.extract_global("nlocal")].tolist()


def main(out: Path, implicit: bool) -> None:
    comm = MPI.COMM_WORLD
    fibers = layered_fibers(6, 4, 0.5, 0.05, 6.0, 0.15, 0.2, seed=7, tilt=0.02)
    walls = " implicit yes" if implicit else ""
    forces = [f"fix screen all fiber/wall zlo 0.0 {LAW_TEXT} {FRICTION}{walls}",
              f"fix piston all fiber/wall zhi 1.45 {LAW_TEXT} piston 2.0 20.0{walls}"]
    # a flow along x carries the fibers across the ranks (and the sticking or
    # sliding friction springs of the screen with them)
    lmp = bounded_lammps(out / f"run{comm.size}{'-implicit' if implicit else ''}", fibers, [JointType(1.0, 0.67)],
                         Dynamics(eta=1.0, dt=0.01, ghost_cutoff=5.0, flow=(0.3, 0.0, 0.0)),
                         Box((-3, -3, -0.5), (3, 3, 6.0)), forces,
                         contacts=Contacts(*LAW, mu_s=0.5, mu_k=0.3, kt=50.0), comm=comm,
                         processors="* 1 1")    # ranks split the sheet in x
    lmp.command("run 0")
    first = set(local_ids(lmp))
    lmp.command("run 1500")
    moved = comm.allreduce(len(first ^ set(local_ids(lmp))))
    zp = lmp.extract_fix("piston", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, 0)
    # elongation: the piston held where it came to, the cell cut across x (by LAMMPS
    # commands, the fibers split between the ranks), grips at x = +-2.2 (further apart than a fiber is long)
    lmp.commands_list(["unfix dyn", "unfix piston",
                       f"fix piston all fiber/wall zhi {zp!r} {LAW_TEXT} {FRICTION}{walls}",
                       "fix dyn all fiber/stokes 1.0", "run 0 post no"])
    cut = cut_cell(lmp, 6.0, (-2.2, 2.2), comm)
    lmp.commands_list(["unfix dyn", f"fix grip all fiber/grip x -2.2 2.2 0.02{walls}", "fix dyn all fiber/stokes 1.0",
                       "run 500"])
    owned = comm.allgather(lmp.extract_global("nlocal"))
    x = np.array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
    q = np.array(lmp.gather_atoms("quat", 1, 4)).reshape(-1, 4)
    tension = lmp.extract_fix("grip", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, 0)
    if comm.rank == 0:
        np.savez(out / f"state-{comm.size}{'-implicit' if implicit else ''}.npz", x=x, q=q, zp=zp, tension=tension, owned=owned, moved=moved,
                 cut=cut)
    lmp.close()


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2:] == ["implicit"])
