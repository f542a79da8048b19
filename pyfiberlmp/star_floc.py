"""Star test floc (docs/model.md section 7): five straight fibers woven into a small
pentagram in the plane of shear, sheared until a given strain; the floc is intact
if the five fibers' contact graph stays connected and no fiber's centre leaves the
floc's centre by more than L.  Reduced units: L = 1, eta0 = 1, gammadot = 1, so
``S_eff = E_Y I``.

Weave: fiber k lies along the line ``x = r0 n_k + t d_k`` (d_k at 72 k degrees,
n_k its in-plane normal), so the five lines cross pairwise at ten distinct points,
four on each fiber (t = +-r0 tan 36 deg, +-r0 tan 72 deg).  Along each fiber the
crossings alternate over / under (possible for any line arrangement; the parity
is checked), heights +-(b + gap0/2).  Out of the plane each fiber takes the
discrete minimum-bending shape through its four crossing heights (a small
quadratic program); being straight at rest, it presses on its partners with the
constraint forces of that program, a pre-load proportional to E_Y I.
"""
from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from .datafile import Box
from .deck import Contacts, Dynamics
from .fibers import Fiber, JointType, unwrap_chains
from .model import SegmentDrag
from .placement import cluster_sizes
from .system import FiberSystem, box_edges
from . import tables
from .tables import check

N_FIBERS = 5


@dataclass(frozen=True)
class StarFloc:
    """One star-floc run.  The contact law (pair_style fiber/contact) is given in
    units of b and of the floc's mean initial pre-load F_pre: the repulsion is F_pre
    at gap ``rest_gap b`` and decays over ``decay b``; a sticking contact stretches
    by ``slack b`` under F_pre.  The time step keeps the explicit contact relaxation
    factors ``dt k mobility`` (k = F_N / decay length, or kt) at ``stability`` for
    F_N the larger of the largest pre-load and the viscous scale ``eta gammadot L^2``."""

    stiffness: float                 # S_eff = E_Y I / (eta0 gammadot L^4)
    mu_s: float
    mu_k: float | None = None        # default mu_s
    n_seg: int = 7
    aspect_ratio: float = 56.0
    weave_radius: float = 0.08       # r0, in L: outer crossings at t = +-3.08 r0
    rest_gap: float = 0.5
    decay: float = 0.3
    h_cut: float = 2.2
    slack: float = 0.3
    stability: float = 1.0
    strain: float = 100.0
    sample_strain: float = 0.5
    box: float = 4.0

    def __post_init__(self) -> None:
        # a scene's [floc] table is this dataclass
        def check(ok: bool, name: str, msg: str) -> None:
            tables.check(ok, name, f"{msg}, got {getattr(self, name)}")

        check(self.stiffness > 0, "stiffness", "must be > 0")
        check(self.mu_s >= 0, "mu_s", "must be >= 0")
        check(0 <= self.kinetic <= self.mu_s, "mu_k", "must be in [0, mu_s]")
        # fewer segments leave the minimum-bending program through four crossings singular
        check(self.n_seg >= 5, "n_seg", "must be >= 5 for the weave")
        check(self.aspect_ratio > self.n_seg, "aspect_ratio", "must exceed n_seg (segments longer than thick)")
        check(0 < 3.1 * self.weave_radius < 0.45, "weave_radius", "must put the crossings inside the fibers "
              "(0 < 3.1 r0 < 0.45)")
        check(self.rest_gap >= 0, "rest_gap", "must be >= 0 (the weave must not overlap)")
        check(self.decay > 0, "decay", "must be > 0")
        check(self.h_cut > self.rest_gap + 5 * self.decay, "h_cut",
              "must exceed rest_gap + 5 decay (negligible force jump at the cutoff)")
        check(self.slack > 0, "slack", "must be > 0")
        check(0 < self.stability <= 1, "stability", "must be in (0, 1] (explicit contact springs)")
        check(self.strain > 0, "strain", "must be > 0")
        check(0 < self.sample_strain <= self.strain, "sample_strain", "must be in (0, strain]")
        check(self.box > 2, "box", "must exceed 2 L (the floc, 1 L across, must not reach its periodic images)")

    @property
    def kinetic(self) -> float:
        return self.mu_s if self.mu_k is None else self.mu_k

    @property
    def radius(self) -> float:
        return 1.0 / (2 * self.aspect_ratio)

    @property
    def half_length(self) -> float:
        return 1.0 / (2 * self.n_seg)


