"""Plots and snapshots (matplotlib, Agg): time series (on one axis, or stacked
panels), a 3D picture of the fibers from a dump frame
(:class:`pyfiberlmp.results.Frame`, read by :func:`pyfiberlmp.results.read_dump`), and the
map of a pulled sheet's displacement between its grips."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .fibers import unwrap_chains


def _save(fig, path: str | Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def binned(x: np.ndarray, y: np.ndarray, width: float, origin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Means of x and y over consecutive bins of ``width`` in x, edges at ``origin + k width``
    (empty bins dropped)."""
    k = np.floor((x - origin) / width + 1e-9).astype(int)
    keys = np.unique(k)
    return np.array([x[k == b].mean() for b in keys]), np.array([y[k == b].mean() for b in keys])


def plot_series(x: np.ndarray, ys: dict[str, np.ndarray], xlabel: str, path: str | Path, title: str = "") -> Path:
    """Several series over one x, on one axis."""
    return plot_curves({label: (x, y) for label, y in ys.items()}, xlabel, "", path, title)


def plot_curves(curves: dict[str, tuple[np.ndarray, np.ndarray]], xlabel: str, ylabel: str, path: str | Path,
                title: str = "") -> Path:
    """Labelled curves (x, y) on one axis, each with its own x (e.g. one per run of a study)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for label, (x, y) in curves.items():
        ax.plot(x, y, label=label)
    ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.legend()
    ax.grid(alpha=0.3)
    if title:
        ax.set_title(title)
    return _save(fig, path)


def plot_panels(x: np.ndarray, panels: dict[str, np.ndarray], xlabel: str, path: str | Path, title: str = "",
                marks: dict[str, float] | None = None) -> Path:
    """One panel per series (their units differ), sharing x; ``marks`` are events
    drawn as labelled vertical lines in every panel."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(6, 2.2 * len(panels) + 0.8), squeeze=False)
    styles = ("--", ":", "-.")
    for ax, (label, y) in zip(axes[:, 0], panels.items()):
        ax.plot(x, y)
        for k, (event, at) in enumerate((marks or {}).items()):
            ax.axvline(at, color="0.4", ls=styles[k % len(styles)], lw=1, label=event)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if marks:
        axes[0, 0].legend()
    axes[-1, 0].set_xlabel(xlabel)
    if title:
        axes[0, 0].set_title(title)
    return _save(fig, path)


def snapshot(frame, path: str | Path, title: str = "") -> Path:
    """Each segment of ``frame`` (a results.Frame) as a line from tail to head, coloured by fiber, fibers kept whole
    (segments unwrapped along the chain) with their first segment in the cell."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    c = frame.columns
    x = np.column_stack([c["x"], c["y"], c["z"]])
    p, hl, mol = frame.axes, c["d_hl"], c["mol"].astype(int)
    x = unwrap_chains(x, mol, frame.box)
    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d")
    cmap = plt.get_cmap("tab20")
    lw = max(1.0, 300.0 * float(np.mean(c["radius"])) / float(np.max(np.diag(frame.box))))
    # one collection for all segments: a line per segment draws slowly
    ends = np.stack([x - hl[:, None] * p, x + hl[:, None] * p], axis=1)
    fiber = np.unique(mol, return_inverse=True)[1]
    ax.add_collection3d(Line3DCollection(ends, colors=[cmap(k % 20) for k in fiber], linewidths=lw,
                                         capstyle="round"))
    o, h = frame.origin, frame.box
    corners = np.array([o + h @ np.array(v) for v in np.ndindex(2, 2, 2)])
    for a in range(8):
        for b in range(a + 1, 8):
            if bin(a ^ b).count("1") == 1:
                ax.plot(*corners[[a, b]].T, color="0.7", lw=0.5)
    pts = np.vstack([corners, ends.reshape(-1, 3)])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))
    ax.set_box_aspect(hi - lo)
    ax.set_axis_off()
    if title:
        ax.set_title(title)
    return _save(fig, path)


def x_displacement(frame, reference) -> np.ndarray:
    """Each segment's displacement along x from ``reference`` to ``frame`` (results.Frames of
    one pull, rows by atom id).  x must not be periodic (the cut cell of a tensile test):
    there no atom is wrapped in x, so the dumped x is unwrapped; a periodic x would need
    image flags, which the dump does not hold."""
    ids, ref = frame.columns["id"], reference.columns["id"]
    if ids.shape != ref.shape or np.any(ids != ref):
        raise ValueError("x_displacement: the frame and its reference hold different atoms "
                         f"({len(ids)} and {len(ref)} rows, ids differ)")
    if frame.periodic[0] or reference.periodic[0]:
        raise ValueError("x_displacement: x is periodic in the dump (no image flags): "
                         "displacements need a cell cut across x")
    return frame.columns["x"] - reference.columns["x"]


def grip_shift(strain: float, grips: tuple[float, float]) -> float:
    """How far each grip has moved at ``strain``: fix fiber/grip drives its planes
    ``x1 < x2`` apart at ``-+u_p``, their distance ``x2 - x1 + 2 u_p t``, and strain is that
    distance's relative change, so each plane has moved ``strain (x2 - x1) / 2``."""
    return strain * (grips[1] - grips[0]) / 2


