"""The ``handsheet`` kind: a planar fiber network formed on a screen under a falling
piston, then pulled apart by grips (docs/model.md section 7.4; plugin styles
``fix fiber/wall`` and ``fix fiber/grip``, lammps_plugin/doc/).

Reduced units: length L (the fiber length), viscosity eta0, time b / u_p (b the fiber
radius, u_p the grip speed), so ``u_p = b`` and the stiffness
``S_eff = E_Y I / (eta0 (u_p / b) L^4)`` is E_Y I itself; forces are in eta0 (u_p/b) L^2.

The machinery (placement, pressing with the load search, the cut of the cell and the
pull) is in :mod:`pyfiberlmp.handsheet`; the summary, CSV files, plots and the sweep's
report in :mod:`pyfiberlmp.scenes.handsheet_report`.

Runs in this process, or on every rank of ``mpirun python -m pyfiberlmp run`` (rank 0
writes the files), without checkpoints; the restart files of both stages stay in the
results folder.
"""
from __future__ import annotations

import contextlib
import dataclasses
import math
import time
import typing
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import fibers as fb
from ..deck import Contacts
from ..handsheet import Former, Rest, build, choose_load, elongate, piston_drag, press_steps, pull_steps
from ..results import RunFiles, results_folder, write_json
from ..tables import check, convert
from .handsheet_report import report
from .handsheet_sweep import HandsheetSweep, run_cases
from .kind import Kind, Request, SceneInfo
from .shear import FiberSpec
from .shear_limits import check_sizes, check_step, contact_step_limits, size_estimate, size_line, step_lines

SHAPES = ("straight", "U", "helix")
# random close packing of rods: phi r_p -> 5.4 at large r_p (Philipse 1996, Evans & Gibson)
RCP_PHI_RP = 5.4


@dataclass(frozen=True)
class SheetFibers:
    """``[fibers]``: ``n_seg`` segments, aspect ratio ``r_p = L / (2 b)``, stiffness
    S_eff (E_Y I in these units); rest shape straight, ``U`` (a planar arc) or ``helix``
    with joint bend ``theta_eq`` (rad) or equivalently ``curvature_radius`` (in L:
    ``theta_eq = (L / n_seg) / R``), and for the helix the joint twist ``phi_eq`` (rad).
    A U without bend is straight, so that a sweep over ``fibers.theta_eq = [0, 0.1, 0.5]``
    compares straight and U fibers."""

    n_seg: int
    aspect_ratio: float
    stiffness: float = 1.0
    shape: str = "straight"
    theta_eq: float = 0.0
    curvature_radius: float = 0.0
    phi_eq: float = 0.0
    poisson: float = 0.5

    def __post_init__(self) -> None:
        check(self.shape in SHAPES, "shape", f"must be one of {', '.join(SHAPES)}, got {self.shape!r}")
        check(self.n_seg >= 1, "n_seg", f"must be >= 1, got {self.n_seg}")
        check(self.curvature_radius >= 0, "curvature_radius", f"must be >= 0, got {self.curvature_radius}")
        if self.shape == "straight":
            check(self.theta_eq == 0 and self.curvature_radius == 0 and self.phi_eq == 0, "shape",
                  "a straight fiber takes no theta_eq, curvature_radius or phi_eq")
        else:
            check(not (self.theta_eq > 0 and self.curvature_radius > 0), "curvature_radius",
                  f"a {self.shape} fiber takes theta_eq or curvature_radius, not both")
            check(self.bend < math.pi, "curvature_radius" if self.curvature_radius else "theta_eq",
                  f"gives a joint bend {self.bend:.3g} rad, must be in [0, pi)")
            # the arc's ends must not meet: the total turning angle of a U stays below 2 pi
            check(self.shape != "U" or (self.n_seg - 1) * self.bend < 2 * math.pi, "curvature_radius",
                  f"the U turns by {(self.n_seg - 1) * self.bend:.3g} rad > 2 pi: its ends overlap")
        check(self.shape == "helix" or self.phi_eq == 0, "phi_eq", "only a helix has a twist phi_eq")
        check(self.shape != "helix" or self.phi_eq != 0, "phi_eq", "a helix needs phi_eq != 0")
        self.rest_shape()    # the shear scenes' fiber checks (aspect ratio, stiffness, poisson ...)

    def rest_shape(self) -> FiberSpec:
        """The same fiber as the shear scenes' :class:`FiberSpec` (a U is its arc)."""
        return FiberSpec(self.n_seg, self.aspect_ratio, self.stiffness, "arc" if self.shape == "U" else self.shape,
                         self.bend, self.phi_eq, poisson=self.poisson)

    @property
    def radius(self) -> float:
        return 0.5 / self.aspect_ratio

    @property
    def bend(self) -> float:
        """Rest bend of each joint (rad)."""
        return self.theta_eq if self.theta_eq > 0 else (1.0 / self.n_seg) / self.curvature_radius \
            if self.curvature_radius > 0 else 0.0

    def template(self) -> fb.Fiber:
        return self.rest_shape().template(1.0)

    @property
    def youngs_b2(self) -> float:
        """E_Y b^2 = 4 E_Y I / (pi b^2), the force unit of the strength."""
        return 4.0 * self.stiffness / (math.pi * self.radius**2)


