"""The stability and size checks of a shear scene (:mod:`pyfiberlmp.scenes.shear`): the
limits of its step under its contact scheme (:func:`step_limits`, a :class:`StepLimits`:
stable, monotone and accurate steps, and the step the driver takes when the scene gives
none), LAMMPS's int limits, neighbor bins and the memory estimate, what ``pyfiberlmp
check`` prints (:meth:`ShearLimits.limits`).  The stable steps of the contact law
(:func:`contact_step_limits`), their lines and check (:func:`step_lines`,
:func:`check_step`) and the size estimate (:func:`size_estimate`) serve the star and
handsheet kinds too.  :class:`ShearLimits` is a base of
:class:`pyfiberlmp.scenes.shear.ShearScene` and reads its tables and sizes
(``fibers``, ``suspension``, ``run``, ``contacts``, ``segment_drag``, ``pair_cutoff``,
``skin``, ``longest``, ``n_segments``)."""
from __future__ import annotations

import ctypes
import dataclasses
import functools
import math
import os
from dataclasses import dataclass

import numpy as np

from .._runtime import fibercore
from ..deck import ghost_cutoff
from ..model import excluded_pair_report
from ..tables import check

# LAMMPS's int: step counts of run, dump, thermo, ave/time and the number of bins
MAX_INT = 2**31 - 1
# memory per segment and per ghost copy of one (LAMMPS's bpm/sphere and bond arrays,
# property/atom, fix fiber/stokes's per-atom state, neighbor lists), and per bin
BYTES_PER_SEGMENT = 1000
BYTES_PER_BIN = 8

# The step of a scene that gives none (docs/driver.md "Step choice").  Explicit contacts:
# this fraction of their smallest stable or monotone step, a margin for loads above F0.
EXPLICIT_STEP_FRACTION = 0.5
# Either scheme: in one step the flow moves the two ends of a segment apart by
# gammadot l_seg dt, and the repulsion F0 exp(-a h) changes by a factor e over one decay
# length 1/a; a step that moves a contact by more decay lengths than this jumps over the
# law it should follow.  Implicit contacts have no stable-step limit from the contact
# stiffness, so this accuracy step is theirs.
ACCURACY_DECAY_LENGTHS = 1.0
# Without contacts nothing in the contact law sets the step: the flow's, a rigid fiber
# turning at most at gammadot (Jeffery) by at most 1e-3 rad per step (the driver's
# default before the contact law chose it)
FLOW_STEP = 1e-3


@functools.cache
def spring_step_factor(verdict: int) -> float:
    """The largest dt kt / zeta to which fix fiber/stokes gives a verdict below
    ``verdict`` for the friction spring (1: it warns above, 2: it refuses above; its
    own ``fibercore_spring_step_verdict``, bisected)."""
    f = fibercore().fibercore_spring_step_verdict
    f.argtypes, f.restype = [ctypes.c_double] * 3, ctypes.c_int
    lo, hi = 0.0, 1e6
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid, 1.0, 1.0) < verdict else (lo, mid)
    return lo


def spring_refuse_factor() -> float:
    """The largest dt kt / zeta that fix fiber/stokes accepts for the friction spring."""
    return spring_step_factor(2)


