"""The handsheet machinery (the ``handsheet`` kind, :mod:`pyfiberlmp.scenes.handsheet`):
the fibers placed in the cell, pressed under a load found by the load schedule with
interpolation, the cell cut and gripped, and the sheet pulled.  Units and tables are the
scene's (:class:`pyfiberlmp.scenes.handsheet.HandsheetScene`).

**Formation.** ``n_fibers`` fibers (from the target ``phi`` and ``thickness``) are
placed at random without overlap in a cell ``zeta L x zeta L`` (periodic in x, y) and
``2 zeta L`` high, between the screen ``z = 0`` and the piston at the top
(``boundary p p f``).  The piston presses them onto the screen; its velocity is the
plug flow of the fluid.  Once fibers rest on the screen, the fluid passes through them
and their drag holds the piston back: the pile drains at about ``M / (sum of the held
segments' drag)``, so a light load takes long to bring the fibers down from the top of
the cell.  An optional **fast stage** (``formation.fast_load``) therefore presses first
under a heavier load, from the placement until the sheet under the piston reaches
``fast_until x phi`` (still looser than the target); every trial of the search continues
from that state.  The load ``M`` is chosen by a **load schedule with interpolation**: each
trial presses from the rest state of the last trial that stayed below the target band
(first from the fast stage's state) until the piston rests, or until it sinks past the
band's top height (then it is above the band whatever its rest).  The first load is
``load``; the next follows the power law of a network's compression (``log M`` linear in
``log phi``) through the two nearest trials: extrapolated from the rests below (the fast
stage's rest counts), growing by at most ``factor``, or, once a trial overshot,
interpolated between the last load below and the lightest above (:func:`next_load`).
``phi`` of a rest state is the fibers' volume (``pi b^2 L`` each) over the cell below the piston,
``zeta^2 L^2 z_piston``.  Every state is a LAMMPS restart file, so the search and the
stages hand over exact states.

**Elongation.** The piston is held where it rested.  The periodic cell is **cut across
x**, at a plane ``x_c``, and shifted so that the cut lies on its x faces ``x = +/- zeta L / 2``:
every fiber is kept whole on the side of its centroid (unwrapped through the periodic
face), x becomes non-periodic and shrink-wrapped (``boundary m p f``), so contacts
across the cut are gone and the fibers that crossed it stick out as a ragged edge.  The
sheet is homogeneous along x, so ``x_c`` is free: of 64 positions, the one whose grip
planes cross the most segments (on the poorer side) is taken, which a sparse sheet
needs.  The grips are the planes ``x = +/- (zeta L / 2 - grip_inset)`` inside the sheet,
driven at ``+/- u_p``; the gauge length
``zeta L - 2 grip_inset`` must exceed L (no fiber may cross both).  Strain is the grip
distance's relative change; ``T`` (fix fiber/grip ``f_grip[1]``) is reported as
``T / (eta0 u_p L)`` and ``T / (E_Y b^2)``.
"""
from __future__ import annotations

import dataclasses
import math
import time
import typing
from dataclasses import dataclass

import numpy as np

from . import lammps_instance
from .datafile import Box, write_data
from .deck import Deck, Dynamics
from .fibers import joint_table, quat_axes
from .placement import place, segment_gaps
from .results import DUMP_COLUMNS, RunFiles
from .system import CONTACT_ROWS, local_by_id
from .tables import check
from .walls import Grip, Wall

if typing.TYPE_CHECKING:
    from .scenes.handsheet import HandsheetScene

LMP_GLOBAL, LMP_SCALAR, LMP_VECTOR = 0, 0, 1


# ---- placement -------------------------------------------------------------------

