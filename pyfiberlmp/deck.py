"""LAMMPS input commands for fiber systems.

Every value is formatted from a checked number or a checked name: no text is
spliced into a deck unchecked (LAMMPS scripts can run shell commands).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .fibers import JointType
from .results import DUMP_COLUMNS, STRESS_HEADER, RunFiles, safe_name, safe_path
from .tables import check


def num(x: float) -> str:
    """A finite float as exact deck text."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"non-finite value {x} in a deck")
    return repr(x)


def ghost_cutoff(longest: float, skin: float) -> float:
    """A ghost cutoff that holds every fiber at most ``longest`` long whole among each
    rank's local and ghost atoms, also after its segments moved by up to a skin each way:
    an upper bound of the ghost shell.  fix fiber/stokes gathers each fiber on its solving
    rank and itself needs only the joints' partners (docs/model.md section 4.7)."""
    return 1.05 * longest + 2 * skin


@dataclass(frozen=True)
class Dynamics:
    """What fix fiber/stokes and the box deformation need, and the neighbor skin.  A
    ``ghost_cutoff`` given is written as ``comm_modify cutoff``; by default the pair's
    cutoff sets the ghost shell and fix fiber/stokes raises it to what the joints need."""

    eta: float
    dt: float
    ghost_cutoff: float | None = None
    shear_rate: float = 0.0          # fix deform xy erate, Lees-Edwards images
    implicit: bool = True
    order: int = 2                   # 1: first-order steps; 2: second order for the motion in the flow
    flow: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gravity: tuple[float, float, float, float] | None = None    # gx gy gz (rho_p - rho_f)
    frozen_ids: tuple[int, ...] = ()
    skin: float = 0.1
    drag: str = "segment"            # 'fiber': fiber-level drag (docs/model.md section 3.4)
    # fix balance every this many steps (0: never): the ranks' sub-boxes shifted to equal
    # atom counts, which the sheared structure keeps unbalancing; on one rank a neighbor
    # rebuild every so many steps
    balance_every: int = 0

    def __post_init__(self) -> None:
        check(self.drag in ("segment", "fiber"), "Dynamics.drag", f"must be 'segment' or 'fiber', got {self.drag!r}")
        for name in ("eta", "dt", "ghost_cutoff"):
            value = getattr(self, name)
            check(value is None and name == "ghost_cutoff" or value > 0, f"Dynamics.{name}",
                  f"must be > 0, got {value}")
        check(self.order in (1, 2), "Dynamics.order", f"must be 1 or 2, got {self.order}")
        check(isinstance(self.balance_every, int) and self.balance_every >= 0, "Dynamics.balance_every",
              f"must be a whole number of steps >= 0, got {self.balance_every!r}")


CONTACT_SCHEMES = ("explicit", "implicit")


@dataclass(frozen=True)
class Contacts:
    """Segment contacts of ``pair_style fiber/contact``: repulsion ``F0 exp(-a h)``
    for gaps ``h < h_cut``, Coulomb friction ``mu_s >= mu_k`` through a tangential
    spring of stiffness ``kt`` (needed only with friction).  Reduced scenes: F0 in
    eta0 gammadot L^2, a in 1/L, h_cut in L, kt in eta0 gammadot L; SI: N, 1/m, m, N/m.
    ``scheme``: the contact forces of the start of the step (``explicit``, the reference
    path) or of its end, solved across fibers (``implicit``: fix fiber/stokes ``contacts
    implicit``, first order); ``tol``: the implicit solver's relative residual (default
    fix fiber/stokes's)."""

    F0: float
    a: float
    h_cut: float
    mu_s: float = 0.0
    mu_k: float = 0.0
    kt: float = 0.0
    scheme: str = "explicit"
    tol: float | None = None

    def __post_init__(self) -> None:
        for name in ("F0", "a", "h_cut"):
            check(getattr(self, name) > 0, name, f"must be > 0, got {getattr(self, name)}")
        check(0 <= self.mu_k <= self.mu_s, "mu_k", f"must be in [0, mu_s], got mu_s={self.mu_s}, mu_k={self.mu_k}")
        check(not self.mu_s > 0 or self.kt > 0, "kt", f"must be > 0 with friction (mu_s = {self.mu_s}), got {self.kt}")
        check(self.scheme in CONTACT_SCHEMES, "scheme",
              f"must be {' or '.join(map(repr, CONTACT_SCHEMES))}, got {self.scheme!r}")
        if self.tol is not None:
            check(self.implicit, "tol", "is the implicit solver's tolerance: give it with scheme = 'implicit'")
            check(0 < self.tol < 1, "tol", f"must be in (0, 1), got {self.tol}")

    @property
    def implicit(self) -> bool:
        return self.scheme == "implicit"

    def commands(self) -> list[str]:
        law = (self.F0, self.a, self.h_cut, self.mu_s, self.mu_k) + ((self.kt,) if self.mu_s > 0 else ())
        return ["pair_style fiber/contact", "pair_coeff * * " + " ".join(num(v) for v in law)]


