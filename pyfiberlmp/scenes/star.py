"""The ``star`` kind: the woven star floc of :mod:`pyfiberlmp.star_floc` sheared until it
breaks up or the run ends, and its mu_crit bisection (``pyfiberlmp sweep``).

Sampled from Python in one process (no checkpoints, no MPI ranks).
"""
from __future__ import annotations

import dataclasses
import functools
import time
from dataclasses import dataclass

import numpy as np

from .. import star_floc
from ..render import plot_panels
from ..results import results_folder, scene_id, sweep_folder, sweep_run, write_json
from ..model import SegmentDrag
from ..star_floc import N_FIBERS, Bisection, StarFloc, Weave
from ..tables import check
from .kind import Kind, Request, SceneInfo
from .shear_limits import MAX_INT, contact_step_limits, size_estimate, size_line, step_lines


@dataclass(frozen=True)
class StarScene:
    """Star test floc: the scene of :mod:`pyfiberlmp.star_floc`.  ``[floc]`` is its
    :class:`StarFloc` (weave, contact law, run length), ``[bisection]`` the search
    of ``pyfiberlmp sweep`` for mu_crit."""

    scene: SceneInfo
    floc: StarFloc
    bisection: Bisection = Bisection()

    def __post_init__(self) -> None:
        # the step follows from the contact law: a stiff floc may need more steps per
        # sample than LAMMPS's run takes
        steps, _ = star_floc.schedule(self.floc, self.dt)
        check(steps <= MAX_INT, "floc.sample_strain", f"{self.floc.sample_strain} is {steps:.3g} steps of the "
              f"derived dt {self.dt:.4g}, over LAMMPS's limit {MAX_INT}")

    @functools.cached_property
    def weave(self) -> Weave:
        return star_floc.weave(self.floc)

    @property
    def dt(self) -> float:
        """The step :func:`pyfiberlmp.star_floc.setup` uses (at any mu_s of the bisection)."""
        return star_floc.time_step(self.floc, self.weave)

    def star_floc(self, mu_s: float | None = None) -> StarFloc:
        """The floc, or the same floc at static friction ``mu_s`` with the scene's
        ratio mu_k / mu_s (the bisection varies friction, not its kind)."""
        c = self.floc
        if mu_s is None:
            return c
        ratio = 1.0 if c.mu_k is None or c.mu_s == 0 else c.mu_k / c.mu_s
        return dataclasses.replace(c, mu_s=mu_s, mu_k=ratio * mu_s)


def run(scene: StarScene, request: Request, mu_s: float | None = None) -> dict:
    """The star floc, run by :func:`pyfiberlmp.star_floc.run` in this process (at static
    friction ``mu_s`` if given, see :meth:`StarScene.star_floc`; data file ``fibers.data``
    in the folder); writes ``summary.json``, the samples ``NAME-floc.csv`` and
    ``NAME-floc.png`` (spread and contacts vs strain)."""
    request.in_one_process("star")
    c = scene.star_floc(mu_s)
    name = scene.scene.name
    files = results_folder(request.out, name, request.scene_text)
    t0 = time.perf_counter()
    r = star_floc.run(files.out, c)
    wall = time.perf_counter() - t0
    series = files.path("-floc.csv")
    np.savetxt(series, np.column_stack([r.strain, r.connected, r.spread, r.n_contacts]),
               fmt=["%.17g", "%d", "%.17g", "%d"], delimiter=",", comments="",
               header="strain,connected,spread,contacts")
    res = dict(scene=name, kind=scene.scene.kind, stiffness=c.stiffness, mu_s=c.mu_s, mu_k=c.kinetic,
               strain=float(r.strain[-1]), wall_seconds=wall, intact=r.intact, breakup_strain=r.breakup_strain,
               contacts=int(r.n_contacts[-1]), spread=float(r.spread[-1]), series=series.name)
    marks = {} if r.breakup_strain is None else {"breakup": r.breakup_strain}
    panels = {"spread (largest centre distance) [L]": r.spread, "segment contacts between fibers": r.n_contacts}
    plot_panels(r.strain, panels, "strain", files.path("-floc.png"),
                f"{name}: S_eff {c.stiffness:g}, mu_s {c.mu_s:g}", marks)
    return write_json(files.summary, res)


def sweep(scene: StarScene, request: Request) -> dict:
    """mu_crit: the smallest static friction that keeps the star floc intact, by
    :func:`pyfiberlmp.star_floc.mu_crit`; every trial is a star run in ``out/mu-NN``
    (resumed: a finished trial's outcome is read back, a cut-off one runs again)."""
    request.in_one_process("star", sweep=True)
    files = sweep_folder(request.out, scene.scene.name, scene_id(scene), request.scene_text, request.resume)
    folders: list[str] = []

    def intact(mu: float) -> bool:
        folders.append(f"mu-{len(folders):02d}")
        out = files.out / folders[-1]
        # resumed: the trials of an earlier sitting are kept, so the search takes the same path
        kept, _ = sweep_run(out, scene.scene.name, scene_id((scene, mu)), request.resume)
        return (kept or run(scene, Request(out), mu_s=mu))["intact"]

    r = star_floc.mu_crit(intact, scene.bisection)
    res = dict(scene=scene.scene.name, stiffness=scene.floc.stiffness, strain=scene.floc.strain,
               mu_crit=r.estimate, bracket=[r.low, r.high],
               trials=[dict(mu_s=mu, intact=ok, folder=f) for (mu, ok), f in zip(r.trials, folders)])
    return write_json(files.sweep, res)


def limits(scene: StarScene) -> list[str]:
    """What ``pyfiberlmp check`` says: the derived step, the contact law's stable steps
    (:func:`pyfiberlmp.scenes.shear_limits.contact_step_limits`), steps and sizes."""
    c, w, dt = scene.floc, scene.weave, scene.dt
    law = star_floc.contact_law(c, w)
    steps, n = star_floc.schedule(c, dt)
    l, b = c.half_length, c.radius
    n_bins, memory = size_estimate((c.box,) * 3, N_FIBERS * c.n_seg, 2 * l + 2 * b + law.h_cut, 2 * b, 1.0)
    return [f"dt {dt:.6g} derived from the contact law (F0 {law.F0:.4g}, a {law.a:.4g}, kt {law.kt:.4g}): "
            f"dt k mobility = stability {c.stability:g} for its stiffer spring",
            *step_lines(dt, contact_step_limits(b, SegmentDrag.of(1.0, l, b), law)),
            f"{n * steps} steps ({n} samples of {steps}), ending at strain {n * steps * dt:.12g} "
            "unless the floc breaks up first",
            size_line(N_FIBERS, N_FIBERS * c.n_seg, n_bins, memory)]


KIND = Kind("star", StarScene, run, sweep, run_length=("floc", "strain"), limits=limits)