def build(scene: HandsheetScene, files: RunFiles, comm=None) -> Deck:
    """Fibers placed at random without overlap between the walls, written as the data
    file (by rank 0 of ``comm``); the deck of both stages (``boundary p p f``)."""
    sc, f = scene.sheet, scene.fibers
    rng = np.random.default_rng(sc.seed)
    half, r = 0.5 * sc.zeta, scene.reach
    # centroids at least a fiber's reach away from screen and piston
    where = Box((-half, -half, r), (half, half, scene.height - r))
    sus = place([f.template()] * scene.n_fibers, where, rng, min_gap=scene.contacts.h_cut)
    placed, jtypes = joint_table(sus.fibers, [f.stiffness] * scene.n_fibers, f.poisson)
    if comm is None or comm.Get_rank() == 0:
        write_data(files.data, placed, Box((-half, -half, 0.0), (half, half, scene.height)), n_bond_types=len(jtypes))
    if comm is not None:
        comm.Barrier()
    skin = scene.skin
    # order 1: the only flows are uniform (plug flow, grips), where the midpoint re-solve of
    # order 2 gains nothing over the first-order contacts, and costs a second solve a step
    dyn = Dynamics(1.0, scene.formation.dt, skin=skin, order=1)
    return Deck(files.data.name, jtypes, dyn, contacts=scene.contacts, boundary="p p f")


def piston_drag(scene: HandsheetScene, load: float) -> float:
    """The drag that keeps ``dt a load / drag = formation.piston_step`` under every load
    (fix fiber/wall's piston is stable below 1, lammps_plugin/doc/fix_fiber_wall.md)."""
    return scene.formation.dt * scene.contacts.a * load / scene.formation.piston_step


def press_steps(scene: HandsheetScene) -> int:
    """The most steps of one press: ``max_time`` in blocks of ``check_steps``."""
    fr = scene.formation
    return max(1, int(round(fr.max_time / (fr.check_steps * fr.dt)))) * fr.check_steps


def grips(scene: HandsheetScene) -> Grip:
    """Grips ``grip_inset`` inside the cut edges, at +/- u_p = b, their points pinned in
    the fibers' implicit step whatever the contacts' scheme: the explicit drive lags its
    path (17% off the study sheet's modulus at dt 0.0025) and, beside implicit contacts,
    opened joints next to the grips at dt 0.01 (docs/model.md 7.4)."""
    half, el = 0.5 * scene.sheet.zeta, scene.elongation
    return Grip("x", -half + el.grip_inset, half - el.grip_inset, scene.fibers.radius, implicit=True)


def pull_steps(scene: HandsheetScene) -> int:
    """Steps of the pull to ``elongation.strain``, whole samples."""
    el, grip = scene.elongation, grips(scene)
    gauge = grip.x2 - grip.x1
    return int(math.ceil(el.strain * gauge / (2 * grip.u_p * el.dt) / el.sample_steps)) * el.sample_steps


# ---- the load search -------------------------------------------------------------

@dataclass(frozen=True)
class LoadSearch:
    """Outcome of :func:`choose_load`: the load, the phi it reached, its state and
    every trial (load, phi) in order."""

    load: float
    phi: float
    state: object
    trials: list[tuple[float, float]]


def next_load(below: list[tuple[float, float]], above: tuple[float, float] | None, phi: float,
              factor: float) -> float:
    """The next load of :func:`choose_load`, from the rests below the band so far (``below``,
    (load, phi) in order) and the lightest press above it (``above``, or None).

    A fiber network's pressure grows as a power of its volume fraction (van Wyk's
    ``P ~ phi^3`` for random rods), so ``log M`` is about linear in ``log phi``: the next load is
    that line through the two nearest points, evaluated at the target.  Without a press above,
    it extrapolates the last two rests below, growing the load by at most ``factor`` (one
    rest below: by ``factor``); between a rest below and a press
    above it interpolates, kept within the middle 80% of the bracket (in log M), so that a
    sheet that does not follow the law still halves the bracket in a few trials."""
    if above is None:
        m2, p2 = below[-1]
        if len(below) < 2 or not (below[-2][0] < m2 and below[-2][1] < p2):
            return m2 * factor
        m1, p1 = below[-2]
        grow = math.log(m2 / m1) / math.log(p2 / p1) * math.log(phi / p2)
        return m2 * math.exp(min(grow, math.log(factor)))
    if not below:
        return above[0] / factor
    (mb, pb), (ma, pa) = below[-1], above
    t = math.log(phi / pb) / math.log(pa / pb) if pa > pb else 0.5
    return mb * (ma / mb) ** min(max(t, 0.1), 0.9)