@dataclass(frozen=True)
class Weave:
    """The woven configuration: fibers, and the crossing forces of the minimum-bending
    shapes (the pre-load, one value per crossing and fiber)."""

    fibers: list[Fiber]
    preload: np.ndarray


def crossings(r0: float) -> np.ndarray:
    """t[k, j]: position along line k where it crosses line j (nan on the diagonal)."""
    phi = np.radians(72.0 * np.arange(N_FIBERS))
    d = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    n = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    t = np.full((N_FIBERS, N_FIBERS), np.nan)
    for k, j in itertools.permutations(range(N_FIBERS), 2):
        t[k, j] = r0 * (1.0 - n[j] @ n[k]) / (n[j] @ d[k])
    return t


def over_under(t: np.ndarray) -> np.ndarray:
    """+1 where fiber k passes over fiber j, -1 under: alternating along every fiber."""
    rank = np.argsort(np.argsort(np.nan_to_num(t, nan=np.inf), axis=1), axis=1)
    for parity in itertools.product((0, 1), repeat=N_FIBERS):
        side = np.where((rank + np.array(parity)[:, None]) % 2 == 0, 1, -1)
        np.fill_diagonal(side, 0)
        if np.array_equal(side, -side.T):
            return side
    raise ValueError("no alternating weave for this arrangement")