@dataclass(frozen=True)
class SheetSpec:
    """``[sheet]``: target volume fraction ``phi`` +/- ``phi_tol`` of the formed sheet
    and its ``thickness`` there (fiber diameters), which set the number of fibers; the
    cell ``zeta L`` wide and ``2 zeta L`` high; the placement ``seed``."""

    phi: float = 0.05
    phi_tol: float = 0.005
    thickness: float = 12.0
    zeta: float = 2.0
    seed: int = 1

    def __post_init__(self) -> None:
        check(0 < self.phi < 1, "phi", f"must be in (0, 1), got {self.phi}")
        check(0 < self.phi_tol < self.phi, "phi_tol", f"must be in (0, phi), got {self.phi_tol}")
        # a sheet is at least one fiber diameter thick
        check(self.thickness >= 1, "thickness", f"must be >= 1 fiber diameter, got {self.thickness}")
        check(self.zeta > 1.2, "zeta", f"must exceed 1.2 (the cell must be wider than a fiber), got {self.zeta}")
        check(self.seed >= 0, "seed", f"must be >= 0, got {self.seed}")


@dataclass(frozen=True)
class FormationSpec:
    """``[formation]``: time step ``dt``; the load schedule: first ``load`` (eta0 (u_p/b)
    L^2), growth at most ``factor`` a trial, at most ``max_trials`` presses; a press ends when the
    piston speed is below ``rest`` x its free-fall speed ``load / drag`` and the fibers
    carry its load to 1% (handsheet.REST_PUSH; checked every ``check_steps``), when it passes the band's top height (``phi + phi_tol``), or after
    ``max_time`` (b / u_p, an error); ``wall_friction``: screen and
    piston have the friction of ``[contacts]``.  The piston drag is
    ``dt a load / piston_step`` (fix fiber/wall's stability limit is ``piston_step <
    1``), so the piston falls freely at ``piston_step / (dt a)``: per step
    ``piston_step`` decay lengths of the law.  A fiber that lands at that speed on one
    crossing presses it with the drag of the whole fiber, so ``piston_step`` must also
    keep ``piston_step zeta_fiber / zeta_end`` (the contact's ``dt a F_N / zeta``) below 2,
    see ``pyfiberlmp check``.  ``fast_load`` > 0 adds the fast stage of the schedule
    (:mod:`pyfiberlmp.handsheet`): press under it from the placement down to the height
    where the sheet would have ``fast_until x phi``, then search the load from there.
    ``implicit_walls``: screen and piston contacts in the fibers' implicit step and the
    piston's speed by its bounded Newton step (fix fiber/wall ``implicit yes``, both
    stages); ``piston_step`` then bounds only the landing (a linearized law per step)."""

    dt: float = 1e-3
    load: float = 1.0
    factor: float = 2.0
    max_trials: int = 12
    rest: float = 1e-4
    max_time: float = 20.0
    check_steps: int = 100
    wall_friction: bool = True
    piston_step: float = 0.5
    fast_load: float = 0.0
    fast_until: float = 0.7
    implicit_walls: bool = False

    def __post_init__(self) -> None:
        for n in ("dt", "load", "rest"):
            check(getattr(self, n) > 0, n, f"must be > 0, got {getattr(self, n)}")
        check(self.factor > 1, "factor", f"must be > 1, got {self.factor}")
        check(0 < self.piston_step < 1, "piston_step", f"must be in (0, 1) (fix fiber/wall), got {self.piston_step}")
        check(self.fast_load >= 0, "fast_load", f"must be >= 0 (0: no fast stage), got {self.fast_load}")
        check(0 < self.fast_until < 1, "fast_until", f"must be in (0, 1), got {self.fast_until}")
        check(self.max_trials >= 1, "max_trials", f"must be >= 1, got {self.max_trials}")
        check(self.check_steps >= 1, "check_steps", f"must be >= 1, got {self.check_steps}")
        check(self.max_time >= self.check_steps * self.dt, "max_time",
              f"must be >= check_steps * dt = {self.check_steps * self.dt}, got {self.max_time}")


