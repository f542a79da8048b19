"""Run a sheared multi-fiber system, its ranks rebalanced, and save the final state (used by
test_mpi.py under 1 and 2 MPI ranks).  Usage: mpi_trajectory.py OUTDIR NSTEPS"""
import sys
from pathlib import Path

import numpy as np
from mpi4py import MPI

import pyfiberlmp
from pyfiberlmp.datafile import Box, write_data
from pyfiberlmp.deck import Deck, Dynamics
from pyfiberlmp.fibers import JointType, from_rest_shape


def main(out: Path, nsteps: int) -> None:
    comm = MPI.COMM_WORLD
    side, l, b = 12.0, 0.5, 0.05
    rng = np.random.default_rng(42)
    fibers = []
    # fibers straddling the x = 0 rank boundary and the periodic (sheared) boundaries, 8 long
    # against a ghost cutoff of 1.25 (the joints' partners): gathered on their solving ranks
    for centre in ([0.0, 0.0, 0.0], [5.8, 1.0, -2.0], [-1.0, 5.9, 3.0], [3.0, -3.0, 5.9], [-5.9, -5.5, -5.0]):
        f = from_rest_shape(8, l, b, theta_eq=0.15, phi_eq=0.1)
        from scipy.spatial.transform import Rotation
        fibers.append(f.transformed(Rotation.random(random_state=rng), np.array(centre)))
    data = out / "mpi.data"
    if comm.rank == 0:
        write_data(data, fibers, Box.cube(side, triclinic=True))
    comm.Barrier()
    jt = JointType(kb=0.5, kt=0.33, theta_eq=0.1, phi_eq=0.05)
    # rebalanced every 50 steps: on 2 ranks the sub-boxes' boundary moves with the fibers
    deck = Deck(str(data), [jt], Dynamics(eta=1.0, dt=0.01, shear_rate=1.0, balance_every=50))
    lmp = pyfiberlmp.lammps_instance(comm=comm)
    for c in deck.setup_commands():
        lmp.command(c)
    lmp.command(f"run {nsteps}")
    x = np.array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
    q = np.array(lmp.gather_atoms("quat", 1, 4)).reshape(-1, 4)
    tilt = lmp.extract_box()[2]
    # where rank 0's sub-box ends in each dimension, in box fractions (1 on one rank)
    cut = np.array(lmp.extract_global("subhi_lambda")[:3])
    flips = int(round(abs(nsteps * 0.01 * side - tilt) / side))
    if comm.rank == 0:
        np.savez(out / f"state-{comm.size}.npz", x=x, q=q, flips=flips, box=side, cut=cut)
    lmp.close()


if __name__ == "__main__":
    main(Path(sys.argv[1]), int(sys.argv[2]))
