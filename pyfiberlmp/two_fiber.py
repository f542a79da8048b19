"""Two-fiber contact in SI units: a fiber heavier than the fluid settles across a
fixed horizontal fiber, pivots about the contact, slides once its tangential weight
beats static friction, and leaves (docs/model.md section 7).

Geometry: the fixed fiber lies along y through the origin (frozen group); the
settling fiber moves in the x-z plane, axis ``p = (cos theta, 0, -sin theta)``
pointing from the contact down to its centre, ``theta`` its angle below the
horizontal.  ``e`` is the distance along its axis from its centre to the contact
(the closest point of its axis to the fixed fiber's axis).  The run starts in
contact, at rest in the pivot state.

The analytic pivot (``PivotModel``, derived in docs/contacts_scenes.md): while the
contact sticks the axis point at the contact has no tangential velocity (the
friction spring acts on the axis points), so the axis rolls on the circle of
radius ``d = 2b + h`` about the fixed axis and the contact moves along the fiber,
``e = e0 - d (theta - theta0)``; torque balance about that point gives
``dtheta/dt = W e cos(theta) / (zeta_rot + zeta_perp e^2)`` with the chain's
``zeta_perp = N zt_perp``, ``zeta_rot = zt_perp sum s_k^2 + N zr_perp``.  The
normal load is ``W cos(theta) zeta_rot / (zeta_rot + zeta_perp e^2)``, the
tangential one ``W sin(theta)``: slip at
``tan(theta_s) = mu_s / (1 + zeta_perp e_s^2 / zeta_rot)``.

The friction spring adds ``spring_slack sin(theta)`` to e (see ``PivotModel``).
The contact law is given by lengths (``ContactLaw``): its forces are scaled with
the fiber's buoyant weight W and the time step with ``time_scale`` (by default the
step is a fixed fraction of the explicit contact limit, which scales the same way),
so that every time of a run scales exactly as ``eta / ((rho_p - rho_f) g)``.  The
hydrodynamic model is ``drag`` ('fiber' by default: the chain has the drag of the
whole fiber for any n_seg; 'segment': the seeds' per-segment spheroids).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from .datafile import Box
from .deck import Contacts, Dynamics
from .fibers import JointType, straight
from .model import DRAG_MODELS, ChainDrag, SegmentDrag
from .system import FiberSystem, local_by_id
from .tables import check
from .units import bending_stiffness


SPRING_STEP_REFUSE = 10.0    # fiber_checks.h: fix fiber/stokes refuses dt kt / zeta above this


@dataclass(frozen=True)
class ContactLaw:
    """pair_style fiber/contact in terms of lengths [m]: the repulsion equals the
    weight W at gap ``rest_gap`` and decays over ``decay_length``; the friction
    spring stretches by ``spring_slack`` under a tangential load W."""

    rest_gap: float = 4.0e-6
    decay_length: float = 1.0e-6
    h_cut: float = 20.0e-6
    spring_slack: float = 0.5e-6

    def __post_init__(self) -> None:
        for name in ("rest_gap", "decay_length", "h_cut", "spring_slack"):
            check(getattr(self, name) > 0, f"ContactLaw.{name}", f"must be > 0, got {getattr(self, name)}")
        check(self.h_cut > self.rest_gap + 5 * self.decay_length, "ContactLaw.h_cut",
              "must exceed rest_gap + 5 decay lengths (the force jump at the cutoff must be negligible)")

    def contacts(self, weight: float, mu_s: float, mu_k: float) -> Contacts:
        """The law for a fiber of buoyant weight ``weight`` [N]."""
        return Contacts(F0=weight * math.exp(self.rest_gap / self.decay_length), a=1.0 / self.decay_length,
                        h_cut=self.h_cut, mu_s=mu_s, mu_k=mu_k, kt=weight / self.spring_slack if mu_s > 0 else 0.0)

    def gap(self, normal_load: float, weight: float) -> float:
        """Gap at which the repulsion carries ``normal_load``."""
        return self.rest_gap + self.decay_length * math.log(weight / normal_load)


@dataclass(frozen=True)
class TwoFiberContact:
    """Inputs of one run.  Defaults: a 3 mm x 80 um cellulose acetate propionate
    fiber (1222 kg/m^3, E = 1.5 GPa: rigid at this load) in 20 cSt silicone oil
    (950 kg/m^3)."""

    e0: float                        # initial contact position from the centre [m]
    theta0: float                    # initial angle below the horizontal [rad]
    mu_s: float
    mu_k: float
    length: float = 3.0e-3
    diameter: float = 80.0e-6
    rho_fiber: float = 1222.0
    rho_fluid: float = 950.0
    kinematic_viscosity: float = 20.0e-6
    gravity: float = 9.81
    youngs_modulus: float = 1.5e9
    n_seg: int = 10
    contact: ContactLaw = ContactLaw()
    dt_over_tau: float | None = None   # time step in units of time_scale; None: STEP_FACTOR of the limit
    sample_steps: int = 10
    drag: str = "fiber"

    # the default step: step_factor 0.5, within the monotone limit 1 also where two pairs
    # share a contact at a bent joint (stiffness up to 2 k, docs/model.md section 5.4)
    STEP_FACTOR = 0.5

    def __post_init__(self) -> None:
        check(0 < self.e0 < self.length / 2, "TwoFiberContact.e0", f"must be in (0, L/2), got {self.e0}")
        check(0 <= self.theta0 < math.pi / 2, "TwoFiberContact.theta0", f"must be in [0, pi/2), got {self.theta0}")
        check(0 <= self.mu_k <= self.mu_s, "TwoFiberContact.mu_k",
              f"need 0 <= mu_k <= mu_s, got {self.mu_s}, {self.mu_k}")
        check(self.rho_fiber > self.rho_fluid, "TwoFiberContact.rho_fiber", "must exceed rho_fluid for the fiber to settle")
        check(self.n_seg >= 2 and self.sample_steps >= 1, "TwoFiberContact.n_seg",
              f"need n_seg >= 2, sample_steps >= 1, got {self.n_seg}, {self.sample_steps}")
        check(self.drag in DRAG_MODELS, "TwoFiberContact.drag", f"must be one of {DRAG_MODELS}, got {self.drag!r}")
        check(self.drag == "fiber" or self.half_length > self.radius, "TwoFiberContact.n_seg",
              f"drag 'segment' needs segments longer than thick (prolate spheroids), got n_seg = {self.n_seg}")
        check(self.dt_over_tau is None or self.dt_over_tau > 0, "TwoFiberContact.dt_over_tau",
              f"must be > 0, got {self.dt_over_tau}")
        check(self.step_factor < 1, "TwoFiberContact.dt_over_tau",
              f"the time step {self.dt:.3g} s ({self.dt / self.time_scale:.3g} eta L/(drho g b^2)) relaxes the "
              f"contact by {self.step_factor:.3g} of its limit per step (friction spring step): must be below 1 "
              f"for stable explicit contacts; the limit is {self.stable_dt:.3g} s")

    @property
    def radius(self) -> float:
        return self.diameter / 2

    @property
    def half_length(self) -> float:
        return self.length / (2 * self.n_seg)

    @property
    def eta(self) -> float:
        return self.kinematic_viscosity * self.rho_fluid

    @property
    def drho(self) -> float:
        return self.rho_fiber - self.rho_fluid

    @property
    def weight(self) -> float:
        """Buoyant weight as fix fiber/stokes applies it: drho g pi b^2 2l per segment."""
        return self.drho * self.gravity * math.pi * self.radius**2 * self.length

    @property
    def time_scale(self) -> float:
        """eta L / (drho g b^2), the time to settle about one length."""
        return self.eta * self.length / (self.drho * self.gravity * self.radius**2)

    @property
    def dt(self) -> float:
        """The time step [s]: ``dt_over_tau`` time scales, or STEP_FACTOR of the limit."""
        if self.dt_over_tau is None:
            return self.STEP_FACTOR * self.stable_dt
        return self.dt_over_tau * self.time_scale

    def chain_drag(self) -> ChainDrag:
        """Drags of the rigid chain (about its centre) in the run's model."""
        return ChainDrag.of(self.drag, self.n_seg, self.half_length, self.radius, self.eta)

    @property
    def stable_dt(self) -> float:
        """The step at which ``step_factor`` is 1 (docs/model.md section 5.4): the
        smaller of the rigid chain's limit and the plugin's refusal.

        The explicit relaxation per step of the contact is dt k m: k the stiffer of the
        sticking friction spring (kt = W / spring_slack) and the repulsion at the load W
        (a W = W / decay_length), m the rigid chain's larger mobility at the contact,
        along its axis or across it.  A perturbation of the contact decays by 1 - dt k m
        per step: stable below 2, monotone below 1, the limit taken here.  On the concave
        side of a bent joint two segment pairs share the contact with shares adding up
        to 1 + rho <= 2 (docs/model.md section 5.1; about 1 on this nearly straight
        fiber), so the default step (STEP_FACTOR 0.5) keeps dt k m below 1 there too.
        Measured with the segment model at dt k m = 0.99 (e0 = 0.5 L/2): slip angles
        right; at 1.18 (e0 = 0.6 L/2, a joint, where the contact was then counted twice)
        the fiber slipped at once, 10 deg early.  fix fiber/stokes
        refuses dt kt / zeta > SPRING_STEP_REFUSE with the drag zeta of one segment
        (it does not know the chain is rigid), the binding limit for many segments."""
        d = self.chain_drag()
        mobility = max(1 / d.zeta_par, 1 / d.zeta_perp + self.e0**2 / d.zeta_rot)
        stiffness = self.weight / min(self.contact.spring_slack, self.contact.decay_length)
        seg = SegmentDrag.in_model(self.drag, self.eta, self.half_length, self.radius, self.length)
        kt = self.weight / self.contact.spring_slack
        return min(1.0 / (stiffness * mobility), SPRING_STEP_REFUSE * min(seg.zt_par, seg.zt_perp) / kt)

    @property
    def step_factor(self) -> float:
        """dt k m of the run's step (below 1 for stable contacts; see ``stable_dt``)."""
        return self.dt / self.stable_dt

    @property
    def stability_margin(self) -> float:
        """How many times the step could grow before the limit: 1 / step_factor."""
        return 1.0 / self.step_factor

    def pivot_model(self) -> "PivotModel":
        d = self.chain_drag()
        zeta_perp, zeta_rot = d.zeta_perp, d.zeta_rot
        # the rolling radius at the initial normal load; its change with the load
        # shifts e by < decay_length * ln(load ratio) * (theta - theta0), ~1e-4 e
        load0 = self.weight * math.cos(self.theta0) * zeta_rot / (zeta_rot + zeta_perp * self.e0**2)
        return PivotModel(self.weight, zeta_perp, zeta_rot, 2 * self.radius + self.contact.gap(load0, self.weight),
                          self.contact.spring_slack, self.e0, self.theta0)


