"""The ``shear`` kind: a suspension of fibers in simple shear (the flocculation scenes).

Reduced units of :mod:`pyfiberlmp.units` (length L, time 1/gammadot, viscosity eta0).
Tables: ``[fibers]`` (:class:`FiberSpec`), ``[suspension]`` (:class:`SuspensionSpec`),
``[run]`` (:class:`RunSpec`), optional ``[contacts]`` (:class:`pyfiberlmp.deck.Contacts`).
The builder places the fibers (:meth:`ShearScene.build`); the run writes the results
folder (:mod:`pyfiberlmp.results`), runs the deck (:mod:`pyfiberlmp.runner`) and
summarizes the steady stress and the contact clusters of the final state.  The stable
step and the size checks are :mod:`pyfiberlmp.scenes.shear_limits`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import fibers as fb
from ..datafile import Box, write_data
from ..deck import Contacts, Deck, Dynamics, Program
from ..model import SegmentDrag
from ..placement import Suspension, contact_clusters, place
from ..render import plot_series, snapshot
from ..results import RunFiles, read_dump, read_stress, results_folder, scene_id, write_json
from ..runner import run_lmp, run_python
from ..tables import check
from ..units import volume_fraction
from .kind import Kind, Request, SceneInfo
from .shear_limits import MAX_INT, ShearLimits

SHAPES = ("straight", "arc", "helix", "kinked", "points")
# random placement of rods jams near phi r_p ~ 5 (Philipse 1996); stay well below
MAX_PHI_RP = 3.0
# the ranks' sub-boxes are rebalanced every this much strain: the shear carries fibers
# across them (on 2 ranks floc_helix at strain 800 had 457 and 343 atoms, 1.14x the mean)
BALANCE_STRAIN = 0.5


@dataclass(frozen=True)
class FiberSpec:
    """Reduced units: lengths in L (the mean fiber length), stiffness S_eff."""

    n_seg: int
    aspect_ratio: float                 # r_p = L / (2 b) at the mean length
    stiffness: float = 1.0              # S_eff = E_Y I / (eta0 gammadot L^4)
    shape: str = "straight"
    theta_eq: float = 0.0               # arc, helix
    phi_eq: float = 0.0                 # helix
    kink_joint: int = 0                 # kinked
    kink_angle: float = 0.0             # kinked
    points: tuple[tuple[float, float, float], ...] = ()   # points: centreline, in L
    poisson: float = 0.5
    length_distribution: str = "fixed"  # fixed | uniform | lognormal (mean 1)
    length_cv: float = 0.0

    def __post_init__(self) -> None:
        check(self.shape in SHAPES, "shape", f"must be one of {', '.join(SHAPES)}, got {self.shape!r}")
        check(self.n_seg >= 1, "n_seg", f"must be >= 1, got {self.n_seg}")
        check(self.aspect_ratio > self.n_seg, "aspect_ratio",
              f"must exceed n_seg (segments must be longer than thick), got {self.aspect_ratio}")
        check(self.stiffness > 0, "stiffness", f"must be > 0, got {self.stiffness}")
        check(0 <= self.theta_eq < math.pi, "theta_eq", f"must be in [0, pi), got {self.theta_eq}")
        check(-1 < self.poisson <= 0.5, "poisson", f"must be in (-1, 0.5], got {self.poisson}")
        if self.shape == "kinked":
            check(0 <= self.kink_joint < self.n_seg - 1, "kink_joint", f"must be in [0, n_seg-2], got {self.kink_joint}")
            check(0 < self.kink_angle < math.pi, "kink_angle", f"must be in (0, pi), got {self.kink_angle}")
        if self.shape == "points":
            check(len(self.points) == self.n_seg + 1, "points", f"need n_seg + 1 = {self.n_seg + 1} points")
        try:
            fb.LengthDistribution(self.length_distribution, 1.0, self.length_cv)
        except ValueError as e:
            raise ValueError(f"length_distribution: {e}") from None

    @property
    def radius(self) -> float:
        return 1.0 / (2.0 * self.aspect_ratio)

    @property
    def segment_drag(self) -> SegmentDrag:
        """Drag of a segment of a fiber of the mean length L (eta0 = 1)."""
        return SegmentDrag.of(1.0, 0.5 / self.n_seg, self.radius)

    def template(self, length: float) -> fb.Fiber:
        """The rest shape of a fiber of contour ``length`` (radius fixed by the mean r_p)."""
        hl, b = length / (2 * self.n_seg), self.radius
        if self.shape == "kinked":
            return fb.kinked(self.n_seg, hl, b, self.kink_joint, self.kink_angle)
        if self.shape == "points":
            pts = np.asarray(self.points, float)
            scale = length / np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))
            return fb.from_points(pts * scale, b)
        theta = self.theta_eq if self.shape in ("arc", "helix") else 0.0
        phi = self.phi_eq if self.shape == "helix" else 0.0
        return fb.from_rest_shape(self.n_seg, hl, b, theta, phi)

    def lengths(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return fb.LengthDistribution(self.length_distribution, 1.0, self.length_cv).sample(rng, n)


@dataclass(frozen=True)
class SuspensionSpec:
    nL3: float
    box: tuple[float, float, float] = (1.5, 1.5, 1.5)    # in L
    orientation: str = "isotropic"                      # isotropic | aligned
    seed: int = 1
    min_gap: float = 0.0                                # in L; placement rejects closer pairs

    def __post_init__(self) -> None:
        check(self.nL3 >= 0, "nL3", f"must be >= 0, got {self.nL3}")
        check(all(s > 0 for s in self.box), "box", f"sides must be > 0, got {self.box}")
        check(self.orientation in ("isotropic", "aligned"), "orientation",
              f"must be isotropic or aligned, got {self.orientation!r}")
        check(self.seed >= 0, "seed", f"must be >= 0, got {self.seed}")
        check(self.min_gap >= 0, "min_gap", f"must be >= 0, got {self.min_gap}")
        check(self.n_fibers >= 1, "nL3", f"gives no fiber in a box of {self.box} (need nL3 * V >= 0.5)")

    @property
    def n_fibers(self) -> int:
        return int(round(self.nL3 * float(np.prod(self.box))))




@dataclass(frozen=True)
class RunSpec:
    """Strains (gammadot t).  ``dt`` left out: the scene chooses it from its contact law
    (:attr:`pyfiberlmp.scenes.shear_limits.ShearLimits.dt`) and checks the step counts
    below with it."""

    strain: float
    dt: float | None = None
    output_every: float = 0.5
    dump_every: float = 0.0          # 0: no dump
    checkpoint_every: float = 0.0    # 0: no checkpoints
    implicit: bool = True

    def __post_init__(self) -> None:
        check(self.strain > 0, "strain", f"must be > 0, got {self.strain}")
        check(0 < self.output_every <= self.strain, "output_every",
              f"must be in (0, strain], got {self.output_every}")
        k = self.strain / self.output_every
        check(abs(k - round(k)) <= 1e-9 * k, "strain", f"must be a whole multiple of output_every = "
              f"{self.output_every}, got {self.strain} ({k:.6g} of them)")
        for name in ("dump_every", "checkpoint_every"):
            v = getattr(self, name)
            check(v >= 0, name, f"must be >= 0, got {v}")
            if v:
                k = v / self.output_every
                check(abs(k - round(k)) < 1e-9 and k >= 1, name,
                      f"must be a whole multiple of output_every = {self.output_every}, got {v}")
        if self.dt is not None:
            self.check_step_counts()

    def check_step_counts(self) -> None:
        """``dt`` against the strains: the run ends exactly at ``strain`` (whole steps per
        output, whole outputs per run), every count within LAMMPS's int."""
        check(self.dt > 0, "dt", f"must be > 0, got {self.dt}")
        check(self.strain >= self.dt, "strain", f"must be >= dt, got {self.strain}")
        check(self.dt <= self.output_every, "output_every", f"must be in [dt, strain], got {self.output_every}")
        k = self.output_every / self.dt
        check(abs(k - round(k)) <= 1e-9 * k, "output_every", f"must be a whole multiple of dt = {self.dt}, "
              f"got {self.output_every} ({k:.6g} of them)")
        counts = self.program_counts()
        for name, n in counts.items():
            check(n <= MAX_INT, "dt", f"{self.dt} gives {name} = {n:.4g}, over LAMMPS's limit {MAX_INT}")
        # one LAMMPS run goes from checkpoint to checkpoint (deck.Program.runs)
        run_steps = counts["chunk_steps"] * (counts["checkpoint_chunks"] or counts["n_chunks"])
        check(run_steps <= MAX_INT, "checkpoint_every", f"LAMMPS runs at most {MAX_INT} steps at once: "
              f"{run_steps:.4g} steps {'between checkpoints' if self.checkpoint_every else 'without checkpoints'}")

    def steps(self, per: float) -> int:
        return max(1, int(round(per / self.dt)))

    def program_counts(self) -> dict[str, int]:
        chunk = self.steps(self.output_every)
        return dict(chunk_steps=chunk, n_chunks=max(1, int(math.ceil(self.strain / self.output_every - 1e-9))),
                    checkpoint_chunks=int(round(self.checkpoint_every / self.output_every)),
                    dump_steps=self.steps(self.dump_every) if self.dump_every else 0)