def choose_load(press, start, phi: float, tol: float, load: float, factor: float, max_trials: int,
                known: tuple[float, float] | None = None) -> LoadSearch:
    """The load schedule with interpolation (see the module docstring).

    ``press(load, state) -> (phi, state)`` presses from ``state`` under ``load`` until
    rest (or, above the band, until it is sure to end there); ``phi(load)`` must grow with
    the load.  The first load is ``load``; the next ones come from :func:`next_load` (the
    power law through the nearest trials, growing by at most ``factor`` before the first
    press above the band), always pressed from the state of the last load below.
    ``known``: (load, phi) of ``start`` if it is a rest below the band (the fast stage's).
    ValueError after ``max_trials``."""
    trials: list[tuple[float, float]] = []
    below, above, below_state = ([known] if known else []), None, start
    for _ in range(max_trials):
        got, state = press(load, below_state)
        trials.append((load, got))
        if abs(got - phi) <= tol:
            return LoadSearch(load, got, state, trials)
        if got < phi:
            below.append((load, got))
            below_state = state
        elif above is None or load < above[0]:
            above = (load, got)
        load = next_load(below, above, phi, factor)
    raise ValueError(f"formation.max_trials: no load of {max_trials} trials pressed the sheet to "
                     f"phi = {phi} +/- {tol}; trials (load, phi): "
                     + ", ".join(f"({m:.4g}, {p:.4g})" for m, p in trials))


# ---- formation -------------------------------------------------------------------

def plane_gaps(x: np.ndarray, quats: np.ndarray, hl: np.ndarray, b: np.ndarray, z: float, above: bool) -> np.ndarray:
    """Surface gap of each segment to the plane at height ``z``, for segments above it
    (``above``) or below: the nearer end of the axis, less the radius."""
    reach = hl * np.abs(quat_axes(quats)[:, 2])
    return (x[:, 2] - reach - z if above else z - x[:, 2] - reach) - b


@dataclass(frozen=True)
class Rest:
    """A pressed state: its restart file, piston height, phi, whether the piston came
    to rest, the time pressed and the closest approach of any segment to screen and
    piston since the placement (over this press and the ones it continues), the samples
    of this press (time, z_piston, v_piston, screen force, piston force) and the
    segments at the end (for the profile)."""

    restart: str
    z_piston: float
    phi: float
    rested: bool
    time: float
    min_gap_screen: float
    min_gap_piston: float
    contacts: int
    samples: np.ndarray
    segments: dict


def vector(lmp, fix: str, i: int) -> float:
    return lmp.extract_fix(fix, LMP_GLOBAL, LMP_VECTOR, i)


def contact_count(lmp, comm=None) -> int:
    """The contacts of all ranks (each pair is listed by one rank)."""
    rows = lmp.numpy.extract_compute("contacts", 2, 2)
    here = 0 if rows is None else int(np.asarray(rows).reshape(-1, 6).shape[0])
    return here if comm is None else comm.allreduce(here)


SEGMENT_FIELDS = ("x", "quat", "d_hl", "radius", "molecule")


def segments_of(lmp, comm=None) -> dict:
    """Every segment's fields, ordered by atom ID (on every rank of ``comm``)."""
    if comm is None:
        return {k: local_by_id(lmp, k) for k in SEGMENT_FIELDS}
    n = lmp.extract_global("nlocal")
    ids = np.concatenate(comm.allgather(np.asarray(lmp.numpy.extract_atom("id"))[:n].copy()))
    order = np.argsort(ids)
    return {k: np.concatenate(comm.allgather(np.asarray(lmp.numpy.extract_atom(k))[:n].copy()))[order]
            for k in SEGMENT_FIELDS}


