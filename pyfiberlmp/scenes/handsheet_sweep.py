"""The sweep of the ``handsheet`` kind (:mod:`pyfiberlmp.scenes.handsheet`): its
``[sweep]`` tables, one group of cases or several (``[[sweep.groups]]``), and the run of
every case with its replicates, their means and spreads and the report
(:func:`pyfiberlmp.scenes.handsheet_report.write_report`)."""
from __future__ import annotations

import dataclasses
import itertools
import math
import time
import typing
from dataclasses import dataclass

import numpy as np

from ..results import scene_id, sweep_folder, sweep_run, write_json
from ..tables import check, check_swept_fields
from .handsheet_report import write_report
from .kind import Request

if typing.TYPE_CHECKING:
    from .handsheet import HandsheetScene


@dataclass(frozen=True)
class SweepGroup:
    """One group of cases: ``parameters`` maps dotted fields (``"fibers.shape"``,
    ``"contacts.mu_s"``) to value lists, and every point of their cartesian product is a
    case (or, with ``paired``, the lists taken side by side: aspect ratios with the
    stiffness each has at a fixed E_Y I); ``name`` labels the group in the report."""

    parameters: dict[str, list[float | str]]
    paired: bool = False
    name: str = ""

    def __post_init__(self) -> None:
        check_swept_fields(self.parameters, "contacts.mu_s")
        check(not self.paired or len({len(v) for v in self.parameters.values()}) == 1, "paired",
              "paired parameters need lists of one length")

    def points(self) -> list[dict]:
        values = self.parameters.values()
        return [dict(zip(self.parameters, v)) for v in (zip(*values) if self.paired else itertools.product(*values))]


@dataclass(frozen=True)
class HandsheetSweep:
    """``[sweep]``: the cases of one group (``parameters``, ``paired``, as
    :class:`SweepGroup`) or of several (``[[sweep.groups]]``, one study each: shapes,
    aspect ratios, friction, stiffness), each case from the scene's own values; every
    case runs ``replicates`` times with seeds ``sheet.seed, sheet.seed + 1, ...``.  A case
    that equals an earlier one (the base scene in two groups) runs once."""

    parameters: dict[str, list[float | str]] = dataclasses.field(default_factory=dict)
    replicates: int = 2
    paired: bool = False
    groups: list[SweepGroup] = dataclasses.field(default_factory=list)

    def __post_init__(self) -> None:
        check(bool(self.parameters) != bool(self.groups), "groups",
              "give parameters (one group of cases) or [[sweep.groups]], not both nor neither")
        if self.parameters:
            SweepGroup(self.parameters, self.paired)
        check(not (self.groups and self.paired), "paired", "with groups, each group says whether it is paired")
        check(self.replicates >= 2, "replicates", f"must be >= 2 (the report gives their spread), got {self.replicates}")

    def points(self) -> list[tuple[str, dict]]:
        """Every case as (group name, swept values), in order."""
        groups = self.groups or [SweepGroup(self.parameters, self.paired)]
        return [(g.name, pt) for g in groups for pt in g.points()]


REPORTED = ("modulus_EY", "strength_EY", "strain_at_strength", "contacts_per_fiber", "phi", "thickness_diameters")


def repeats(cases: list[tuple[dict, list[HandsheetScene]]]) -> list[int | None]:
    """Per case, the earlier case it equals (the same fibers and the same other tables but
    the scene's name), or None.  Fibers compare by their rest shape: a U of curvature
    radius R is the U of joint bend (L / n_seg) / R."""
    seen: dict[tuple, int] = {}
    out = []
    for i, (_, reps) in enumerate(cases):
        key = (reps[0].fibers.rest_shape(),
               *(getattr(reps[0], n) for n in ("contacts", "sheet", "formation", "elongation")))
        first = seen.setdefault(key, i)
        out.append(None if first == i else first)
    return out


def run_cases(scene: HandsheetScene, request: Request, run) -> dict:
    """Every case of ``[sweep]`` with its replicates (``out/NAME-cI-rK``), each run by
    ``run(scene, request)`` (the kind's run); the report
    ``report.md`` and ``sweep.json``: per case the replicates' mean and spread
    (sample standard deviation) of modulus, strength, strain at strength, contacts per
    fiber and phi, their mean curve, and the wall time of the case.  Resumed, finished
    replicates are kept (counting their own wall time) and the others run from their
    start (a handsheet run has no checkpoints)."""
    check(scene.sweep is not None, "sweep", "a [sweep] table is needed for 'pyfiberlmp sweep'")
    files = sweep_folder(request.out, scene.scene.name, scene_id(scene), request.scene_text, request.resume)
    cases, curves = [], {}
    all_cases = scene.cases()
    for i, ((group, values), (_, reps), same) in enumerate(zip(scene.sweep.points(), all_cases,
                                                               repeats(all_cases))):
        if same is not None:    # the base scene in two groups: its results, not a second run
            cases.append(dict(cases[same], case=i, group=group, parameters=values, same_as=same))
            continue
        runs, failed, wall = [], {}, 0.0
        for r in reps:
            out = files.out / r.scene.name
            kept, _ = sweep_run(out, r.scene.name, scene_id(r), request.resume)
            if kept:    # finished in an earlier sitting: its own wall time
                runs.append(kept)
                wall += kept["wall_seconds"]
                continue
            t0 = time.perf_counter()
            try:
                runs.append(run(r, Request(out, quiet=True)))
            except Exception as e:    # a replicate that failed (search missed the band, LAMMPS error):
                failed[r.scene.name] = str(e).splitlines()[0]     # reported, not averaged
            wall += time.perf_counter() - t0
        case = dict(case=i, group=group, parameters=values, replicates=len(runs), folders=[r["scene"] for r in runs],
                    failed=failed, wall_seconds=wall,
                    wall_seconds_replicates=[r["wall_seconds"] for r in runs], same_as=None)
        for key in REPORTED:
            v = np.array([r[key] for r in runs], float)
            case[key] = float(v.mean()) if len(v) else math.nan
            case[f"{key}_spread"] = float(v.std(ddof=1)) if len(v) > 1 else math.nan
        cases.append(case)
        curves[i] = [np.loadtxt(files.out / r["scene"] / f"{r['scene']}-curve.csv", delimiter=",", skiprows=1,
                                ndmin=2) for r in runs]
    write_report(scene, files.out, cases, curves)
    return write_json(files.sweep, dict(scene=scene.scene.name, replicates=scene.sweep.replicates, cases=cases,
                                        report="report.md", curves="curves.png"))