@dataclass(frozen=True)
class Build:
    """What a shear scene builds: fibers in a box, their joint types, the program that
    runs them and what was built (``report``: volume fraction, crowding number ...)."""

    fibers: list[fb.Fiber]
    box: Box
    joint_types: list[fb.JointType]
    program: Program
    report: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ShearScene(ShearLimits):
    """A suspension in simple shear (the flocculation scenes): ``[fibers]``,
    ``[suspension]``, ``[run]`` and optionally ``[contacts]``."""

    scene: SceneInfo
    fibers: FiberSpec
    suspension: SuspensionSpec
    run: RunSpec
    contacts: Contacts | None = None

    def __post_init__(self) -> None:
        phi = volume_fraction(self.suspension.nL3, self.fibers.aspect_ratio)
        check(phi * self.fibers.aspect_ratio <= MAX_PHI_RP, "suspension.nL3",
              f"volume fraction {phi:.3g} x r_p = {phi * self.fibers.aspect_ratio:.3g} cannot be packed at "
              f"random without overlap (limit {MAX_PHI_RP})")
        longest = self.longest
        check(min(self.suspension.box) > 1.2 * longest, "suspension.box",
              f"sides must exceed 1.2 x the longest fiber (~{longest:.3g} L), got {self.suspension.box}")
        if self.contacts is not None:
            cut = self.pair_cutoff
            lx, ly, lz = self.suspension.box
            # fix deform xy flips the tilt at half of lx, where the x faces are closest
            widths = (lx / math.hypot(1.0, 0.5 * lx / ly), ly, lz)
            check(cut <= 0.5 * min(widths), "contacts.h_cut",
                  f"{self.contacts.h_cut} L makes the pair cutoff 2 l + 2 b + h_cut = {cut:.4g} L longer than half "
                  f"the narrowest width of the sheared box ({0.5 * min(widths):.4g} L; its x faces are "
                  f"lx / sqrt(1 + (lx / 2 ly)^2) apart at the flip tilt lx / 2)")
        self.check_limits()

    @property
    def longest(self) -> float:
        """The longest fiber expected, in L: mean length plus three standard deviations."""
        return 1 + 3 * self.fibers.length_cv

    @property
    def segment_drag(self) -> SegmentDrag:
        return self.fibers.segment_drag

    @property
    def pair_cutoff(self) -> float:
        """Reach of pair fiber/contact: 2 l + 2 b + h_cut of the longest segments (docs/model.md section 5.1)."""
        return self.longest / self.fibers.n_seg + 2 * self.fibers.radius + (self.contacts.h_cut if self.contacts else 0.0)

    @property
    def skin(self) -> float:
        """Neighbor skin, in L."""
        return 0.1 * self.fibers.radius + 0.02

    @property
    def n_segments(self) -> int:
        return self.suspension.n_fibers * self.fibers.n_seg

    def build(self) -> Build:
        """Fibers placed at random without overlap, their joint types and the program."""
        rng = np.random.default_rng(self.suspension.seed)
        n = self.suspension.n_fibers
        lengths = self.fibers.lengths(rng, n)
        templates = [self.fibers.template(L) for L in lengths]
        h = 0.5 * np.asarray(self.suspension.box)
        box = Box(tuple(-h), tuple(h), (0.0, 0.0, 0.0))
        # start outside contact range: a pair placed at h ~ 0 would start with the full F0
        gap = max(self.suspension.min_gap, self.contacts.h_cut if self.contacts else 0.0)
        sus = place(templates, box, rng, self.suspension.orientation == "aligned", gap)
        # E_Y I is a material property: the same for every fiber, whatever its length
        placed, jtypes = fb.joint_table(sus.fibers, [self.fibers.stiffness] * n, self.fibers.poisson)
        skin = self.skin
        run = self.stepped_run
        dyn = Dynamics(1.0, run.dt, shear_rate=1.0, implicit=run.implicit, skin=skin,
                       balance_every=max(1, round(BALANCE_STRAIN / run.dt)))
        files = RunFiles(Path(), self.scene.name)
        deck = Deck(files.data.name, jtypes, dyn, contacts=self.contacts)
        prog = Program(deck, self.scene.name, **run.program_counts(), scene_id=scene_id(self))
        report = dict(n_fibers=n, nL3=Suspension(placed, box).nL3, volume_fraction=sus.volume_fraction,
                      crowding_number=float(sus.crowding_number), min_gap=sus.min_gap())
        return Build(placed, box, jtypes, prog, report)