@dataclass(frozen=True)
class PivotModel:
    """Rigid chain pivoting (sticking, rolling) on the fixed fiber."""

    weight: float
    zeta_perp: float
    zeta_rot: float
    roll_radius: float               # d = 2b + h, centre distance of the axes
    spring_slack: float              # friction spring stretch under a tangential load W
    e0: float
    theta0: float

    def position(self, theta):
        """Rolling moves the contact by -d dtheta; the friction spring, started
        unstretched, lets the fiber slip downhill by W sin(theta) / kt."""
        theta = np.asarray(theta)
        return self.e0 - self.roll_radius * (theta - self.theta0) + self.spring_slack * np.sin(theta)

    def rate(self, theta):
        e = self.position(theta)
        return self.weight * e * np.cos(theta) / (self.zeta_rot + self.zeta_perp * e**2)

    def angle(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, float)
        sol = solve_ivp(lambda _, y: [self.rate(y[0])], (0.0, float(t.max())), [self.theta0],
                        t_eval=t, rtol=1e-11, atol=1e-14, method="DOP853")
        return sol.y[0]

    def slip_angle(self, mu_s: float) -> float:
        """Root of tan(theta) = mu_s zeta_rot / (zeta_rot + zeta_perp e(theta)^2);
        theta0 itself if static friction cannot hold the start."""
        def excess(th):
            e = self.position(th)
            return math.tan(th) - mu_s * self.zeta_rot / (self.zeta_rot + self.zeta_perp * e**2)
        if excess(self.theta0) >= 0:
            return self.theta0
        return brentq(excess, self.theta0, math.pi / 2 - 1e-9, xtol=1e-12)


