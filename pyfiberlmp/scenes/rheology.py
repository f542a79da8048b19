"""The ``rheology`` kind: a shear scene swept over parameters, with replicates.

``[sweep.parameters]`` maps dotted fields of the base shear scene (``"suspension.nL3"``)
to value lists; every point of their cartesian product runs ``replicates`` times with
seeds ``seed, seed + 1, ...``; the sweep reports eta_sp, N1 and N2 per point with the
95% confidence half-width from Student's t over replicates.
"""
from __future__ import annotations

import dataclasses
import itertools
import typing
from dataclasses import dataclass

from ..deck import Contacts
from ..results import scene_id, sweep_folder, sweep_run, write_json
from ..tables import check, check_swept_fields, convert
from . import shear
from .kind import Kind, Request, SceneInfo
from .shear import FiberSpec, RunSpec, ShearScene, SuspensionSpec


@dataclass(frozen=True)
class SweepSpec:
    """Cartesian product of ``parameters`` (dotted names of the base scene's fields,
    e.g. ``"suspension.nL3"``), each point run ``replicates`` times with seeds
    ``seed, seed + 1, ...``; ``steady_from`` is the strain where averaging starts."""

    parameters: dict[str, list[float]]
    replicates: int = 3
    steady_from: float = 0.0

    def __post_init__(self) -> None:
        check_swept_fields(self.parameters, "suspension.nL3")
        check(self.replicates >= 1, "replicates", f"must be >= 1, got {self.replicates}")
        check(self.steady_from >= 0, "steady_from", f"must be >= 0, got {self.steady_from}")


@dataclass(frozen=True)
class RheologyScene:
    scene: SceneInfo
    fibers: FiberSpec
    suspension: SuspensionSpec
    run: RunSpec
    sweep: SweepSpec
    contacts: Contacts | None = None

    def __post_init__(self) -> None:
        check(self.sweep.steady_from < self.run.strain, "sweep.steady_from",
              f"must be below run.strain = {self.run.strain}")
        self.points()    # every swept point must be a valid shear scene (e.g. a packable nL3)

    def base(self) -> ShearScene:
        return ShearScene(self.scene, self.fibers, self.suspension, self.run, self.contacts)

    def points(self) -> list[list[ShearScene]]:
        """Per parameter combination, its replicate scenes (names made unique)."""
        keys = list(self.sweep.parameters)
        out = []
        for i, values in enumerate(itertools.product(*self.sweep.parameters.values())):
            reps = []
            for r in range(self.sweep.replicates):
                tables = {"fibers": self.fibers, "suspension": self.suspension, "run": self.run,
                          "contacts": self.contacts}
                for key, v in zip(keys, values):
                    t, f = key.split(".")
                    check(t in tables and tables[t] is not None and f in {x.name for x in dataclasses.fields(tables[t])},
                          f"sweep.parameters.{key}", "names no field of the base scene")
                    hint = typing.get_type_hints(type(tables[t]))[f]
                    try:
                        tables[t] = dataclasses.replace(tables[t], **{f: convert(v, hint, key)})
                    except ValueError as e:
                        raise ValueError(f"sweep.parameters.{key}: {e}") from None
                tables["suspension"] = dataclasses.replace(tables["suspension"], seed=self.suspension.seed + r)
                info = dataclasses.replace(self.scene, kind="shear", name=f"{self.scene.name}-p{i}-r{r}")
                try:
                    reps.append(ShearScene(info, **tables))
                except ValueError as e:
                    raise ValueError(f"sweep.parameters ({dict(zip(keys, values))}): {e}") from None
            out.append(reps)
        return out

    def point_values(self) -> list[dict[str, float]]:
        keys = list(self.sweep.parameters)
        return [dict(zip(keys, v)) for v in itertools.product(*self.sweep.parameters.values())]


def run(scene: RheologyScene, request: Request) -> dict:
    raise ValueError("scene.kind: a rheology scene is a sweep: use 'pyfiberlmp sweep'")


def sweep(scene: RheologyScene, request: Request) -> dict:
    """eta_sp, N1, N2 per parameter point: mean over replicates of each run's steady
    average, with the 95% confidence half-width from Student's t over replicates;
    each replicate's results folder is ``out/NAME-pI-rK``.  Resumed, finished replicates
    are kept, a cut-off one continues from its latest checkpoint (as ``pyfiberlmp run
    --resume``) or runs again if it had none, and the others run."""
    from ..analysis import replicate_interval    # lazily: the analysis package loads MDAnalysis

    files = sweep_folder(request.out, scene.scene.name, scene_id(scene), request.scene_text, request.resume)
    points = []
    for values, reps in zip(scene.point_values(), scene.points()):
        runs = []
        for r in reps:
            out = files.out / r.scene.name
            kept, resume = sweep_run(out, r.scene.name, scene_id(r), request.resume,
                                     checkpoints=bool(r.run.checkpoint_every))
            runs.append(kept or shear.run(r, Request(out, np_=request.np_, quiet=request.quiet, resume=resume,
                                                     steady_from=scene.sweep.steady_from)))
        point = dict(parameters=values, replicates=len(runs), folders=[r.scene.name for r in reps])
        for key in ("eta_sp", "N1", "N2"):
            ci = replicate_interval([r[key] for r in runs], 0.95)
            point[key] = ci.mean
            point[f"{key}_ci95"] = ci.half_width
        points.append(point)
    return write_json(files.sweep, dict(scene=scene.scene.name, steady_from=scene.sweep.steady_from,
                                        points=points))


def limits(scene: RheologyScene) -> list[str]:
    """What ``pyfiberlmp check`` says: the shear kind's limits for each parameter point
    (its first replicate; replicates differ only in the seed)."""
    points = scene.points()
    lines = [f"{len(points)} points x {scene.sweep.replicates} replicates"]
    for values, reps in zip(scene.point_values(), points):
        lines += [f"{values}: {line}" for line in reps[0].limits()]
    return lines


KIND = Kind("rheology", RheologyScene, run, sweep, limits=limits)