def _physical_memory() -> float:
    """Bytes of memory of this machine (inf where unknown)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return math.inf


def contact_step_limits(radius: float, drag, contacts) -> dict[str, float]:
    """The largest stable ``dt`` of each explicit part of the contact law (the joints are
    implicit, docs/model.md section 4.3; contacts explicit, section 5.4), for a segment of
    radius ``radius`` and drag ``drag`` (a :class:`pyfiberlmp.model.SegmentDrag`):

    - contact repulsion: a segment pushed by the full repulsion F0 at its centre
      (mobility 1/zt_perp) moves less than the two radii b_i + b_j in one step,
      otherwise fibers pass through each other within one step;
    - friction spring: dt kt / zeta at most fix fiber/stokes's own limit, zeta the
      smallest translational drag (zt_par), see ``fix fiber/stokes``'s kt check.

    Whatever ``contacts.scheme``: walls (fix fiber/wall) push with the same law
    explicitly; :func:`step_limits` drops them for implicit segment contacts."""
    if contacts is None:
        return {}
    out = {"contact repulsion (dt F0 / zt_perp < 2 b)": 2 * radius * drag.zt_perp / contacts.F0}
    if contacts.mu_s > 0:
        out[f"the friction spring (dt kt / zt_par <= {spring_refuse_factor():.4g})"] = \
            spring_refuse_factor() * drag.zt_par / contacts.kt
    return out


def monotone_step_limits(drag, contacts) -> dict[str, float]:
    """The largest ``dt`` at which explicit contacts relax without overshoot
    (docs/model.md section 5.4), for a segment of drag ``drag``: a pressed contact's gap
    at the repulsion's scale load F0, dt a F0 / zt_perp <= 1, and a sticking friction
    spring, dt kt / zt_par at most where fix fiber/stokes starts to warn.  Beyond them a
    run goes on (up to :func:`contact_step_limits`), with stick-slip and the contact
    forces depending on the step."""
    if contacts is None:
        return {}
    out = {"monotone contact relaxation (dt a F0 / zt_perp <= 1)": drag.zt_perp / (contacts.a * contacts.F0)}
    if contacts.mu_s > 0:
        out[f"the monotone friction spring (dt kt / zt_par <= {spring_step_factor(1):.4g})"] = \
            spring_step_factor(1) * drag.zt_par / contacts.kt
    return out


def accuracy_step_limits(contacts, shear_rate: float, segment_length: float) -> dict[str, float]:
    """The accuracy step of either scheme (:data:`ACCURACY_DECAY_LENGTHS`): the flow
    moves a segment's ends apart by at most that many decay lengths 1/a of the
    repulsion in one step, ``dt = ACCURACY_DECAY_LENGTHS / (a gammadot l_seg)``."""
    if contacts is None or shear_rate == 0:
        return {}
    return {f"accuracy (gammadot l_seg dt <= {ACCURACY_DECAY_LENGTHS:g} / a: per step the flow moves a "
            "segment's ends apart by at most a decay length of the repulsion)":
            ACCURACY_DECAY_LENGTHS / (contacts.a * shear_rate * segment_length)}


@dataclass(frozen=True)
class StepLimits:
    """The limits of a scene's step under its contact scheme: ``stable`` (beyond them a
    run fails: refused, :func:`contact_step_limits`), ``monotone``
    (:func:`monotone_step_limits`) and ``accuracy`` (:func:`accuracy_step_limits`;
    beyond these it runs, less accurately: ``check`` warns)."""

    scheme: str                      # 'explicit', 'implicit', or '' without contacts
    stable: dict[str, float]
    monotone: dict[str, float]
    accuracy: dict[str, float]

    @property
    def _explicit(self) -> list[float]:
        return [EXPLICIT_STEP_FRACTION * v for v in (*self.stable.values(), *self.monotone.values())]

    @property
    def default(self) -> float:
        """The step of a scene that gives none: :data:`EXPLICIT_STEP_FRACTION` of the
        smallest stable or monotone step, at most the accuracy step (implicit contacts:
        the accuracy step; no contacts: :data:`FLOW_STEP`)."""
        return min(self._explicit + list(self.accuracy.values()), default=FLOW_STEP)

    @property
    def rule(self) -> str:
        """Which limit :attr:`default` comes from, for ``check``."""
        if not self.scheme:
            return "the flow's step"
        if self._explicit and min(self._explicit) <= min(self.accuracy.values(), default=math.inf):
            return f"{EXPLICIT_STEP_FRACTION:g} x the smallest stable or monotone step"
        return "the accuracy step"

    def lines(self, dt: float) -> list[str]:
        """``check``'s line per limit (a warning beyond one), see :func:`step_lines`."""
        return step_lines(dt, {**self.stable, **self.monotone, **self.accuracy})


