"""Command line: ``pyfiberlmp demo | run | check | sweep | shape | analyze | study``."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def _scene(path: str, strain: float | None = None):
    """The scene, through the catalog; ``--strain`` overrides its kind's run length."""
    from .scenes import kind_of, load_scene

    scene = load_scene(path)
    if strain is None:
        return scene
    kind = kind_of(scene)
    if kind.run_length is None:
        raise ValueError(f"--strain: a {kind.name} scene has no run length")
    table, key = kind.run_length
    return load_scene(path, {table: {key: strain}})


def cmd_demo(args) -> int:
    from .demo import run_demo

    return run_demo(args.out, args.np, args.overwrite)


def cmd_check(args) -> int:
    from .scenes import kind_of

    scene = _scene(args.scene)
    kind = kind_of(scene)
    print(f"{args.scene}: valid {kind.name} scene {kind.title(scene)!r}")
    for line in kind.limits(scene):
        print(f"  {line}")
    return 0


def _comm_if_mpirun():
    """Under ``mpirun python -m pyfiberlmp run``, every rank runs LAMMPS in-process."""
    import os

    if not any(k in os.environ for k in ("PMI_RANK", "OMPI_COMM_WORLD_RANK", "PMI_SIZE")):
        return None
    from mpi4py import MPI

    return MPI.COMM_WORLD if MPI.COMM_WORLD.Get_size() > 1 else None


def cmd_run(args) -> int:
    from .scenes import kind_of, run_scene

    scene = _scene(args.scene, args.strain)
    comm = _comm_if_mpirun()
    try:
        res = run_scene(scene, args.out or kind_of(scene).title(scene), scene_text=Path(args.scene).read_text(),
                        np_=args.np, resume=args.resume, overwrite=args.overwrite, in_process=args.python,
                        comm=comm)
    except Exception as err:
        if comm is None:
            raise
        # a LAMMPS error raised on one rank only would leave the others waiting
        print(f"pyfiberlmp: rank {comm.Get_rank()}: {err}", file=sys.stderr, flush=True)
        comm.Abort(1)
    if res:
        print(json.dumps(res, indent=2, default=float))
    return 0


def cmd_sweep(args) -> int:
    from .scenes import kind_of, sweep_scene

    scene = _scene(args.scene, args.strain)
    res = sweep_scene(scene, args.out or f"{kind_of(scene).title(scene)}-sweep",
                      scene_text=Path(args.scene).read_text(), np_=args.np, resume=args.resume,
                      overwrite=args.overwrite)
    print(json.dumps(res, indent=2, default=float))
    return 0


def cmd_analyze(args) -> int:
    from .report import analyze

    print(analyze(args.folder, args.step, args.verbose))
    return 0


def cmd_study(args) -> int:
    from .studies import run_study

    print(run_study(args.name, args.inputs, args.out, args.quick, args.np, args.resume))
    return 0


def build_parser() -> argparse.ArgumentParser:
    from .rigid import cli as rigid_cli

    parser = argparse.ArgumentParser(prog="pyfiberlmp", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("demo", help="run the small embedded default scene")
    p.add_argument("--out", default="pyfiberlmp-demo", help="results folder")
    p.add_argument("--np", type=int, default=1, help="MPI ranks (mpirun -np N lmp)")
    p.add_argument("--overwrite", action="store_true", help="clear the results folder of an earlier run first")
    p.set_defaults(func=cmd_demo)
    p = sub.add_parser("check", help="validate a scene file, write nothing")
    p.add_argument("scene")
    p.set_defaults(func=cmd_check)
    for name, func, helptext in (("run", cmd_run, "run one scene into a results folder"),
                                 ("sweep", cmd_sweep, "rheology grid, contact-scene grid, handsheet cases or star-floc mu_crit bisection")):
        p = sub.add_parser(name, help=helptext)
        p.add_argument("scene")
        p.add_argument("--np", type=int, default=1, help="MPI ranks (mpirun -np N lmp)")
        p.add_argument("--out", default=None, help="results folder (default: the scene name)")
        p.add_argument("--strain", type=float, default=None,
                       help="override the run length: run.strain (floc.strain of a star scene, "
                       "run.time [s] of the contact scene)")
        p.add_argument("--overwrite", action="store_true",
                       help="clear the results folder of an earlier run first (a folder with another "
                       "run's files is refused otherwise)")
        p.set_defaults(func=func)
    run = sub.choices["run"]
    run.add_argument("--resume", action="store_true", help="continue from the folder's latest checkpoint")
    sub.choices["sweep"].add_argument(
        "--resume", action="store_true",
        help="continue a stopped sweep in its folder (same scene file and --strain): finished runs are kept, "
        "the cut-off one continues from its latest checkpoint (runs again from its start if it has none), "
        "the others run, then the sweep's report is written as in one go")
    run.add_argument("--python", action="store_true", help="run in-process through the lammps module")
    rigid_cli.add_parser(sub)
    p = sub.add_parser("analyze", help="report.md, plots and snapshots of a results folder or a sweep folder")
    p.add_argument("folder", help="results folder (NAME.in, .stress, .dump) or sweep folder (sweep.json)")
    p.add_argument("--step", type=int, default=1, help="analyse every STEP-th dump frame")
    p.add_argument("--verbose", action="store_true", help="progress bars")
    p.set_defaults(func=cmd_analyze)
    p = sub.add_parser("study", help="run and report a study of the seeds' scenes: floc, star or rheology")
    p.add_argument("name", choices=("floc", "star", "rheology"))
    p.add_argument("--quick", action="store_true", help="the same scenes smaller and shorter, in CI time")
    p.add_argument("--inputs", default="inputs", help="folder of the scene files")
    p.add_argument("--out", default=None, help="study folder (default study-NAME[-quick])")
    p.add_argument("--np", type=int, default=1, help="MPI ranks (mpirun -np N lmp)")
    p.add_argument("--resume", action="store_true",
                   help="continue a study that stopped in its folder: finished runs kept, a cut-off one continued")
    p.set_defaults(func=cmd_study)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Every error of a scene, a folder or a run is one line on stderr and exit code 2."""
    args = build_parser().parse_args(argv)
    if getattr(args, "resume", False) and getattr(args, "overwrite", False):
        print(f"pyfiberlmp {args.command}: error: --resume continues a folder, --overwrite clears it: give one",
              file=sys.stderr)
        return 2
    try:
        return args.func(args)
    except (ValueError, OSError, RuntimeError) as e:
        # OSError: folders and files (a folder as the scene, --out below a file, no permission)
        msg = " ".join(str(e).split()) if not isinstance(e, OSError) or not e.filename else \
            f"{e.filename}: {e.strerror}"
        print(f"pyfiberlmp {args.command}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