@dataclass(frozen=True)
class ElongationSpec:
    """``[elongation]``: pull to ``strain`` at time step ``dt``, grips ``grip_inset`` (L)
    inside the cut edges; a sample every ``sample_steps``; the curve averaged over
    strain bins of ``bin_strain``; the modulus is the slope of T over strains
    ``[0, modulus_strain]``; ``snapshots`` pictures at equally spaced strains."""

    strain: float = 0.2
    dt: float = 1e-3
    grip_inset: float = 0.25
    sample_steps: int = 20
    bin_strain: float = 0.02
    modulus_strain: float = 0.02
    snapshots: int = 4

    def __post_init__(self) -> None:
        check(self.dt > 0, "dt", f"must be > 0, got {self.dt}")
        check(self.grip_inset > 0, "grip_inset", f"must be > 0, got {self.grip_inset}")
        check(self.sample_steps >= 1, "sample_steps", f"must be >= 1, got {self.sample_steps}")
        check(0 < self.bin_strain <= self.strain, "bin_strain", f"must be in (0, strain], got {self.bin_strain}")
        check(0 < self.modulus_strain <= self.strain, "modulus_strain",
              f"must be in (0, strain], got {self.modulus_strain}")
        check(self.snapshots >= 0, "snapshots", f"must be >= 0, got {self.snapshots}")


