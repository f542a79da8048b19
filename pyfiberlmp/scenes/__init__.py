"""The scene catalog: every kind of scene file, how it is read, run and swept.

A scene is a TOML file (``inputs/*.toml``) whose ``[scene]`` table names it and picks
its ``kind``; one module per kind holds its tables, builder, runner, summary and sweep
and ends with its :class:`Kind` (``KIND``).  A rigid-shape file has no ``[scene]``
table: its kind recognises it (:attr:`Kind.accepts`).  ``pyfiberlmp check | run |
sweep`` go through :func:`load_scene`, :func:`run_scene` and :func:`sweep_scene` only.

Adding a kind: a module ``scenes/NAME.py`` ending in ``KIND = Kind("NAME", Scene, run)``
and its line in ``CATALOG`` below (or :func:`register` from outside the package).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

from ..results import claim_folder
from ..tables import check, from_table, merge
from . import contact, handsheet, rheology, shapes, shear, star
from .kind import Kind, Request, SceneInfo

__all__ = ["CATALOG", "PLANNED", "Kind", "Request", "SceneInfo", "kind_of", "load_scene", "merge",
           "parse_scene", "register", "run_scene", "sweep_scene"]

CATALOG: dict[str, Kind] = {k.name: k for k in (
    shear.KIND,
    rheology.KIND,
    star.KIND,
    contact.KIND,
    shapes.KIND,
    handsheet.KIND,
)}

# kinds with a scene file but nothing to run it yet: refused, saying why
PLANNED: dict[str, str] = {}


def register(kind: Kind) -> Kind:
    """Add ``kind`` to the catalog (replacing one of the same name); returns it."""
    CATALOG[kind.name] = kind
    return kind


def parse_scene(table: dict):
    """The scene of a TOML document (already parsed), validated, as its kind's dataclass."""
    for kind in CATALOG.values():
        if kind.accepts is not None and kind.accepts(table):
            return from_table(kind.scene, table, "")
    check(isinstance(table.get("scene"), dict), "scene", "a [scene] table with name and kind is required")
    info = from_table(SceneInfo, table["scene"], "scene")
    check(info.kind not in PLANNED, "scene.kind", f"{info.kind!r} cannot run yet: {PLANNED.get(info.kind)}")
    check(info.kind in CATALOG, "scene.kind", f"must be one of {', '.join(CATALOG)}, got {info.kind!r}")
    return from_table(CATALOG[info.kind].scene, table, "")


def load_scene(path: str | Path, overrides: dict | None = None):
    """Read and validate a scene file; ``overrides`` (nested tables) replace its values."""
    try:
        with open(path, "rb") as fh:
            table = tomllib.load(fh)
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{path}: not valid TOML: {e}") from None
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not UTF-8 text (byte {e.start}: {e.reason})") from None
    except IsADirectoryError:
        raise ValueError(f"{path}: is a folder, not a scene file") from None
    except OSError as e:
        raise ValueError(f"{path}: cannot read the scene file ({e.strerror})") from None
    if overrides:
        table = merge(table, overrides)
    return parse_scene(table)


def kind_of(scene) -> Kind:
    """The catalog entry of a parsed scene."""
    for kind in CATALOG.values():
        if type(scene) is kind.scene:
            return kind
    raise TypeError(f"no scene kind in the catalog for {type(scene).__name__}")


def _claimed(out: str | Path, request: dict) -> Request:
    """The request, its folder ``out`` claimed for one run (:func:`pyfiberlmp.results.claim_folder`;
    under MPI by rank 0, its verdict shared)."""
    req = Request(Path(out), **request)
    comm = req.comm
    error = None
    if comm is None or comm.Get_rank() == 0:
        try:
            claim_folder(req.out, req.resume, req.overwrite)
        except (ValueError, OSError) as e:
            error = e
    if comm is not None:
        error = comm.bcast(error, root=0)
    if error is not None:
        raise error
    return req


def run_scene(scene, out: str | Path, **request) -> dict:
    """Run one scene into results folder ``out`` (``request``: the other fields of
    :class:`Request`); its summary (empty on MPI ranks other than 0).  A folder holding
    another run's files is refused unless ``resume`` or ``overwrite``."""
    return kind_of(scene).run(scene, _claimed(out, request))


def sweep_scene(scene, out: str | Path, **request) -> dict:
    """Run the study of a scene that has one (rheology grid, star mu_crit bisection ...);
    ``resume`` continues a stopped one in ``out`` (its finished runs kept)."""
    kind = kind_of(scene)
    swept = [k.name for k in CATALOG.values() if k.sweep is not None]
    check(kind.sweep is not None, "scene.kind", f"{kind.name!r} scenes have no sweep ({' and '.join(swept)} do)")
    return kind.sweep(scene, _claimed(out, request))