def min_bending_heights(t_c: np.ndarray, z_c: np.ndarray, joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint heights z minimising sum (second differences of z)^2 with the chord
    heights at ``t_c`` equal to ``z_c``; and the multipliers (crossing forces up
    to the factor k_b / (2l)^2 of the bending energy)."""
    m = len(joints)
    D = np.diff(np.eye(m), 2, axis=0)
    A = np.zeros((len(t_c), m))
    for r, tc in enumerate(t_c):
        j = int(np.clip(np.searchsorted(joints, tc) - 1, 0, m - 2))
        w = (tc - joints[j]) / (joints[j + 1] - joints[j])
        A[r, j], A[r, j + 1] = 1.0 - w, w
    kkt = np.block([[2 * D.T @ D, A.T], [A, np.zeros((len(t_c), len(t_c)))]])
    sol = np.linalg.solve(kkt, np.concatenate([np.zeros(m), z_c]))
    return sol[:m], sol[m:]


def _bent_fiber(t_c: np.ndarray, z_c: np.ndarray, n_seg: int, l: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint positions along the line, joint heights and crossing multipliers of the
    minimum-bending shape, with every segment's chord 2l long."""
    seg = np.full(n_seg, 2 * l)               # horizontal extent of each segment
    for _ in range(20):
        joints = np.concatenate([[0.0], np.cumsum(seg)])
        joints -= 0.5 * joints[-1]
        z, lam = min_bending_heights(t_c, z_c, joints)
        seg = np.sqrt((2 * l) ** 2 - np.diff(z) ** 2)
    return joints, z, lam


def weave(c: StarFloc) -> Weave:
    l, b = c.half_length, c.radius
    t = crossings(c.weave_radius)
    side = over_under(t)
    phi = np.radians(72.0 * np.arange(N_FIBERS))
    u = np.stack([np.cos(phi), np.sin(phi), np.zeros(N_FIBERS)], axis=1)
    others = [[j for j in range(N_FIBERS) if j != k] for k in range(N_FIBERS)]
    sep = np.full((N_FIBERS, N_FIBERS), 2 * b + c.rest_gap * b)   # vertical separation at each crossing
    for _ in range(30):
        # tilted axes pass closer than their vertical separation: widen it until the
        # shortest distance of every crossing pair of axes is 2b + rest_gap b
        shapes = [_bent_fiber(t[k, others[k]], 0.5 * sep[k, others[k]] * side[k, others[k]], c.n_seg, l)
                  for k in range(N_FIBERS)]
        slope = np.zeros((N_FIBERS, N_FIBERS))
        for k, (joints, z, _) in enumerate(shapes):
            for j in others[k]:
                i = int(np.clip(np.searchsorted(joints, t[k, j]) - 1, 0, c.n_seg - 1))
                slope[k, j] = (z[i + 1] - z[i]) / (joints[i + 1] - joints[i])
        for k, j in itertools.permutations(range(N_FIBERS), 2):
            dk, dj = u[k] + [0, 0, slope[k, j]], u[j] + [0, 0, slope[j, k]]
            sep[k, j] = (2 * b + c.rest_gap * b) * np.linalg.norm(np.cross(dk, dj)) / abs(np.cross(u[k], u[j])[2])
    kb = c.stiffness / (2 * l)
    fibers, preload = [], []
    for k, (joints, z, lam) in enumerate(shapes):
        # bending energy (kb/2) sum theta^2, theta = second difference / (2l)
        preload.append(np.abs(lam) * kb / (2 * (2 * l) ** 2))
        normal = np.array([-u[k, 1], u[k, 0], 0.0])
        pts = c.weave_radius * normal + joints[:, None] * u[k] + z[:, None] * np.array([0.0, 0.0, 1.0])
        p = np.diff(pts, axis=0)
        p /= np.linalg.norm(p, axis=1)[:, None]
        # body x = the in-plane normal for every segment: the joints bend about it, no twist
        m = np.broadcast_to(normal, p.shape)
        frames = Rotation.from_matrix(np.stack([m, np.cross(p, m), p], axis=2))
        fibers.append(Fiber(0.5 * (pts[1:] + pts[:-1]), frames.as_quat(scalar_first=True),
                            np.full(c.n_seg, l), np.full(c.n_seg, b)))
    return Weave(fibers, np.array(preload))


@dataclass(frozen=True)
class FlocRun:
    """Samples every ``sample_strain``: strain, whether the contact graph is
    connected, largest distance of a fiber centre from the floc centre."""

    strain: np.ndarray
    connected: np.ndarray
    spread: np.ndarray
    n_contacts: np.ndarray

    @property
    def intact(self) -> bool:
        return bool(np.all(self.connected) and np.all(self.spread <= 1.0))

    @property
    def breakup_strain(self) -> float | None:
        bad = np.flatnonzero(~self.connected | (self.spread > 1.0))
        return float(self.strain[bad[0]]) if bad.size else None


def _mobility(c: StarFloc) -> float:
    """Velocity per unit force at the end of one free segment, 1/zt_par + l^2/zr_perp:
    an upper bound for a contact point of a chain (within one step the joints act
    as hinges; the implicit bending torques barely stiffen them)."""
    d = SegmentDrag.of(1.0, c.half_length, c.radius)
    return 1.0 / d.zt_par + c.half_length**2 / d.zr_perp


def time_step(c: StarFloc, w: Weave) -> float:
    """dt k mobility = stability for the stiffer of the normal (F_N / (decay b)) and
    tangential (F_pre / (slack b), F_pre <= F_N) springs."""
    force = max(float(w.preload.max()), 1.0)     # 1 = eta0 gammadot L^2
    return c.stability * c.radius * min(c.decay, c.slack) / (_mobility(c) * force)


def contact_law(c: StarFloc, w: Weave) -> Contacts:
    """pair fiber/contact's law from the floc's units: b and the mean pre-load F_pre."""
    b = c.radius
    f_pre = float(w.preload.mean())
    return Contacts(F0=f_pre * math.exp(c.rest_gap / c.decay), a=1.0 / (c.decay * b), h_cut=c.h_cut * b,
                    mu_s=c.mu_s, mu_k=c.kinetic, kt=f_pre / (c.slack * b) if c.mu_s > 0 else 0.0)


def schedule(c: StarFloc, dt: float) -> tuple[int, int]:
    """Steps per sample (``sample_strain`` at step ``dt``) and the number of samples after
    the first: the run reaches at least ``strain`` unless the floc breaks up first."""
    steps = max(1, round(c.sample_strain / dt))
    return steps, int(math.ceil(c.strain / (steps * dt)))


def setup(folder: str | Path, c: StarFloc) -> FiberSystem:
    """The woven floc in LAMMPS, in shear, with its contact rows (fiber/contacts/local)."""
    w = weave(c)
    b = c.radius
    contacts = contact_law(c, w)
    skin = 2 * b
    dyn = Dynamics(eta=1.0, dt=time_step(c, w), shear_rate=1.0, skin=skin)
    h = 0.5 * c.box
    return FiberSystem(folder, w.fibers, [JointType.from_modulus(c.stiffness, c.half_length)], dyn,
                       Box((-h,) * 3, (h,) * 3, (0.0, 0.0, 0.0)), contacts=contacts)


def run(folder: str | Path, c: StarFloc) -> FlocRun:
    """Shear the floc to ``c.strain``; stop early once it has broken up."""
    fs = setup(folder, c)
    dt = fs.lmp.extract_global("dt")
    steps, n_samples = schedule(c, dt)
    samples = []
    try:
        fs.evaluate()
        for k in range(n_samples + 1):
            if k:
                fs.run(steps)
            samples.append((k * steps * dt, *floc_state(fs, c.n_seg)))
            if not samples[-1][1] or samples[-1][2] > 1.0:
                break
    finally:
        fs.close()
    s, conn, spread, n = (np.array(v) for v in zip(*samples))
    return FlocRun(s, conn.astype(bool), spread, n.astype(int))


def floc_state(fs: FiberSystem, n_seg: int) -> tuple[bool, float, int]:
    """Contact graph connected, largest centre distance from the floc centre, fiber-fiber contacts."""
    # the floc drifts with the flow through the periodic (sheared) box: whole
    # fibers, and fiber centres taken as the images nearest the first fiber's
    h = box_edges(fs.lmp)
    x = unwrap_chains(fs.state()[0], np.repeat(np.arange(N_FIBERS), n_seg), h)
    centres = x.reshape(N_FIBERS, n_seg, 3).mean(axis=1)
    d = centres - centres[0]
    centres = centres[0] + d - np.round(d @ np.linalg.inv(h).T) @ h.T
    spread = float(np.linalg.norm(centres - centres.mean(axis=0), axis=1).max())
    rows = fs.contact_rows()
    fib = (rows[:, :2].astype(int) - 1) // n_seg
    between = fib[fib[:, 0] != fib[:, 1]]
    return len(cluster_sizes(N_FIBERS, between)) == 1, spread, len(between)


@dataclass(frozen=True)
class Bisection:
    """Search for mu_crit: intact at ``mu_high`` is expected, dispersed at ``mu_low``;
    the upper end doubles up to ``doublings`` times until the floc holds, then the
    bracket halves ``iterations`` times."""

    mu_low: float = 0.0
    mu_high: float = 2.0
    iterations: int = 5
    doublings: int = 4

    def __post_init__(self) -> None:
        check(0 <= self.mu_low < self.mu_high, "mu_high",
              f"need 0 <= mu_low < mu_high, got {self.mu_low}, {self.mu_high}")
        check(1 <= self.iterations <= 30, "iterations", f"must be in [1, 30], got {self.iterations}")
        check(0 <= self.doublings <= 10, "doublings", f"must be in [0, 10], got {self.doublings}")


@dataclass(frozen=True)
class MuCrit:
    """Outcome of :func:`mu_crit`: ``low`` the largest mu_s seen dispersed, ``high`` the
    smallest seen intact; ``low`` is None if the floc held at ``mu_low`` already, ``high``
    None if it came apart up to the largest upper end.  ``trials``: (mu_s, intact) in
    the order run."""

    low: float | None
    high: float | None
    trials: tuple[tuple[float, bool], ...]

    @property
    def estimate(self) -> float | None:
        return None if self.low is None or self.high is None else 0.5 * (self.low + self.high)


def mu_crit(intact: Callable[[float], bool], b: Bisection) -> MuCrit:
    """Bracket the critical static friction of ``intact(mu_s)`` (assumed monotone:
    dispersed below mu_crit, intact above)."""
    trials: list[tuple[float, bool]] = []

    def trial(mu: float) -> bool:
        trials.append((mu, bool(intact(mu))))
        return trials[-1][1]

    lo, hi = b.mu_low, b.mu_high
    if trial(lo):
        return MuCrit(None, lo, tuple(trials))
    for _ in range(b.doublings + 1):
        if trial(hi):
            break
        lo, hi = hi, 2 * hi
    else:
        return MuCrit(lo, None, tuple(trials))
    for _ in range(b.iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if trial(mid) else (mid, hi)
    return MuCrit(lo, hi, tuple(trials))
