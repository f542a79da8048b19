"""Split runs of a dense sheared system with frictional contacts (used by
tests/styles/test_split_runs_style.py under 1 and 2 MPI ranks).  One run of 2N
steps, N + N, N + N 'pre no', and N + write_restart / read_restart + N; saves
positions, quaternions and the fiber stress of each.  Usage:
split_trajectory.py OUTDIR NSTEPS SCHEME (N = NSTEPS / 2; SCHEME: the contacts'
explicit or implicit)"""
import sys
from pathlib import Path

import numpy as np
from mpi4py import MPI
from scipy.spatial.transform import Rotation

import pyfiberlmp
from pyfiberlmp.datafile import Box, write_data
from pyfiberlmp.deck import Contacts, Deck, Dynamics
from pyfiberlmp.fibers import JointType, from_rest_shape

SIDE, L, B = 4.0, 0.25, 0.05


def fibers():
    """30 curved fibers of length 3 (box 4), no two closer than 2.4 b, some across
    every periodic boundary; the flow brings them into contact."""
    rng = np.random.default_rng(11)
    out, points = [], []
    while len(out) < 30:
        f = from_rest_shape(6, L, B, theta_eq=0.15, phi_eq=0.1)
        f = f.transformed(Rotation.random(random_state=rng), rng.uniform(-SIDE / 2, SIDE / 2, 3))
        axes = Rotation.from_quat(f.quats, scalar_first=True).apply([0.0, 0.0, 1.0])
        p = (f.centres[:, None, :] + np.linspace(-L, L, 7)[None, :, None] * axes[:, None, :]).reshape(-1, 3)
        if all(np.linalg.norm(((p[:, None] - q[None] + SIDE / 2) % SIDE) - SIDE / 2, axis=2).min() > 2.4 * B
               for q in points):
            out.append(f)
            points.append(p)
    return out


def commands(data: str, scheme: str = "explicit") -> list[str]:
    deck = Deck(data, [JointType(0.5, 0.33, 0.15, 0.1)],
                Dynamics(eta=1.0, dt=0.002, ghost_cutoff=3.5, shear_rate=1.0),
                contacts=Contacts(F0=50.0, a=100.0, h_cut=0.1, mu_s=0.5, mu_k=0.3, kt=50.0, scheme=scheme,
                                  tol=1e-10 if scheme == "implicit" else None))
    return deck.setup_commands() + ["compute fs all fiber/stress", "thermo_style custom step c_fs[*]",
                                    "thermo 1000000"]


def state(lmp) -> dict:
    x = np.array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
    image = np.array(lmp.gather_atoms("image", 0, 1))
    lo, hi, xy, yz, xz, *_ = lmp.extract_box()
    ix, iy, iz = (image & 1023) - 512, (image >> 10 & 1023) - 512, (image >> 20) - 512
    size = np.array(hi) - np.array(lo)
    x = x + np.column_stack([ix * size[0] + iy * xy + iz * xz, iy * size[1] + iz * yz, iz * size[2]])
    q = np.array(lmp.gather_atoms("quat", 1, 4)).reshape(-1, 4)
    return {"x": x, "q": q, # the stress of the last step (thermo output at the end of each run)
            "stress": np.array([lmp.extract_compute("fs", 0, 1)[k] for k in range(9)]),
            "tilt": xy}


def main(out: Path, nsteps: int, scheme: str) -> None:
    comm = MPI.COMM_WORLD
    data = out / "split.data"
    if comm.rank == 0:
        write_data(data, fibers(), Box.cube(SIDE, triclinic=True))
    comm.Barrier()
    half = nsteps // 2
    states = {}
    for name, runs in (("one", [f"run {nsteps}"]), ("split", [f"run {half}", f"run {nsteps - half}"]),
                       ("pre_no", [f"run {half}", f"run {nsteps - half} pre no"])):
        lmp = pyfiberlmp.lammps_instance(comm=comm)
        lmp.commands_list(commands(str(data), scheme) + runs)
        states[name] = state(lmp)
        lmp.close()
    lmp = pyfiberlmp.lammps_instance(comm=comm)
    restart = out / f"split-{scheme}-{comm.size}.restart"
    lmp.commands_list(commands(str(data), scheme) + [f"run {half}", f"write_restart {restart}"])
    lmp.close()
    lmp = pyfiberlmp.lammps_instance(comm=comm)
    cmds = commands(str(data), scheme)
    skip = ("units", "atom_style", "boundary", "dimension", "read_data", "bond_style", "bond_coeff", "newton")
    lmp.commands_list([f"read_restart {restart}"] + [c for c in cmds if not c.startswith(skip)]
                      + [f"run {nsteps - half}"])
    states["restart"] = state(lmp)
    lmp.close()
    if comm.rank == 0:
        np.savez(out / f"split-{scheme}-{comm.size}.npz",
                 **{f"{name}_{k}": v for name, s in states.items() for k, v in s.items()})


if __name__ == "__main__":
    main(Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3])