@dataclass(frozen=True)
class TwoFiberRun:
    """Samples every ``sample_steps`` steps: time [s], angle [rad], contact position
    e [m], number of contacts and whether the fiber slides (all its contacts do).
    Slip (start-up) time: first sliding sample; departure: first sample without
    contact."""

    t: np.ndarray
    angle: np.ndarray
    position: np.ndarray
    n_contacts: np.ndarray
    sliding: np.ndarray

    def _first(self, mask: np.ndarray) -> int | None:
        idx = np.flatnonzero(mask)
        return int(idx[0]) if idx.size else None

    @property
    def slip_index(self) -> int | None:
        return self._first(self.sliding)

    @property
    def departure_index(self) -> int | None:
        return self._first(self.n_contacts == 0)

    def end_index(self, half_length: float) -> int | None:
        """First sample where the contact has reached the fiber's end, e >= L/2."""
        return self._first(self.position >= half_length)

    def _at(self, index: int | None, values: np.ndarray) -> float | None:
        return None if index is None else float(values[index])

    @property
    def slip_time(self) -> float | None:
        return self._at(self.slip_index, self.t)

    @property
    def slip_angle(self) -> float | None:
        return self._at(self.slip_index, self.angle)

    @property
    def slip_position(self) -> float | None:
        return self._at(self.slip_index, self.position)

    @property
    def departure_time(self) -> float | None:
        return self._at(self.departure_index, self.t)

    @property
    def departure_angle(self) -> float | None:
        return self._at(self.departure_index, self.angle)

    def summary(self, half_length: float) -> dict:
        """Slip and departure, the time the contact reached the end (``half_length`` L/2
        [m]) and the phases: pivot (start to slip), slide (to the end), leave (to
        departure), each [start, end] in s (None where the run did not get there)."""
        end = self._at(self.end_index(half_length), self.t)
        t0 = float(self.t[0])
        return {"slip_time": self.slip_time, "slip_angle_deg": _deg(self.slip_angle),
                "slip_position": self.slip_position, "end_time": end, "departure_time": self.departure_time,
                "departure_angle_deg": _deg(self.departure_angle),
                "phases": {"pivot": [t0, self.slip_time], "slide": [self.slip_time, end],
                           "leave": [end, self.departure_time]}}