def step_limits(radius: float, drag, contacts, shear_rate: float, segment_length: float) -> StepLimits:
    """The :class:`StepLimits` of segments of radius ``radius``, drag ``drag`` and
    length ``segment_length`` with ``contacts`` (a :class:`pyfiberlmp.deck.Contacts` or
    None) in a shear flow of rate ``shear_rate``.  Implicit contacts have no stable or
    monotone limit (the forces of the end of the step, the friction spring resolved at
    any step; fix fiber/stokes skips its spring check)."""
    explicit = contacts is not None and not contacts.implicit
    return StepLimits("" if contacts is None else contacts.scheme,
                      contact_step_limits(radius, drag, contacts) if explicit else {},
                      monotone_step_limits(drag, contacts) if explicit else {},
                      accuracy_step_limits(contacts, shear_rate, segment_length))


def whole_steps(dt: float, per: float) -> float:
    """The largest step at most ``dt`` that takes a whole number of steps to ``per``."""
    return per / math.ceil(per / dt - 1e-9)


def step_lines(dt: float, limits: dict[str, float]) -> list[str]:
    """``check``'s line per limit: ``dt <= limit: what``, or one warning line beyond it."""
    return [f"dt {dt:.6g} <= {dt_max:.4g}: {what}" if dt <= dt_max else
            f"warning: dt {dt:.6g} is beyond {dt_max:.4g}: {what}" for what, dt_max in limits.items()]


def check_step(dt: float, limits: dict[str, float], field: str) -> None:
    """ValueError naming ``field`` if ``dt`` exceeds the smallest of ``limits``."""
    if limits:
        what, dt_max = min(limits.items(), key=lambda kv: kv[1])
        check(dt <= dt_max, field, f"{dt} exceeds the stable step {dt_max:.4g} of {what}")


def bin_size(pair_cutoff: float, skin: float) -> float:
    """LAMMPS bins atoms (neighbor lists, sorting) at half the neighbor cutoff."""
    return 0.5 * (pair_cutoff + skin)


def check_sizes(box, n_segments: int, pair_cutoff: float, skin: float, longest: float,
                box_field: str, memory_field: str) -> None:
    """Neighbor bins within LAMMPS's int (else ValueError naming ``box_field``), the memory
    estimate within this machine (``memory_field``), see :func:`size_estimate`."""
    n_bins, memory = size_estimate(box, n_segments, pair_cutoff, skin, longest)
    check(n_bins <= MAX_INT, box_field, f"{tuple(box)} needs {n_bins:.3g} neighbor bins of "
          f"{bin_size(pair_cutoff, skin):.3g} L, over LAMMPS's limit {MAX_INT}")
    have = _physical_memory()
    check(memory <= have, memory_field, f"{n_segments:.3g} segments need about {memory / 1e9:.3g} GB "
          f"(with ghost copies and bins), over this machine's {have / 1e9:.3g} GB: fewer fibers, n_seg or a "
          "smaller box")


def size_estimate(box, n_segments: int, pair_cutoff: float, skin: float, longest: float) -> tuple[float, float]:
    """Neighbor bins and bytes on one rank: LAMMPS bins atoms (neighbor lists, sorting)
    at half the neighbor cutoff (``pair_cutoff``, 0 without contacts, plus ``skin``);
    every segment counts with its ghost copies (ghost shell of the ghost cutoff, about a
    fiber length ``longest``), every bin by its pointer."""
    box = np.asarray(box, float)
    n_bins = float(np.prod([math.ceil(side / bin_size(pair_cutoff, skin)) for side in box]))
    ghost = float(np.prod(box + 2 * ghost_cutoff(longest, skin)) / np.prod(box))
    return n_bins, n_segments * ghost * BYTES_PER_SEGMENT + n_bins * BYTES_PER_BIN