def affine_profile(x: np.ndarray, grips: tuple[float, float]) -> np.ndarray:
    """x-displacement over the grips' (:func:`grip_shift`) of a sheet stretched uniformly
    between the grips (at ``x``, positions at strain 0) and carried by them beyond: -1 at
    ``x1`` and before, +1 at ``x2`` and after, linear between."""
    x1, x2 = grips
    return np.clip((2 * np.asarray(x, float) - x1 - x2) / (x2 - x1), -1.0, 1.0)


def displacement_profile(x_ref: np.ndarray, u: np.ndarray, grips: tuple[float, float], shift: float,
                         per_half: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """The segments' x-displacements ``u`` over the grips' ``shift``, averaged in bins of
    their positions at strain 0 ``x_ref``: ``per_half`` bins between the grips' midpoint and
    each grip, the bins' edges on the midpoint and on the grips (the affine profile is
    linear within each bin, so its bin means lie on it; a step at the midpoint falls
    between two bins).  Returns each bin's mean ``x_ref`` and mean ``u / shift``."""
    x1, x2 = grips
    return binned(x_ref, u / shift, (x2 - x1) / (2 * per_half), origin=x1)


def _top_view(ax, frame, colors, grips_now: tuple[float, float]) -> None:
    """Each segment of ``frame`` seen from above (x right, y up) as a line from tail to
    head (fibers whole, as :func:`snapshot`), drawn bottom to top, as thick as its
    diameter, in ``colors``; the grip planes at ``grips_now`` as vertical lines."""
    from matplotlib.collections import LineCollection

    c = frame.columns
    x = unwrap_chains(np.column_stack([c["x"], c["y"], c["z"]]), c["mol"].astype(int), frame.box)
    ends = np.stack([x - c["d_hl"][:, None] * frame.axes, x + c["d_hl"][:, None] * frame.axes], axis=1)[:, :, :2]
    lo, hi = ends.reshape(-1, 2).min(axis=0), ends.reshape(-1, 2).max(axis=0)
    pad = 0.03 * (hi - lo).max()
    ax.set(xlim=(lo[0] - pad, hi[0] + pad), ylim=(lo[1] - pad, hi[1] + pad), aspect="equal")
    # a line width in points: the diameter's share of the axes' width in inches, 72 points each
    width_in = ax.get_position().width * ax.figure.get_figwidth()
    lw = max(0.5, 2 * float(np.mean(c["radius"])) / (hi[0] - lo[0] + 2 * pad) * width_in * 72)
    order = np.argsort(x[:, 2])
    ax.add_collection(LineCollection(ends[order], colors=np.asarray(colors)[order], linewidths=lw,
                                     capstyle="round"))
    for g in grips_now:
        ax.axvline(g, color="k", lw=1, ls="--")
    ylo, yhi = frame.origin[1], frame.origin[1] + frame.box[1, 1]
    for y in (ylo, yhi):
        ax.axhline(y, color="0.6", lw=0.5)
    ax.set_xlabel("x [L]")
    ax.set_ylabel("y [L]")


def sheet_map(frame, reference, path: str | Path, grips: tuple[float, float], strain: float,
              title: str = "") -> Path:
    """The displacement map of a pulled sheet: (a) its segments seen from above
    (:func:`_top_view`) coloured by their x-displacement since ``reference`` (the strain-0
    frame of the same pull) over the grips' (:func:`grip_shift` at ``strain``), -1 at the
    grip ``x1`` to +1 at ``x2``, the grip planes where they are now; (b) that ratio against
    the positions at strain 0, each segment (grey) and binned (:func:`displacement_profile`),
    with the uniform stretch (:func:`affine_profile`): a fracture zone is a step of the
    profile, where the colour of (a) turns across a narrow band of x."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    shift = grip_shift(strain, grips)
    if not shift > 0:
        raise ValueError(f"sheet_map: the grips have not moved at strain {strain}: draw the reference "
                         "with sheet_reference")
    d = x_displacement(frame, reference)
    u, x_ref = d / shift, reference.columns["x"]
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 8.5), height_ratios=(1.25, 1))
    cmap, norm = plt.get_cmap("RdBu_r"), Normalize(-1.0, 1.0)
    _top_view(a, frame, cmap(norm(u)), (grips[0] - shift, grips[1] + shift))
    fig.colorbar(plt.cm.ScalarMappable(norm, cmap), ax=a, extend="both",
                 label="u_x / u_grip (u_grip = strain x gauge / 2)")
    a.set_title("(a) top view, coloured by x-displacement; grips dashed", fontsize="medium")
    xs, us = displacement_profile(x_ref, d, grips, shift)
    b.plot(x_ref, u, ".", color="0.75", ms=2, label="segments")
    b.plot(xs, us, "o-", color="C0", ms=3, label="binned mean")
    line = np.linspace(x_ref.min(), x_ref.max(), 200)
    b.plot(line, affine_profile(line, grips), "k--", lw=1, label="uniform stretch")
    for g in grips:
        b.axvline(g, color="0.4", lw=0.8, ls=":")
    b.set(xlim=a.get_xlim(), ylim=(-1.6, 1.6), xlabel="x at strain 0 [L]", ylabel="u_x / u_grip")
    b.grid(alpha=0.3)
    b.legend(fontsize="small", loc="upper left")
    b.set_title("(b) x-displacement profile (a fracture zone is a step)", fontsize="medium")
    if title:
        fig.suptitle(title)
    return _save(fig, path)


def sheet_reference(frame, path: str | Path, grips: tuple[float, float], title: str = "") -> Path:
    """The strain-0 frame of a pull, the reference of :func:`sheet_map`: its segments seen
    from above as there, coloured by fiber, the grip planes at ``grips``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 6))
    cmap = plt.get_cmap("tab20")
    fiber = np.unique(frame.columns["mol"], return_inverse=True)[1]
    _top_view(ax, frame, cmap(fiber % 20), grips)
    ax.set_title(title or "reference (strain 0)")
    return _save(fig, path)


def plot_bars(x: np.ndarray, heights: np.ndarray, xlabel: str, ylabel: str, path: str | Path, title: str = "") -> Path:
    """A bar chart (e.g. a distribution over integer values ``x``)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.bar(x, heights)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3, axis="y")
    if title:
        ax.set_title(title)
    return _save(fig, path)


def plot_errorbars(curves: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]], xlabel: str, ylabel: str,
                   path: str | Path, title: str = "") -> Path:
    """Labelled points ``(x, y, err)``, ``y +/- err`` against ``x`` (a sweep: one point
    per parameter value; several sweeps on one axis)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for label, (x, y, err) in curves.items():
        order = np.argsort(x)
        ax.errorbar(x[order], y[order], yerr=np.nan_to_num(err[order]), marker="o", capsize=3, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if len(curves) > 1:
        ax.legend(fontsize="small")
    if title:
        ax.set_title(title)
    return _save(fig, path)
