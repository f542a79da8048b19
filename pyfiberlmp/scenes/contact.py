"""The ``contact`` kind: two fibers in SI units, the scene of :mod:`pyfiberlmp.two_fiber`
(a fiber settling across a fixed one pivots, slips and leaves).

Tables: ``[fibers]`` (:class:`SIFiberSpec`), ``[fluid]`` (with the drag model),
``[contact]`` (the start, the friction coefficients and ``[contact.law]``), ``[run]``
(time in s; the step by default from the stability limit) and ``[sweep]`` (the
fields of ``pyfiberlmp sweep``).  Sampled from Python in one process (no
checkpoints, no MPI ranks).  docs/contacts_scenes.md.
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import time
import typing
from dataclasses import dataclass, field

import numpy as np

from .. import two_fiber
from ..model import DRAG_MODELS, excluded_pair_report
from ..render import plot_panels, plot_series
from ..results import results_folder, scene_id, sweep_folder, sweep_run, write_json
from ..tables import check, convert
from ..two_fiber import ContactLaw, TwoFiberContact
from .kind import Kind, Request, SceneInfo


@dataclass(frozen=True)
class SIFiberSpec:
    length: float            # m
    diameter: float          # m
    density: float           # kg/m^3
    youngs_modulus: float    # Pa
    n_seg: int = 10

    def __post_init__(self) -> None:
        for n in ("length", "diameter", "density", "youngs_modulus"):
            check(getattr(self, n) > 0, n, f"must be > 0, got {getattr(self, n)}")
        # the settling fiber's angle is measured between its end segments
        check(self.n_seg >= 2, "n_seg", f"need n_seg >= 2, got n_seg = {self.n_seg}")


@dataclass(frozen=True)
class FluidSpec:
    kinematic_viscosity: float   # m^2/s
    density: float               # kg/m^3
    gravity: float = 9.81        # m/s^2, along -z
    drag: str = "fiber"          # 'fiber': drag of the whole fiber; 'segment': the seeds' model

    def __post_init__(self) -> None:
        for n in ("kinematic_viscosity", "density", "gravity"):
            check(getattr(self, n) > 0, n, f"must be > 0, got {getattr(self, n)}")
        check(self.drag in DRAG_MODELS, "drag", f"must be one of {', '.join(DRAG_MODELS)}, got {self.drag!r}")


@dataclass(frozen=True)
class ContactSpec:
    """The start, in contact and at rest: the contact ``position`` (m from the settling
    fiber's centre along its axis) or ``position_fraction`` (of the half-length), its
    ``angle`` below the horizontal (deg), the Coulomb friction coefficients and the
    contact ``law`` (lengths in m, :class:`pyfiberlmp.two_fiber.ContactLaw`)."""

    angle: float
    mu_s: float
    mu_k: float
    position: float | None = None
    position_fraction: float | None = None
    law: ContactLaw = ContactLaw()

    def __post_init__(self) -> None:
        check((self.position is None) != (self.position_fraction is None), "position",
              "give exactly one of position (m) and position_fraction (of the half-length)")
        if self.position_fraction is not None:
            check(0 < self.position_fraction < 1, "position_fraction", f"must be in (0, 1), got {self.position_fraction}")
        else:
            check(self.position > 0, "position", f"must be > 0 (the centre lies downhill of the contact), got {self.position}")
        check(0 <= self.angle < 90, "angle", f"must be in [0, 90), got {self.angle}")
        check(self.mu_s >= 0, "mu_s", f"must be >= 0, got {self.mu_s}")
        check(0 <= self.mu_k <= self.mu_s, "mu_k", f"must be in [0, mu_s], got {self.mu_k}")


@dataclass(frozen=True)
class SettlingRunSpec:
    """Run length ``time`` (s; the run ends earlier when the fiber leaves), the time step
    as ``dt`` (s) or ``dt_fraction`` (of the natural time eta L / (drho g b^2)), by
    default half the explicit contact limit, and a trajectory sample every
    ``sample_steps`` steps."""

    time: float
    dt: float | None = None
    dt_fraction: float | None = None
    sample_steps: int = 10

    def __post_init__(self) -> None:
        check(self.dt is None or self.dt_fraction is None, "dt", "give at most one of dt (s) and dt_fraction")
        for n in ("dt", "dt_fraction"):
            check(getattr(self, n) is None or getattr(self, n) > 0, n, f"must be > 0, got {getattr(self, n)}")
        check(self.time > 0, "time", f"must be > 0, got {self.time}")
        check(self.sample_steps >= 1, "sample_steps", f"must be >= 1, got {self.sample_steps}")


@dataclass(frozen=True)
class ContactSweep:
    """Fields of ``pyfiberlmp sweep``, keyed ``"table.field"`` (``"fluid.density"``,
    ``"contact.law.rest_gap"`` ...): ``values`` lists, ``ranges`` as [start, stop,
    count] (evenly spaced, ends included; ``log`` for geometric spacing).  The runs
    are the grid of all of them."""

    values: dict[str, list[float]] = field(default_factory=dict)
    ranges: dict[str, tuple[float, float, int]] = field(default_factory=dict)
    log: bool = False

    def __post_init__(self) -> None:
        both = set(self.values) & set(self.ranges)
        check(not both, "ranges", f"{sorted(both)} also in values")
        for k, v in self.values.items():
            check(len(v) >= 1, f"values.{k}", "needs at least one value")
        for k, (a, b, n) in self.ranges.items():
            check(n >= 2 and (not self.log or a * b > 0), f"ranges.{k}",
                  "needs [start, stop, count >= 2] (start and stop of one sign with log)")

    def grid(self) -> list[dict[str, float]]:
        """Every combination of the swept values, the first field slowest."""
        axes = dict(self.values)
        for k, (a, b, n) in self.ranges.items():
            axes[k] = list(np.geomspace(a, b, n) if self.log else np.linspace(a, b, n))
        return [dict(zip(axes, combo)) for combo in itertools.product(*axes.values())]


@dataclass(frozen=True)
class ContactScene:
    """Two-fiber contact in SI units: the scene of :mod:`pyfiberlmp.two_fiber` (its
    geometry, contact law, slip and departure detection)."""

    scene: SceneInfo
    fibers: SIFiberSpec
    fluid: FluidSpec
    contact: ContactSpec
    run: SettlingRunSpec
    sweep: ContactSweep = ContactSweep()

    def __post_init__(self) -> None:
        check(self.fibers.density > self.fluid.density, "fibers.density",
              f"must exceed the fluid's ({self.fluid.density}) for the fiber to settle")
        check(self.contact_position < self.fibers.length / 2, "contact.position",
              f"must be below half the fiber length ({self.fibers.length / 2}), got {self.contact_position}")
        check(self.fluid.drag == "fiber" or self.fibers.length / self.fibers.n_seg > self.fibers.diameter,
              "fibers.n_seg", f"drag 'segment' needs segments longer than thick, got n_seg = {self.fibers.n_seg}")
        try:
            dt = self.two_fiber().dt    # a valid scene always builds its run
        except ValueError as e:
            # every other field is checked above: what is left is the step's stability
            raise ValueError(f"run.dt: {e}") from None
        check(self.run.time >= dt, "run.time", f"must be >= dt ({dt:.3g} s), got {self.run.time}")
        self.points()    # every swept point must be a valid scene

    def points(self) -> list["ContactScene"]:
        """The scenes of the sweep's grid, named NAME-pK (none without a sweep)."""
        out = []
        for k, point in enumerate(self.sweep.grid() if (self.sweep.values or self.sweep.ranges) else []):
            one = dataclasses.replace(self, sweep=ContactSweep(),
                                      scene=dataclasses.replace(self.scene, name=f"{self.scene.name}-p{k}"))
            try:
                for key, value in point.items():
                    one = _replaced(one, key.split("."), value, key)
            except ValueError as e:
                raise ValueError(f"sweep ({point}): {e}") from None
            out.append(one)
        return out

    @property
    def contact_position(self) -> float:
        """e0 [m] from the settling fiber's centre."""
        c = self.contact
        return c.position if c.position is not None else c.position_fraction * self.fibers.length / 2

    def two_fiber(self) -> TwoFiberContact:
        f, c, r = self.fibers, self.contact, self.run
        tf = TwoFiberContact(e0=self.contact_position, theta0=math.radians(c.angle), mu_s=c.mu_s, mu_k=c.mu_k,
                             length=f.length, diameter=f.diameter, rho_fiber=f.density,
                             rho_fluid=self.fluid.density, kinematic_viscosity=self.fluid.kinematic_viscosity,
                             gravity=self.fluid.gravity, youngs_modulus=f.youngs_modulus, n_seg=f.n_seg,
                             contact=c.law, sample_steps=r.sample_steps, drag=self.fluid.drag,
                             dt_over_tau=r.dt_fraction)
        # a step in seconds: the module takes it in units of its time scale (checked once, as given)
        return tf if r.dt is None else dataclasses.replace(tf, dt_over_tau=r.dt / tf.time_scale)


def run(scene: ContactScene, request: Request) -> dict:
    """The two-fiber scene, run by :func:`pyfiberlmp.two_fiber.run` in this process
    (its data file ``fibers.data`` lands in the folder); writes ``summary.json``, the
    trajectory ``NAME-trajectory.csv`` and ``NAME-trajectory.png``."""
    request.in_one_process("contact")
    c = scene.two_fiber()
    name = scene.scene.name
    files = results_folder(request.out, name, request.scene_text)
    t0 = time.perf_counter()
    r = two_fiber.run(files.out, c, scene.run.time)
    wall = time.perf_counter() - t0
    traj = files.path("-trajectory.csv")
    np.savetxt(traj, np.column_stack([r.t, np.degrees(r.angle), r.position, r.n_contacts, r.sliding]),
               fmt=["%.17g", "%.17g", "%.17g", "%d", "%d"], delimiter=",", comments="",
               header="time_s,angle_deg,position_m,contacts,sliding")
    res = dict(scene=name, kind=scene.scene.kind, steps=(len(r.t) - 1) * c.sample_steps, dt=c.dt,
               dt_fraction=c.dt / c.time_scale, stable_dt=c.stable_dt, stability_margin=c.stability_margin,
               drag=c.drag, time=float(r.t[-1]), wall_seconds=wall, time_scale=c.time_scale, weight=c.weight,
               **r.summary(c.length / 2), pivot_slip_angle_deg=math.degrees(c.pivot_model().slip_angle(c.mu_s)),
               trajectory=traj.name)
    marks = {"slip": r.slip_time, "departure": r.departure_time}
    plot_panels(r.t, {"angle below horizontal [deg]": np.degrees(r.angle), "contact position e [mm]": 1e3 * r.position},
                "time [s]", files.path("-trajectory.png"), name, {k: v for k, v in marks.items() if v is not None})
    return write_json(files.summary, res)


SWEEP_COLUMNS = ("slip_time", "slip_angle_deg", "end_time", "departure_time", "departure_angle_deg",
                 "stability_margin", "dt")
SWEEP_PLOTS = {"slip_time": "slip time [s]", "departure_time": "departure time [s]",
               "departure_angle_deg": "departure angle [deg]"}


def sweep(scene: ContactScene, request: Request) -> dict:
    """One run per point of ``[sweep]``'s grid, each in ``out/NAME-pK``; the table of
    swept fields and results as ``sweep.csv`` and ``sweep.md``, and plots of slip
    time, departure time and angle against each swept field (``sweep-FIELD-COLUMN.png``,
    one line per combination of the other fields).  Resumed, finished points are kept and
    the others run (from their start: the contact scene has no checkpoints)."""
    check(bool(scene.sweep.values or scene.sweep.ranges), "sweep", "give the swept fields in [sweep] values or ranges")
    files = sweep_folder(request.out, scene.scene.name, scene_id(scene), request.scene_text, request.resume)
    rows = []
    for point, one in zip(scene.sweep.grid(), scene.points()):
        out = files.out / one.scene.name
        kept, _ = sweep_run(out, one.scene.name, scene_id(one), request.resume)
        res = kept or run(one, Request(out, quiet=request.quiet))
        rows.append({**point, **{c: res.get(c) for c in SWEEP_COLUMNS}, "folder": one.scene.name})
    fields = list(rows[0])[:len(scene.sweep.grid()[0])]
    header = fields + list(SWEEP_COLUMNS) + ["folder"]
    fmt = lambda v: "" if v is None else (f"{v:.6g}" if isinstance(v, float) else str(v))    # noqa: E731
    cells = [[fmt(r[h]) for h in header] for r in rows]
    (files.out / "sweep.csv").write_text("\n".join(",".join(line) for line in [header] + cells) + "\n")
    (files.out / "sweep.md").write_text("\n".join(["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
                                                   + ["| " + " | ".join(line) + " |" for line in cells]) + "\n")
    plots = []
    for f in fields:
        others = [g for g in fields if g != f]
        groups: dict[tuple, list[dict]] = {}
        for r in rows:
            groups.setdefault(tuple(r[g] for g in others), []).append(r)
        x = np.array([r[f] for r in next(iter(groups.values()))], float)
        for col, label in SWEEP_PLOTS.items():
            series = {", ".join(f"{g} = {v:.3g}" for g, v in zip(others, key)) or label:
                      np.array([np.nan if r[col] is None else r[col] for r in grp], float)
                      for key, grp in groups.items()}
            plots.append(plot_series(x, series, f, files.out / f"sweep-{f}-{col}.png", label).name)
    return write_json(files.sweep, dict(scene=scene.scene.name, fields=fields, points=rows, table="sweep.csv",
                                        markdown="sweep.md", plots=plots))


def _replaced(obj, path: list[str], value, key: str):
    """``obj`` with the field at dotted ``path`` set to ``value`` (typed as the field)."""
    names = {f.name for f in dataclasses.fields(obj)} if dataclasses.is_dataclass(obj) else set()
    check(path[0] in names, f"sweep.{key}", "names no field of the scene")
    if len(path) > 1:
        return dataclasses.replace(obj, **{path[0]: _replaced(getattr(obj, path[0]), path[1:], value, key)})
    hint = typing.get_type_hints(type(obj))[path[0]]
    if hint is int and float(value).is_integer():
        value = int(value)
    return dataclasses.replace(obj, **{path[0]: convert(value, hint, f"sweep.{key}")})


def limits(scene: ContactScene) -> list[str]:
    """What ``pyfiberlmp check`` says: the step and its margin, and the self-contact pairs
    the straight rest shape excludes (docs/model.md section 5.1)."""
    c = scene.two_fiber()
    return [f"drag {c.drag}, dt = {c.dt:.4g} s ({c.dt / c.time_scale:.3g} eta L/(drho g b^2)), "
            f"stability margin {c.stability_margin:.3g}",
            excluded_pair_report([c.half_length] * c.n_seg, c.radius, 0.0, 0.0, c.contact.h_cut),
            f"sweep: {len(scene.points())} runs"]


KIND = Kind("contact", ContactScene, run, sweep, run_length=("run", "time"), limits=limits)