def size_line(n_fibers: int, n_segments: int, n_bins: float, memory: float) -> str:
    return f"{n_fibers} fibers, {n_segments} segments, {n_bins:.3g} bins, about {memory / 1e6:.3g} MB per rank"


class ShearLimits:
    """The checks and limits of a shear scene (a base of ``ShearScene``)."""

    def check_limits(self) -> None:
        """Neighbor bins within LAMMPS's int, memory within this machine, the step in use
        (``run.dt`` or the chosen one) within the stable step and its step counts within
        LAMMPS's (part of ``ShearScene``'s validation)."""
        check_sizes(self.suspension.box, self.n_segments, self._pair_cutoff, self.skin, self.longest,
                    "suspension.box", "suspension")
        check_step(self.dt, self.step_limits().stable, "run.dt")
        try:
            self.stepped_run
        except ValueError as e:
            raise ValueError(f"run.{e}") from None

    @property
    def _pair_cutoff(self) -> float:
        return self.pair_cutoff if self.contacts else 0.0

    @property
    def _sizes(self) -> tuple[float, float]:
        return size_estimate(self.suspension.box, self.n_segments, self._pair_cutoff, self.skin, self.longest)

    @property
    def n_bins(self) -> float:
        return self._sizes[0]

    @property
    def memory_estimate(self) -> float:
        """Bytes on one rank (:func:`size_estimate`)."""
        return self._sizes[1]

    def step_limits(self) -> StepLimits:
        """The limits of the step (:func:`step_limits`) at the scene's shear rate 1: the
        stable and monotone steps for a segment of the mean fiber length, the accuracy
        step for the longest segments (the flow moves their ends apart fastest)."""
        return step_limits(self.fibers.radius, self.segment_drag, self.contacts, 1.0,
                           self.longest / self.fibers.n_seg)

    @property
    def dt(self) -> float:
        """The step in use: ``run.dt``, or :attr:`StepLimits.default` rounded down to a
        whole number of steps per ``run.output_every``."""
        if self.run.dt is not None:
            return self.run.dt
        return whole_steps(self.step_limits().default, self.run.output_every)

    @property
    def stepped_run(self):
        """The ``[run]`` table with the step in use (its step counts checked)."""
        return self.run if self.run.dt is not None else dataclasses.replace(self.run, dt=self.dt)

    def limits(self) -> list[str]:
        """What ``pyfiberlmp check`` reports: the step and its limits, steps, sizes."""
        run, lim = self.stepped_run, self.step_limits()
        scheme = f"{lim.scheme} contacts" if lim.scheme else "no contacts"
        if self.run.dt is None:
            lines = [f"dt {run.dt:.6g} chosen (run.dt not given; {scheme}): {lim.rule} {lim.default:.4g}, "
                     "rounded down to whole steps per output_every"]
        else:
            lines = [f"dt {run.dt:.6g} given (run.dt; {scheme}); without it the driver takes "
                     f"{whole_steps(lim.default, run.output_every):.6g} ({lim.rule})"]
        if lim.scheme == "implicit":
            lines.append("implicit contacts: no stable-step limit from the contact stiffness "
                         "(fix fiber/stokes contacts implicit, order 1)")
        lines += lim.lines(run.dt)
        counts = run.program_counts()
        steps = counts["n_chunks"] * counts["chunk_steps"]
        lines.append(f"{steps} steps ({counts['n_chunks']} outputs of {counts['chunk_steps']}), "
                     f"ending at strain {steps * run.dt:.12g}")
        lines.append(size_line(self.suspension.n_fibers, self.n_segments, *self._sizes))
        if self.contacts is not None:
            # the self-contact pairs the rest shape of a mean-length fiber excludes
            # (docs/model.md section 5.1)
            f = self.fibers.template(1.0)
            angles = f.joint_angles()
            lines.append(excluded_pair_report(f.half_length, f.radius, angles[:, 0], angles[:, 1],
                                              self.contacts.h_cut))
        return lines