# a stage halves its step at most this often, and doubles it back after this many spans
MAX_HALVINGS, CALM_BLOCKS = 6, 10
# a piston at rest also carries its load on the fibers to this fraction: a mat that still
# relaxes under a piston nearly at rest (a frictionless one, whose fibers slide) passes part
# of the load to the fluid (the study's frictionless sheet: speed 4e-6 of its free fall,
# push 0.9865 of the load)
REST_PUSH = 0.01
# the stops a smaller step cures: fix fiber/stokes' joint opened in one step, and fix
# fiber/wall's segment axis through a plane (a landing overshot by the walls' linearized law)
STEP_STOPS = ("opened by", "passed the plane")


class Spans:
    """Runs a stage in spans of time at the step ``dt``, halving it where fix fiber/stokes
    stops because a joint opened in one step (a segment turned too far) or fix fiber/wall
    because a segment's axis went through its plane (STEP_STOPS): the span is
    run again from the state :meth:`keep` stored last (a restart file), at half the
    step, down to ``dt / 2**MAX_HALVINGS``; ``CALM_BLOCKS`` spans without a stop double
    it again, up to ``dt``.  The stage's physics holds no step (the piston's drag, the
    grips' speed), so a smaller step only resolves the same motion more finely.
    ``reopen(restart, dt)`` gives a LAMMPS instance continuing from ``restart`` (first
    ``start``, the state ``lmp`` began from).  On
    several ranks the stop is one rank's (the fix stops on the rank that holds the fiber
    or segment), so there it ends the run.  ``halvings`` logs every span run again."""

    def __init__(self, lmp, dt: float, reopen, stem: str, comm, halvings: list, start: str | None = None):
        self.lmp, self.dt0, self.dt, self.reopen, self.stem, self.comm = lmp, dt, dt, reopen, stem, comm
        self.halvings, self.last, self.kept, self.calm, self.fresh = halvings, start, 0, 0, True

    def run(self, steps: int) -> float:
        """Runs ``steps`` steps of ``dt`` (more of a halved step); the time run."""
        while True:
            n = int(round(steps * self.dt0 / self.dt))
            try:
                self.lmp.command(f"run {n} {'' if self.fresh else 'pre no '}post no")
            except Exception as e:    # noqa: BLE001 - LAMMPS raises a bare Exception
                if (not any(m in str(e) for m in STEP_STOPS) or self.comm is not None
                        or self.dt <= self.dt0 / 2**MAX_HALVINGS):
                    raise
                self.lmp.close()
                self.dt, self.calm, self.fresh = 0.5 * self.dt, 0, True
                self.halvings.append(dict(stage=self.stem, dt=self.dt, error=str(e).split("\n")[0]))
                self.lmp = self.reopen(self.last, self.dt)
                continue
            self.fresh = False
            return n * self.dt

    def keep(self) -> None:
        """Stores the state the next span starts from (and may double the step)."""
        self.last = f"{self.stem}.span-{self.kept % 2}.restart"
        self.kept += 1
        # write_restart sorts the atoms anew: the next run sets the fixes up again
        self.lmp.command(f"write_restart {self.last}")
        self.fresh = True
        self.calm += 1
        if self.calm >= CALM_BLOCKS and self.dt < self.dt0:
            self.dt, self.calm = 2 * self.dt, 0
            self.lmp.command(f"timestep {self.dt!r}")

    def close(self) -> None:
        self.lmp.close()

PRESS_THERMO = "thermo_style custom step f_piston[1] f_piston[2] f_piston[3] f_screen[3]"


