"""What a scene kind provides to the catalog, and what a run is asked to do."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..results import safe_name
from ..tables import check


@dataclass(frozen=True)
class SceneInfo:
    """The ``[scene]`` table: ``name`` names the results and their files, ``kind`` the catalog entry."""

    name: str
    kind: str
    description: str = ""

    def __post_init__(self) -> None:
        safe_name(self.name, "name")


@dataclass(frozen=True)
class Request:
    """How to run a scene: into results folder ``out`` (``scene_text`` is copied there as
    ``scene.toml``), on ``np_`` MPI ranks (``mpirun -np N lmp``) or in this process
    (``in_process``, or under ``mpirun python`` with ``comm``), resumed from the folder's
    latest checkpoint, or into a folder cleared first (``overwrite``); ``steady_from``
    is the strain where steady averages start (default: half the run)."""

    out: Path
    scene_text: str = ""
    np_: int = 1
    resume: bool = False
    overwrite: bool = False
    in_process: bool = False
    quiet: bool = False
    comm: object = None
    steady_from: float | None = None

    def in_one_process(self, kind: str, sweep: bool = False) -> None:
        """Scenes sampled from Python run in one process, without checkpoints; a ``sweep``
        of them resumes (its finished runs kept, the others run from their start)."""
        check(not ((self.resume and not sweep) or self.np_ > 1 or self.comm is not None), "scene.kind",
              f"a {kind} scene runs in one process without checkpoints (no {'' if sweep else '--resume, '}"
              "--np or mpirun)")


@dataclass(frozen=True)
class Kind:
    """One scene kind of the catalog.

    ``scene`` is the frozen dataclass of the whole scene file (built by
    :func:`pyfiberlmp.tables.from_table`); ``run(scene, request) -> summary`` writes its
    results folder; ``sweep`` (optional) runs a study of several runs into one folder.
    ``run_length`` is the (table, field) that ``--strain`` overrides.  ``accepts``
    recognises files of this kind that have no ``[scene]`` table (rigid shapes);
    ``title`` names a scene (and its default results folder); ``limits`` are the lines
    ``pyfiberlmp check`` prints beside the verdict (stable step, sizes)."""

    name: str
    scene: type
    run: Callable
    sweep: Callable | None = None
    run_length: tuple[str, str] | None = ("run", "strain")
    accepts: Callable[[dict], bool] | None = None
    title: Callable = lambda scene: scene.scene.name
    limits: Callable[[object], list[str]] = lambda scene: []