@dataclass(frozen=True)
class HandsheetScene:
    """A handsheet: ``[fibers]``, ``[sheet]``, ``[contacts]`` (the law of the segment
    contacts, also used by screen and piston), ``[formation]``, ``[elongation]`` and
    optionally ``[sweep]`` (``pyfiberlmp sweep``)."""

    scene: SceneInfo
    fibers: SheetFibers
    contacts: Contacts
    sheet: SheetSpec = SheetSpec()
    formation: FormationSpec = FormationSpec()
    elongation: ElongationSpec = ElongationSpec()
    sweep: HandsheetSweep | None = None

    def __post_init__(self) -> None:
        s, f = self.sheet, self.fibers
        check(self.n_fibers >= 2, "sheet.thickness",
              f"gives {self.n_fibers} fibers at phi = {s.phi}; a network needs >= 2 (raise thickness or zeta)")
        # the piston cannot reach what random rods cannot pack, nor lift itself
        check(s.phi * f.aspect_ratio < RCP_PHI_RP, "sheet.phi",
              f"phi r_p = {s.phi * f.aspect_ratio:.3g} is above random close packing of rods ({RCP_PHI_RP}): "
              "no piston load reaches it")
        start = self.n_fibers * self.fiber_volume / (s.zeta**2 * self.height)
        check(s.phi - s.phi_tol > start, "sheet.phi",
              f"the fibers fill {start:.3g} of the whole cell already: phi must exceed that (raise phi or zeta)")
        check(self.height - 2 * self.reach > 1.0, "sheet.zeta",
              f"the cell (2 zeta L = {self.height:g} high) leaves no room to place the fibers between the walls")
        gauge = s.zeta - 2 * self.elongation.grip_inset
        check(gauge > 1.0, "elongation.grip_inset",
              f"leaves a gauge length {gauge:.3g} L: it must exceed the fiber length L (no fiber may cross both grips)")
        # screen and piston push with the contact law as segments do: one limit for both stages
        for field in ("formation.dt", "elongation.dt"):
            check_step(getattr(self, field.split(".")[0]).dt, self.step_limits(), field)
        check_sizes(self.box, self.n_segments, self.pair_cutoff, self.skin, 1.0, "sheet.zeta", "sheet.thickness")
        if self.sweep is not None:
            self.cases()    # every swept case must be a valid scene

    def step_limits(self) -> dict[str, float]:
        """The stable steps of the contact law for a segment (:func:`contact_step_limits`).
        With implicit contacts and implicit walls only the walls' friction spring is
        explicit (fix fiber/wall ``implicit`` takes the normal law alone)."""
        limits = contact_step_limits(self.fibers.radius, self.fibers.rest_shape().segment_drag, self.contacts)
        if self.contacts.implicit and self.formation.implicit_walls:
            return {k: v for k, v in limits.items() if "friction" in k and self.formation.wall_friction}
        return limits

    @property
    def box(self) -> tuple[float, float, float]:
        return (self.sheet.zeta, self.sheet.zeta, self.height)

    @property
    def n_segments(self) -> int:
        return self.n_fibers * self.fibers.n_seg

    @property
    def pair_cutoff(self) -> float:
        """Reach of pair fiber/contact: 2 l + 2 b + h_cut."""
        return 1.0 / self.fibers.n_seg + 2 * self.fibers.radius + self.contacts.h_cut

    @property
    def skin(self) -> float:
        """Neighbor skin of both stages."""
        return 0.1 * self.fibers.radius + 0.02

    @property
    def fiber_volume(self) -> float:
        """pi b^2 L: the segments' cylinder volume 2 pi b^2 l summed, as in fix fiber/stokes."""
        return math.pi * self.fibers.radius**2

    @property
    def height(self) -> float:
        return 2.0 * self.sheet.zeta

    @property
    def n_fibers(self) -> int:
        s = self.sheet
        return int(round(s.phi * s.zeta**2 * s.thickness * 2 * self.fibers.radius / self.fiber_volume))

    @property
    def reach(self) -> float:
        """Farthest surface point of a fiber from its centroid, with the contact range."""
        t = self.fibers.template()
        ends = np.concatenate([t.centres + s * t.half_length[:, None] * t.axes for s in (-1, 1)])
        return float(np.linalg.norm(ends - t.centres.mean(axis=0), axis=1).max()) + self.fibers.radius \
            + self.contacts.h_cut

    def phi_of(self, z_piston: float) -> float:
        return self.n_fibers * self.fiber_volume / (self.sheet.zeta**2 * z_piston)

    def z_of(self, phi: float) -> float:
        """The piston height at which the sheet has ``phi``."""
        return self.n_fibers * self.fiber_volume / (self.sheet.zeta**2 * phi)

    def cases(self) -> list[tuple[dict, list["HandsheetScene"]]]:
        """Per case of the sweep: its swept values and its replicate scenes (named
        ``NAME-cI-rK``, seeds ``sheet.seed + K``)."""
        out = []
        for i, (_, values) in enumerate(self.sweep.points()):
            tables = {n: getattr(self, n) for n in ("fibers", "contacts", "sheet", "formation", "elongation")}
            changes: dict[str, dict] = {}
            for key, v in values.items():
                t, f = key.split(".")
                check(t in tables and f in {x.name for x in dataclasses.fields(tables[t])},
                      f"sweep.parameters.{key}", "names no field of the scene")
                changes.setdefault(t, {})[f] = convert(v, typing.get_type_hints(type(tables[t]))[f], key)
            for t, fields in changes.items():    # a table's fields at once (mu_s with mu_k)
                try:
                    tables[t] = dataclasses.replace(tables[t], **fields)
                except ValueError as e:
                    raise ValueError(f"sweep.parameters ({values}): {t}.{e}") from None
            reps = []
            for r in range(self.sweep.replicates):
                info = dataclasses.replace(self.scene, name=f"{self.scene.name}-c{i}-r{r}")
                t = dict(tables, sheet=dataclasses.replace(tables["sheet"], seed=self.sheet.seed + r))
                try:
                    reps.append(HandsheetScene(info, **t))
                except ValueError as e:
                    raise ValueError(f"sweep.parameters ({values}): {e}") from None
            out.append((values, reps))
        return out