class Former:
    """Presses the scene's fibers in the current folder: :meth:`press` is the ``press``
    of :func:`choose_load`; its states are :class:`Rest`, or None for the placed
    suspension.  ``log`` lists every press.  ``comm``: the MPI ranks that run LAMMPS
    together (every rank makes the same calls)."""

    def __init__(self, scene: HandsheetScene, files: RunFiles, deck: Deck, comm=None):
        self.scene, self.files, self.deck, self.comm = scene, files, deck, comm
        self.trial = 0
        self.log: list[dict] = []     # every press: load, phi, rested, time, restart
        self.halvings: list[dict] = []    # every span run again at a smaller step (:class:`Spans`)

    def walls(self, z_piston: float, load: float) -> list[str]:
        c, fr = self.scene.contacts, self.scene.formation
        iw = fr.implicit_walls
        return [Wall("zlo", 0.0, c, fr.wall_friction, implicit=iw).command("screen"),
                Wall("zhi", z_piston, c, fr.wall_friction, load, piston_drag(self.scene, load), iw).command("piston")]

    def press(self, load: float, state: Rest | None) -> tuple[float, Rest]:
        """Press from ``state`` (None: the placement) under ``load`` until the piston rests,
        or until it passes the band's top (``phi + phi_tol``): under a constant load the
        piston only sinks further, so that press is above the band whatever its rest, and
        the time to rest is saved."""
        sh = self.scene.sheet
        rest = self._press(load, state, None, self.scene.z_of(sh.phi + sh.phi_tol))
        return rest.phi, rest

    def fast_stage(self) -> Rest | None:
        """The fast stage of the schedule (module docstring): from the placement under
        ``formation.fast_load`` until the piston is down to ``fast_until x phi`` (or rests
        there earlier); None without a fast stage."""
        sc, fr = self.scene, self.scene.formation
        if fr.fast_load == 0:
            return None
        rest = self._press(fr.fast_load, None, sc.z_of(fr.fast_until * sc.sheet.phi))
        check(rest.phi < sc.sheet.phi - sc.sheet.phi_tol, "formation.fast_load",
              f"the fast stage pressed the sheet to phi = {rest.phi:.4g}, already above the target band: "
              "lower fast_load or fast_until")
        return rest

    def _open(self, restart: str | None, z_piston: float, load: float, dt: float):
        """A LAMMPS instance pressing from ``restart`` (None: the placement) at step ``dt``."""
        stem = f"{self.files.name}.formation-{self.trial}"
        again = sum(h["stage"] == stem for h in self.halvings)
        lmp = lammps_instance("-log", f"{stem}{f'.{again}' if again else ''}.log", "-screen", "none", "-nocite",
                              comm=self.comm)
        # the log follows the piston: height, speed, push, and the screen's force
        lmp.commands_list(self.deck.setup_commands(restart, forces=self.walls(z_piston, load))
                          + [CONTACT_ROWS, PRESS_THERMO, "thermo_modify norm no", f"timestep {dt!r}"])
        return lmp

    def _press(self, load: float, state: Rest | None, down_to: float | None, below: float | None = None) -> Rest:
        """A press until the piston rests or, with ``down_to``, reaches that height, or,
        with ``below``, passes below that height, in :class:`Spans` of ``check_steps``."""
        sc, fr = self.scene, self.scene.formation
        self.trial += 1
        z0 = sc.height if state is None else state.z_piston
        t = 0.0 if state is None else state.time
        free_fall = load / piston_drag(sc, load)
        samples, rested, reached, over = [], False, False, False
        lo_s, lo_p = (math.inf, math.inf) if state is None else (state.min_gap_screen, state.min_gap_piston)
        end = t + press_steps(sc) * fr.dt
        wall = time.perf_counter()
        start = None if state is None else state.restart
        spans = Spans(self._open(start, z0, load, fr.dt), fr.dt, lambda r, dt: self._open(r, z0, load, dt),
                      f"{self.files.name}.formation-{self.trial}", self.comm, self.halvings, start)
        try:
            while t < end - 0.5 * spans.dt:
                t += spans.run(fr.check_steps)
                lmp = spans.lmp
                zp, vp = vector(lmp, "piston", 0), vector(lmp, "piston", 1)
                seg = segments_of(lmp, self.comm)
                lo_s = min(lo_s, float(plane_gaps(seg["x"], seg["quat"], seg["d_hl"], seg["radius"], 0.0, True).min()))
                lo_p = min(lo_p, float(plane_gaps(seg["x"], seg["quat"], seg["d_hl"], seg["radius"], zp, False).min()))
                samples.append((t, zp, vp, vector(lmp, "screen", 2), vector(lmp, "piston", 2), spans.dt))
                if abs(vp) < fr.rest * free_fall and abs(samples[-1][4] - load) < REST_PUSH * load:
                    rested = True
                    break
                reached = down_to is not None and zp <= down_to
                over = below is not None and zp < below
                if reached or over:
                    break
                spans.keep()
            # a press that did not rest has no phi of its own: the search needs rest states
            check(rested or reached or over, "formation.max_time",
                  f"the piston did not rest within {fr.max_time} under load {load} "
                  f"(speed {vp:.3g} at z = {zp:.4g}, {t:.4g} so far; the pile drains at load / sum of the "
                  "segments' drag): raise max_time or load; earlier presses (load, phi): "
                  + (", ".join(f"({e['load']:.4g}, {e['phi']:.4g})" for e in self.log) or "none"))
            restart = f"{self.files.name}.formation-{self.trial}.restart"
            lmp.command(f"write_restart {restart}")
            rest = Rest(restart, zp, sc.phi_of(zp), rested, t, lo_s, lo_p, contact_count(lmp, self.comm),
                        np.array(samples), seg)
        finally:
            spans.close()
        # each block is check_steps of fr.dt in time, at the step it ran with
        steps = int(sum(round(fr.check_steps * fr.dt / d) for d in rest.samples[:, 5]))
        self.log.append(dict(load=load, phi=rest.phi, rested=rested, over=over, time=t, z_piston=zp,
                             restart=restart, start=None if state is None else state.restart,
                             fast=down_to is not None, wall_seconds=time.perf_counter() - wall, steps=steps))
        return rest