def _deg(x: float | None) -> float | None:
    return None if x is None else math.degrees(x)


def setup(folder: str | Path, c: TwoFiberContact) -> FiberSystem:
    """The scene in LAMMPS (units si), with its contact rows."""
    l, b, N = c.half_length, c.radius, c.n_seg
    pm = c.pivot_model()
    # a segment centre (not a joint) of the fixed fiber under the crossing
    fixed = straight(N, l, b, direction=(0, 1, 0), centre=(0.0, l * ((N + 1) % 2), 0.0))
    p = np.array([math.cos(c.theta0), 0.0, -math.sin(c.theta0)])
    n = np.array([math.sin(c.theta0), 0.0, math.cos(c.theta0)])
    settling = straight(N, l, b, direction=p, centre=pm.roll_radius * n + c.e0 * p)
    skin = 2 * b
    dyn = Dynamics(eta=c.eta, dt=c.dt, skin=skin,
                   gravity=(0.0, 0.0, -c.gravity, c.drho), frozen_ids=tuple(range(1, N + 1)), drag=c.drag)
    joint = JointType.from_modulus(bending_stiffness(c.youngs_modulus, b), l)
    return FiberSystem(folder, [fixed, settling], [joint], dyn, Box.cube(4 * c.length), units="si",
                       contacts=c.contact.contacts(c.weight, c.mu_s, c.mu_k))


def _sample(fs: FiberSystem, n_seg: int) -> tuple[float, float, int, bool]:
    """Angle, contact position, contacts and slip of the settling fiber (atom ids
    n_seg+1 ...): its axis from its end segments' centres (it stays straight)."""
    x = local_by_id(fs.lmp, "x")[n_seg:]
    u = x[-1] - x[0]
    u /= np.linalg.norm(u)
    r = x.mean(axis=0)
    # closest point r - e u of the axis to the fixed fiber's axis (the y axis)
    e = (r[0] * u[0] + r[2] * u[2]) / (u[0] ** 2 + u[2] ** 2)
    rows = fs.contact_rows()
    # the fiber slides when none of its contact pairs sticks (near a joint two pairs
    # may share one contact, docs/model.md section 5.1)
    return math.atan2(-u[2], u[0]), float(e), len(rows), bool(len(rows) and np.all(rows[:, 5] == 0))


def run(folder: str | Path, c: TwoFiberContact, t_end: float, stop_at_slip: bool = False) -> TwoFiberRun:
    """Run until the fiber leaves (or ``t_end`` [s]; or the first slip if asked)."""
    fs = setup(folder, c)
    try:
        fs.lmp.command("run 0 post no")
        samples = [(0.0, *_sample(fs, c.n_seg))]
        n_samples = int(math.ceil(t_end / (c.dt * c.sample_steps)))
        for k in range(1, n_samples + 1):
            fs.lmp.command(f"run {c.sample_steps} pre no post no")
            samples.append((k * c.sample_steps * c.dt, *_sample(fs, c.n_seg)))
            if samples[-1][3] == 0 or (stop_at_slip and samples[-1][4]):
                break
    finally:
        fs.close()
    t, angle, pos, n, sliding = (np.array(v) for v in zip(*samples))
    return TwoFiberRun(t, angle, pos, n.astype(int), sliding.astype(bool))