def landing_ratio(scene: HandsheetScene) -> float:
    """``dt a F_N / zeta_end`` of a fiber landing at the piston's free fall speed
    ``piston_step / (dt a)`` on one crossing at a segment's end: ``F_N`` its whole drag
    ``n_seg zt_perp U``, ``1 / zeta_end = 1 / zt_perp + l^2 / zr_perp`` (docs/model.md
    section 5.4), so the ratio is ``piston_step n_seg zt_perp / zeta_end``."""
    d, f = scene.fibers.rest_shape().segment_drag, scene.fibers
    half = 0.5 / f.n_seg
    return scene.formation.piston_step * f.n_seg * d.zt_perp * (1 / d.zt_perp + half**2 / d.zr_perp)


def drain_steps(scene: HandsheetScene) -> float:
    """Steps of the first press (the fast stage, or the first load) from the top down to
    the height of its end (``fast_until x phi``, or phi): the fibers ride the plug flow and
    land as the piston has fallen by their start height D, so ``sum(zeta) D / H`` of drag
    holds the piston back besides its own; ``dt dD/dt = dt load / (drag + sum(zeta) D / H)``
    integrated over the fall T (fibers across the flow, zt_perp each).  An estimate: fibers
    that land tilted drag less: inputs/handsheet.toml rests after 1.45e4 steps against 1.73e4,
    the r_p 75 sheet of benchmarks/ had fallen 1.6 L after 44000 steps against 56000)."""
    fr, sh = scene.formation, scene.sheet
    load = fr.fast_load or fr.load
    fall = scene.height - scene.z_of(fr.fast_until * sh.phi if fr.fast_load else sh.phi)
    drags = scene.n_segments * scene.fibers.rest_shape().segment_drag.zt_perp
    return (piston_drag(scene, load) * fall + drags * fall**2 / (2 * scene.height)) / (load * fr.dt)