# ---- elongation ------------------------------------------------------------------

CUT_OFFSETS = 64     # positions tried for the cut along the periodic x


CUT_COMMANDS = [
    # each fiber's centroid of the unwrapped x, on each of its atoms
    "compute cut_fiber all chunk/atom molecule",
    "compute cut_atom all property/atom xu quatw quati quatj quatk",
    "variable cut_one atom 1",
    "compute cut_sums all reduce/chunk cut_fiber sum c_cut_atom[1] v_cut_one",
    "compute cut_spread all chunk/spread/atom cut_fiber c_cut_sums[*]",
    "variable cut_centre atom c_cut_spread[1]/c_cut_spread[2]",
    # the reach of a segment along x: l |p_x|, p = R(q) e_z
    "variable cut_reach atom abs(2*d_hl*(c_cut_atom[3]*c_cut_atom[5]+c_cut_atom[2]*c_cut_atom[4]))",
]


def cut_cell(lmp, width: float, planes: tuple[float, float], comm=None) -> tuple[float, int]:
    """Cut the periodic cell across x: every fiber whole on the side of its centroid
    (unwrapped with its image flags), x non-periodic and shrink-wrapped.  The sheet is
    homogeneous along the periodic x, so where the cut lies is free: of ``CUT_OFFSETS``
    equally spaced positions x_c, the one whose grip ``planes`` (relative to the cut)
    cross the most segments on the side with fewer, among those with the fewest
    clashes (:func:`grip_clashes`); the sheet is shifted by -x_c, so
    the cut lies on the old box faces.  Returns x_c and that number of segments.  LAMMPS
    commands and atom-style variables do the work, so any number of ranks (``comm``:
    theirs, to sum the counts) cuts the same way."""
    w = repr(float(width))
    lmp.commands_list(CUT_COMMANDS + [
        "variable cut_xc equal 0.0",
        f"variable cut_x atom c_cut_atom[1]-v_cut_xc-{w}*floor((v_cut_centre-v_cut_xc)/{w}+0.5)",
        *(f"variable cut_cross{k} atom (v_cut_x-v_cut_reach<{p!r})&&(v_cut_x+v_cut_reach>{p!r})"
          for k, p in enumerate(planes)),
        "run 0 post no"])    # initializes the computes
    n = lmp.extract_global("nlocal")

    def crossed(k: int) -> int:
        here = int(round(float(np.sum(np.asarray(lmp.numpy.extract_variable(f"cut_cross{k}", "all", 1))[:n]))))
        return here if comm is None else comm.allreduce(here)

    seg = segments_of(lmp, comm)
    ids = np.asarray(lmp.numpy.extract_atom("id"))[:n].copy()
    everywhere = (lambda a: a) if comm is None else (lambda a: np.concatenate(comm.allgather(a)))
    order = np.argsort(everywhere(ids))
    best = (-math.inf, -1, 0.0)
    for xc in np.arange(CUT_OFFSETS) * width / CUT_OFFSETS:
        lmp.command(f"variable cut_xc equal {float(xc)!r}")
        count = min(crossed(k) for k in range(len(planes)))
        cut_x = everywhere(np.asarray(lmp.numpy.extract_variable("cut_x", "all", 1))[:n].copy())[order]
        clashes = grip_clashes(cut_x, seg, planes, width)
        if (-clashes, count) > best[:2]:
            best = (-clashes, count, float(xc))
    best = best[1:]
    # the cut positions, stored by a run's setup while the x image flags hold, are set
    # once x is no longer periodic (change_box would wrap them back into the old box)
    lmp.commands_list([f"variable cut_xc equal {best[1]!r}", "fix cut_store all store/state 0 v_cut_x",
                       "run 0 post no", "change_box all boundary m p f", "variable cut_new atom f_cut_store",
                       "set group all x v_cut_new", "set group all image 0 NULL NULL", "unfix cut_store",
                       *(f"variable {v} delete" for v in ("cut_xc", "cut_x", "cut_reach", "cut_one", "cut_centre",
                                                          "cut_new",
                                                          *(f"cut_cross{k}" for k in range(len(planes))))),
                       *(f"uncompute {c}" for c in ("cut_spread", "cut_sums", "cut_atom", "cut_fiber"))])
    return best[1], best[0]


