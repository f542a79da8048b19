"""The handsheet kind's two stages, short: a press under the fast load from the
placement down to a height, then a short pull of that state, on the ranks of
``mpirun``; saved for comparison between 1 and 2 ranks (test_handsheet_kind_mpi.py).
Usage: handsheet_kind_mpi.py OUTDIR [implicit] (implicit: the segment contacts, and so the grips)"""
import contextlib
import copy
import sys
from pathlib import Path

import numpy as np
from mpi4py import MPI

from pyfiberlmp.handsheet import Former, build, elongate
from pyfiberlmp.results import RunFiles
from pyfiberlmp.scenes import parse_scene

# seven 3-segment rods (r_p 10) in a 1.5 L cell (implicit walls, friction), pressed under
# load 8 from the top down to z = 1.99, then pulled by 0.01 at grips 0.2 inside the cut
SCENE = {
    "scene": {"name": "k", "kind": "handsheet"},
    "fibers": {"n_seg": 3, "aspect_ratio": 10.0, "stiffness": 1.0},
    "contacts": {"F0": 10.0, "a": 200.0, "h_cut": 0.05, "mu_s": 0.5, "mu_k": 0.3, "kt": 50.0},
    "sheet": {"phi": 0.068, "phi_tol": 0.005, "zeta": 1.5, "thickness": 3.5},
    "formation": {"load": 2.0, "max_time": 40.0, "fast_load": 8.0, "fast_until": 0.18, "implicit_walls": True,
                  "check_steps": 50},
    "elongation": {"strain": 0.01, "grip_inset": 0.2, "snapshots": 0, "modulus_strain": 0.01, "bin_strain": 0.01},
}


def main(out: Path, implicit: bool) -> None:
    comm = MPI.COMM_WORLD
    size = comm.Get_size()
    spec = copy.deepcopy(SCENE)
    if implicit:
        spec["contacts"]["scheme"] = "implicit"
    scene = parse_scene(spec)
    tag = f"{size}{'-implicit' if implicit else ''}"
    folder = out / f"np{tag}"
    if comm.Get_rank() == 0:
        folder.mkdir(parents=True, exist_ok=True)
    comm.Barrier()
    with contextlib.chdir(folder):
        files = RunFiles(Path(), "k")
        deck = build(scene, files, comm)
        former = Former(scene, files, deck, comm)
        rest = former.fast_stage()
        pull = elongate(scene, files, deck, rest, comm)
    if comm.Get_rank() == 0:
        np.savez(out / f"kind-{tag}.npz", samples=rest.samples, x=rest.segments["x"], q=rest.segments["quat"],
                 contacts=rest.contacts, gaps=[rest.min_gap_screen, rest.min_gap_piston], strain=pull.strain,
                 tension=pull.tension, pulled_contacts=pull.contacts, cut_x=pull.cut_x)


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2:] == ["implicit"])