@dataclass(frozen=True)
class Deck:
    data_file: str
    joint_types: list[JointType]
    dynamics: Dynamics
    units: str = "lj"
    contacts: Contacts | None = None
    boundary: str = "p p p"          # walls need f in their dimension (fix fiber/wall)

    def setup_commands(self, restart_file: str | None = None, forces: list[str] = ()) -> list[str]:
        """From ``units`` to the integrator: everything before ``run``; from
        ``restart_file`` instead of the data file if given.  A restart carries
        atoms, bonds, box and units but not the fixes, styles and settings, so
        those are redefined identically (fix property/atom after read_restart
        takes its per-atom values back from the file).  The integrator is the
        last command: ``forces`` (fixes that add forces, e.g. fix addforce) come
        right before it."""
        d = self.dynamics
        check(self.units in ("lj", "si"), "Deck.units", f"must be 'lj' or 'si', got {self.units!r}")
        check(len(self.boundary.split()) == 3 and set(self.boundary.split()) <= {"p", "f", "m"}, "Deck.boundary",
              f"must be three of p, f, m, got {self.boundary!r}")
        segments = "fix Segments all property/atom d_hl d_qw d_qx d_qy d_qz ghost yes"
        comm = "comm_modify vel yes" + ("" if d.ghost_cutoff is None else f" cutoff {num(d.ghost_cutoff)}")
        if restart_file is None:
            # bond_style first, so that data files with Bond Coeffs (write_data) read too
            cmds = [f"units {self.units}", "atom_style bpm/sphere", f"boundary {self.boundary}", "newton on", comm, segments,
                    "bond_style fiber", f"read_data {safe_path(self.data_file)} fix Segments NULL Segments"]
        else:
            cmds = [f"read_restart {safe_path(restart_file)}", comm, segments, "bond_style fiber"]
        for t, jt in enumerate(self.joint_types, start=1):
            cmds.append(f"bond_coeff {t} {num(jt.kb)} {num(jt.kt)} {num(jt.theta_eq)} {num(jt.phi_eq)}")
        if self.contacts is not None:
            cmds += self.contacts.commands()
        cmds += [
            "special_bonds lj 0 1 1",
            f"neighbor {num(d.skin)} bin",
            f"timestep {num(d.dt)}",
        ]
        if d.shear_rate:
            cmds.append(f"fix shear all deform 1 xy erate {num(d.shear_rate)} remap v flip yes")
        if d.balance_every:
            # rebalanced when the busiest rank has 5% more atoms than the mean, to within 2%
            cmds.append(f"fix balance all balance {int(d.balance_every)} 1.05 shift xyz 10 1.02")
        fix = f"fix dyn all fiber/stokes {num(d.eta)}"
        implicit_contacts = self.contacts is not None and self.contacts.implicit
        # fix fiber/stokes solves implicit contacts in first-order steps only
        order = 1 if implicit_contacts else d.order
        if not d.implicit:
            fix += " implicit no"
        if order != 2:
            fix += f" order {int(order)}"
        if implicit_contacts:
            fix += " contacts implicit"
            if self.contacts.tol is not None:
                fix += f" tol {num(self.contacts.tol)}"
        if d.drag != "segment":
            fix += f" drag {d.drag}"
        if any(d.flow):
            fix += " flow " + " ".join(num(v) for v in d.flow)
        if d.gravity is not None:
            fix += " gravity " + " ".join(num(v) for v in d.gravity)
        if d.frozen_ids:
            cmds.append("group frozen id " + " ".join(str(int(i)) for i in d.frozen_ids))
            fix += " frozen frozen"
        return cmds + list(forces) + [fix]