def grip_clashes(cut_x: np.ndarray, seg: dict, planes: tuple[float, float], width: float) -> int:
    """Pairs of segments of different fibers gripped at one plane (at x ``cut_x`` after
    the cut) that overlap: the grips pin both, so neither can move off the other, and
    as the fibers turn about their gripped points during the pull the overlap only grows
    (the study-size sheet pressed under load 61.9 had 5 to 27 such pairs a plane, up to 0.6
    radii deep, and the pull crushed one to 1.4 radii).  This holds every pair whose
    gripped points are closer than the sum of their radii.  y is periodic (``width``)."""
    p = quat_axes(seg["quat"])
    reach = seg["d_hl"] * np.abs(p[:, 0])
    centre = np.column_stack([cut_x, seg["x"][:, 1], seg["x"][:, 2]])
    out = 0
    for plane in planes:
        on = np.nonzero((cut_x - reach < plane) & (plane < cut_x + reach))[0]
        i, j = (on[k] for k in np.triu_indices(len(on), 1))
        r = centre[i] - centre[j]
        r[:, 1] -= width * np.round(r[:, 1] / width)
        gap = segment_gaps(r, p[i], seg["d_hl"][i], seg["radius"][i], np.zeros(3), p[j], seg["d_hl"][j],
                           seg["radius"][j])
        out += int(np.sum((gap < 0) & (seg["molecule"][i] != seg["molecule"][j])))
    return out


@dataclass(frozen=True)
class Pull:
    strain: np.ndarray
    tension: np.ndarray
    contacts: np.ndarray
    snapshots: list[tuple[float, str]]
    gauge: float
    restart: str
    cut_x: float


