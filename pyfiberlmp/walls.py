"""LAMMPS commands of the handsheet styles: ``fix fiber/wall`` (screen, piston, held
plane) and ``fix fiber/grip`` (lammps_plugin/doc/fix_fiber_wall.md, fix_fiber_grip.md).

The writers of the LAMMPS text layer, beside :mod:`pyfiberlmp.deck`: every value goes
through :func:`pyfiberlmp.deck.num`, every fix ID through
:func:`pyfiberlmp.results.safe_name`.  Both fixes add forces, so their commands go in
``Deck.setup_commands(forces=...)``, walls first, grips next, a piston last.
"""
from __future__ import annotations

from dataclasses import dataclass

from .deck import Contacts, num
from .results import safe_name
from .tables import check

FACES = ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi")


@dataclass(frozen=True)
class Wall:
    """A plane ``face`` at ``coord`` with the contact law of ``law`` (its F0, a, h_cut,
    and its friction when ``friction`` and the law has mu_s > 0); a piston when
    ``load`` is given: pushed towards the fibers by ``load`` (force) against ``drag``
    (force / velocity), with its velocity as the plug flow of fix fiber/stokes.
    ``implicit``: the wall's contacts enter the fibers' implicit step (fix fiber/wall
    ``implicit yes``), a piston's speed too."""

    face: str
    coord: float
    law: Contacts
    friction: bool = False
    load: float | None = None
    drag: float = 0.0
    implicit: bool = False

    def __post_init__(self) -> None:
        check(self.face in FACES, "Wall.face", f"must be one of {', '.join(FACES)}, got {self.face!r}")
        if self.load is not None:
            check(self.load >= 0, "Wall.load", f"must be >= 0, got {self.load}")
            check(self.drag > 0, "Wall.drag", f"must be > 0 for a piston, got {self.drag}")

    def command(self, fix_id: str) -> str:
        c = self.law
        cmd = (f"fix {safe_name(fix_id, 'Wall id')} all fiber/wall {self.face} {num(self.coord)} "
               f"{num(c.F0)} {num(c.a)} {num(c.h_cut)}")
        if self.friction and c.mu_s > 0:
            cmd += f" friction {num(c.mu_s)} {num(c.mu_k)} {num(c.kt)}"
        if self.load is not None:
            cmd += f" piston {num(self.load)} {num(self.drag)}"
        if self.implicit:
            cmd += " implicit yes"
        return cmd


@dataclass(frozen=True)
class Grip:
    """Grips at the planes ``x1 < x2`` along ``dim``, driven at ``-u_p`` and ``+u_p``;
    ``implicit``: the gripped points pinned in the fibers' implicit step (fix fiber/grip
    ``implicit yes``), not driven by a force."""

    dim: str
    x1: float
    x2: float
    u_p: float
    implicit: bool = False

    def __post_init__(self) -> None:
        check(self.dim in ("x", "y", "z"), "Grip.dim", f"must be x, y or z, got {self.dim!r}")
        check(self.x1 < self.x2, "Grip.x2", f"must exceed x1 = {self.x1}, got {self.x2}")

    def command(self, fix_id: str) -> str:
        return (f"fix {safe_name(fix_id, 'Grip id')} all fiber/grip {self.dim} {num(self.x1)} {num(self.x2)} "
                f"{num(self.u_p)}" + (" implicit yes" if self.implicit else ""))