@dataclass(frozen=True)
class Program:
    """A whole run: setup, output every ``chunk_steps`` (``n_chunks`` outputs), a
    checkpoint after every ``checkpoint_chunks``-th output.  LAMMPS runs from
    checkpoint to checkpoint (:meth:`runs`), in the deck's loop as in the Python
    driver, so both execute identical commands, and a run resumed from a checkpoint
    repeats the uninterrupted one.  A run ends only at a checkpoint because every
    run's setup changes the trajectory slightly (fibers across the sheared y boundary
    are re-imaged, docs/driver.md "Split runs"): output_every does not.  ``scene_id``
    (:func:`pyfiberlmp.results.scene_id`) goes into the checkpoint names."""

    deck: Deck
    name: str
    chunk_steps: int
    n_chunks: int
    checkpoint_chunks: int = 0     # 0: no checkpoints
    dump_steps: int = 0            # 0: no dump
    scene_id: str = ""

    def __post_init__(self) -> None:
        safe_name(self.name, "scene.name")
        check(self.chunk_steps >= 1 and self.n_chunks >= 1 and self.checkpoint_chunks >= 0 and self.dump_steps >= 0,
              "Program", f"bad step counts {self.chunk_steps}, {self.n_chunks}, {self.checkpoint_chunks}, "
              f"{self.dump_steps}")

    @property
    def total_steps(self) -> int:
        return self.chunk_steps * self.n_chunks

    @property
    def files(self) -> RunFiles:
        """The run's file names, relative to its folder (where LAMMPS runs)."""
        return RunFiles(Path(), self.name, self.scene_id)

    def output_commands(self, resume_step: int | None = None) -> list[str]:
        """The stress file, thermo and dump; resumed at checkpoint ``resume_step``, both
        files are appended to, and the dump skips the frame of that step (the folder has
        it already).  The stress file gets a second header and the checkpoint step's row
        again: :func:`pyfiberlmp.results.tidy_stress` drops them."""
        resume = resume_step is not None
        values = "v_progress c_fstress[*]"    # results.STRESS_COLUMNS after the step
        cmds = [f"variable progress equal step*dt*{num(self.deck.dynamics.shear_rate)}",
                "compute fstress all fiber/stress"]
        # ave/time samples exactly on output steps; 17 digits make runs comparable
        cmds += [f"fix fout all ave/time {self.chunk_steps} 1 {self.chunk_steps} {values} "
                 f"{'append' if resume else 'file'} {self.files.stress.name} title2 '{STRESS_HEADER}' "
                 "format ' %.17g'",
                 "thermo_style custom step v_progress c_fstress[7] c_fstress[8] c_fstress[9]",
                 # sums as they are, not divided by the number of atoms (LAMMPS's lj default)
                 "thermo_modify norm no flush yes",
                 f"thermo {self.chunk_steps}"]
        if self.dump_steps:
            cmds += [f"dump traj all custom {self.dump_steps} {self.files.dump.name} {' '.join(DUMP_COLUMNS)}",
                     "dump_modify traj sort id format float %.17g"
                     + (f" append yes delay {int(resume_step) + 1}" if resume else "")]
        return cmds

    @property
    def run_steps(self) -> int:
        """Steps of one LAMMPS run: from checkpoint to checkpoint (the last one may be shorter)."""
        return self.chunk_steps * (self.checkpoint_chunks or self.n_chunks)

    def runs(self, first: int = 1) -> list[tuple[int, bool]]:
        """(final step, checkpoint after it) of the 1-based runs ``first`` ... the last."""
        n_runs = -(-self.total_steps // self.run_steps)
        return [(min(k * self.run_steps, self.total_steps), bool(self.checkpoint_chunks) and
                 k * self.run_steps <= self.total_steps) for k in range(first, n_runs + 1)]

    def commands(self, restart_file: str | None = None, resume_step: int | None = None) -> list[str]:
        """Setup and output; from checkpoint ``restart_file`` written at ``resume_step``."""
        return self.deck.setup_commands(restart_file) + self.output_commands(resume_step)

    def final_commands(self) -> list[str]:
        """After the loop: the final state, for the summary and the snapshot."""
        return [f"write_dump all custom {self.files.final.name} {' '.join(DUMP_COLUMNS)} "
                "modify sort id format float %.17g"]

    def text(self, restart_file: str | None = None, resume_step: int | None = None) -> str:
        """The deck: ``lmp -in`` runs it unchanged; the loop is LAMMPS's own.  From
        ``restart_file``, the checkpoint written at ``resume_step``: the resume deck."""
        head = [f"# pyfiberlmp deck for scene {self.name}: {self.total_steps} steps, output every "
                f"{self.chunk_steps}, runs of {self.run_steps}",
                "# generated from the scene file; regenerate rather than edit"]
        setup = self.commands(restart_file, resume_step)
        first = (resume_step or 0) // self.run_steps + 1
        if not self.runs(first):    # resumed from the final checkpoint: nothing left to run
            return "\n".join(head + setup + self.final_commands()) + "\n"
        k, total = self.run_steps, self.total_steps
        loop = [f"variable part loop {first} {first + len(self.runs(first)) - 1}",
                "label next_part",
                f"run $(ternary(v_part*{k}<{total},v_part*{k},{total})) upto"]
        if self.checkpoint_chunks:
            loop.append(f'if "$(v_part*{k}) <= {total}" then '
                        f'"write_restart {self.files.restart_pattern}"')
        loop += ["next part", "jump SELF next_part"]
        return "\n".join(head + setup + loop + self.final_commands()) + "\n"