def write_folder(build: Build, out: str | Path, scene_text: str = "") -> RunFiles:
    """Results folder with the data file and deck of ``build``."""
    prog = build.program
    files = results_folder(out, prog.name, scene_text)
    write_data(files.data, build.fibers, build.box, n_bond_types=len(build.joint_types))
    files.deck.write_text(prog.text())
    write_json(files.system, build.report)
    return files


def summarize(scene: ShearScene, build: Build, files: RunFiles, wall: float,
              steady_from: float | None = None, plots: bool = True) -> dict:
    """``summary.json``: the scene's measured outcome, plus a plot and a snapshot."""
    prog = build.program
    s = read_stress(files.stress)
    x = s["strain"]
    out: dict = dict(scene=prog.name, kind=scene.scene.kind, steps=prog.total_steps, dt=prog.deck.dynamics.dt,
                     contact_scheme=prog.deck.contacts.scheme if prog.deck.contacts else None,
                     wall_seconds=wall, **build.report)
    final = read_dump(files.final)[-1]
    c = final.columns
    start = 0.5 * x[-1] if steady_from is None else steady_from
    sel = x >= start
    out.update(strain=float(x[-1]), steady_from=float(start), samples=int(sel.sum()),
               eta_sp=float(np.mean(s["eta_sp"][sel])), eta_sp_std=float(np.std(s["eta_sp"][sel])),
               N1=float(np.mean(s["N1"][sel])), N2=float(np.mean(s["N2"][sel])))
    gap = prog.deck.contacts.h_cut if prog.deck.contacts else 0.5 * float(np.mean(c["radius"]))
    clusters = contact_clusters(np.column_stack([c["x"], c["y"], c["z"]]), final.axes, c["d_hl"], c["radius"],
                                c["mol"].astype(int), final.box, gap)
    out.update(largest_cluster=clusters[0], clusters=len(clusters))
    if plots:
        plot_series(x, {"eta_sp": s["eta_sp"], "N1 / (eta0 gammadot)": s["N1"]}, "strain",
                    files.path("-stress.png"), prog.name)
        snapshot(final, files.path("-snapshot.png"), f"{prog.name}, step {final.step}")
    return write_json(files.summary, out)


def run(scene: ShearScene, request: Request) -> dict:
    """Build, write, run (``lmp``, ``mpirun -np N lmp`` or in-process) and summarize."""
    r = request
    build = scene.build()
    files = RunFiles(Path(r.out), build.program.name, build.program.scene_id)
    rank = r.comm.Get_rank() if r.comm is not None else 0
    if not r.resume:
        if rank == 0:
            write_folder(build, r.out, r.scene_text)
        if r.comm is not None:
            r.comm.Barrier()
    if r.in_process or r.comm is not None:
        wall = run_python(files, build.program, resume=r.resume, quiet=r.quiet, comm=r.comm)
        if rank != 0:
            return {}
    else:
        wall = run_lmp(files, build.program, np_=r.np_, resume=r.resume, quiet=r.quiet)
    return summarize(scene, build, files, wall, r.steady_from)


KIND = Kind("shear", ShearScene, run, limits=ShearScene.limits)