def limits(scene: HandsheetScene) -> list[str]:
    """What ``pyfiberlmp check`` says: per stage its step against the contact law's
    stable steps, the piston's ratio, the step counts, fibers, segments and memory."""
    fr, el, lim = scene.formation, scene.elongation, scene.step_limits()
    press, pull = press_steps(scene), pull_steps(scene)
    if fr.implicit_walls:
        piston = (f"formation: implicit walls: the piston falls at most {fr.piston_step:g} decay lengths a step "
                  f"(its drag is dt a load / {fr.piston_step:g}; the linearized law's landing)")
    else:
        piston = (f"formation: piston dt a load / drag = {fr.piston_step:g} < 1 (fix fiber/wall; its drag is "
                  f"dt a load / {fr.piston_step:g} under every load)")
    landing = [] if scene.contacts.implicit else [
        f"formation: a fiber landing at the free fall speed on one crossing: dt a F_N / zeta_end = "
        f"{landing_ratio(scene):.3g} (stable below 2 even where it lands on a segment end)"]
    return [*(f"formation: {line}" for line in step_lines(fr.dt, lim)), piston, *landing,
            *([f"formation: fast stage under load {fr.fast_load:g} down to z = "
               f"{scene.z_of(fr.fast_until * scene.sheet.phi):.4g} (phi {fr.fast_until * scene.sheet.phi:.4g})"]
              if fr.fast_load else []),
            f"formation: the first press drains in about {drain_steps(scene):.3g} steps "
            "((drag T + sum of segment drags T^2 / 2H) / (load dt), T its fall)",
            f"formation: at most {fr.max_trials} presses of at most {press} steps "
            f"({press // fr.check_steps} checks of {fr.check_steps})",
            *(f"elongation: {line}" for line in step_lines(el.dt, lim)),
            f"elongation: {pull} steps ({pull // el.sample_steps} samples of {el.sample_steps}) "
            f"to strain {el.strain:g}",
            size_line(scene.n_fibers, scene.n_segments,
                      *size_estimate(scene.box, scene.n_segments, scene.pair_cutoff, scene.skin, 1.0))]


# ---- the run ---------------------------------------------------------------------

def run(scene: HandsheetScene, request: Request) -> dict:
    """Formation (load search) then elongation in ``request.out``; writes
    ``summary.json``, ``NAME-formation.csv`` (piston samples of the accepted press),
    ``NAME-tension.csv`` (every sample), ``NAME-curve.csv`` (binned), ``NAME-profile.csv``
    and the plots ``NAME-curve.png``, ``NAME-profile.png``, ``NAME-strain-K.png``."""
    check(not (request.resume or request.np_ > 1), "scene.kind",
          "a handsheet scene runs from Python without checkpoints: no --resume; on several ranks "
          "under `mpirun -np N python -m pyfiberlmp run`, not --np")
    name, comm = scene.scene.name, request.comm
    rank0 = comm is None or comm.Get_rank() == 0
    if rank0:
        results_folder(request.out, name, request.scene_text)
    if comm is not None:
        comm.Barrier()
    with contextlib.chdir(request.out):
        files = RunFiles(Path(), name)
        t0 = time.perf_counter()
        deck = build(scene, files, comm)
        former = Former(scene, files, deck, comm)
        fr, sh = scene.formation, scene.sheet
        fast = former.fast_stage()
        # a fast stage that came to rest short of its height is the search's first rest below
        search = choose_load(former.press, fast, sh.phi, sh.phi_tol, fr.load, fr.factor, fr.max_trials,
                             known=(fr.fast_load, fast.phi) if fast is not None and fast.rested else None)
        rest: Rest = search.state
        t1 = time.perf_counter()
        pull = elongate(scene, files, deck, rest, comm, former.halvings)
        t2 = time.perf_counter()
        if not rank0:
            return {}
        res = report(scene, files, search, rest, pull, dict(formation=t1 - t0, elongation=t2 - t1))
        res["presses"] = former.log
        res["halvings"] = former.halvings
    return write_json(Path(request.out) / "summary.json", res)


# ---- the sweep -------------------------------------------------------------------

def sweep(scene: HandsheetScene, request: Request) -> dict:
    """Every case of ``[sweep]`` with its replicates (:func:`handsheet_sweep.run_cases`)."""
    request.in_one_process("handsheet", sweep=True)
    return run_cases(scene, request, run)


KIND = Kind("handsheet", HandsheetScene, run, sweep, run_length=("elongation", "strain"), limits=limits)