def elongate(scene: HandsheetScene, files: RunFiles, deck: Deck, rest: Rest, comm=None,
             halvings: list | None = None) -> Pull:
    """The tensile test from the formed state: piston held at its rest height, cell cut,
    grips driven at +/- u_p; samples of strain, T and the contact count, each sample a
    span of :class:`Spans` (its halvings go to ``halvings``; ``comm``: as
    :class:`Former`'s)."""
    el, s, c = scene.elongation, scene.sheet, scene.contacts
    grip = grips(scene)
    gauge = grip.x2 - grip.x1
    fr = scene.formation
    forces = [Wall("zlo", 0.0, c, fr.wall_friction, implicit=fr.implicit_walls).command("screen"),
              Wall("zhi", rest.z_piston, c, fr.wall_friction, implicit=fr.implicit_walls).command("piston")]
    steps = pull_steps(scene)
    n_samples = steps // el.sample_steps
    shots = sorted({int(round(k)) for k in np.linspace(0, n_samples, el.snapshots)}) if el.snapshots else []
    strain, tension, contacts, pictures = [0.0], [], [], []
    halvings = [] if halvings is None else halvings
    stem = f"{files.name}.elongation"
    opened = []

    def instance():
        opened.append(lammps_instance("-log", f"{stem}{f'.{len(opened)}' if opened else ''}.log", "-screen", "none",
                                      "-nocite", comm=comm))
        return opened[-1]

    pulled = dataclasses.replace(deck, dynamics=dataclasses.replace(deck.dynamics, dt=el.dt))

    def reopen(restart: str, dt: float):
        """From a state of the pull: cut, and gripped (the grips' state is in the file)."""
        lmp = instance()
        lmp.commands_list(pulled.setup_commands(restart, forces=forces + [grip.command("grip")])
                          + [CONTACT_ROWS, f"timestep {dt!r}"])
        return lmp

    lmp = instance()
    dump = f"write_dump all custom {{}} {' '.join(DUMP_COLUMNS)} modify sort id format float %.17g"
    spans = None
    try:
        cmds = pulled.setup_commands(rest.restart, forces=forces)
        lmp.commands_list(cmds + [CONTACT_ROWS])
        # LAMMPS changes no box before the fixes took their restart state (at the first run);
        # the grips take their segments at their first run, so they come after the cut, and
        # the integrator again after them
        lmp.command("run 0 post no")
        cut_x, gripped = cut_cell(lmp, s.zeta, (grip.x1, grip.x2), comm)
        # fix fiber/grip stops on it too, but the scene can say which field to change
        check(gripped > 0, "elongation.grip_inset",
              f"wherever the sheet is cut, a grip plane at +/-{grip.x2:.4g} from the middle crosses no segment "
              "(a sparse sheet: more fibers, another seed or another inset)")
        lmp.commands_list(["unfix dyn", grip.command("grip"), cmds[-1]])
        lmp.command("run 0 post no")
        tension.append(vector(lmp, "grip", 0))
        contacts.append(contact_count(lmp, comm))
        spans = Spans(lmp, el.dt, reopen, stem, comm, halvings)
        for k in range(n_samples + 1):
            if k in shots:
                name = f"{files.name}.strain-{len(pictures)}.dump"
                spans.lmp.command(dump.format(name))
                pictures.append((strain[-1], name))
            if k == n_samples:
                break
            spans.keep()
            spans.run(el.sample_steps)
            lmp = spans.lmp
            strain.append((vector(lmp, "grip", 3) - gauge) / gauge)
            tension.append(vector(lmp, "grip", 0))
            contacts.append(contact_count(lmp, comm))
        restart = f"{files.name}.elongation.restart"
        spans.lmp.command(f"write_restart {restart}")
    finally:
        for one in opened:
            one.close()
    return Pull(np.array(strain), np.array(tension), np.array(contacts), pictures, gauge, restart, cut_x)
