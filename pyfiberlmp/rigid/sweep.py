"""Hydrodynamics and shape measures of one fiber, the sweep over a scene, its checks and
plots."""

from __future__ import annotations

import time
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .measures import curl_index, friction_invariant_i3, kink_index
from .orbits import intrinsic_viscosity_ensemble, jeffery_parameter, orbit_period
from .resistance import ShellFit, tube_resistance
from .scene import EnsembleSpec, ModelSpec, ShapeStudy
from .shapes import Centreline

__all__ = ["FiberResult", "ImplausibleResultWarning", "analyse_fiber", "check_result",
           "sweep_shapes", "plot_results", "RESIDUAL_TOL", "STEP_TOL", "B_RANGE",
           "ETA_MIN"]

# Averaging window (strain) when a body shows no tumbling within the search limit.
_FALLBACK_STRAIN = 200.0

# Extrapolation guards, on the scaled resistance entries (resistance.ShellFit). The
# least-squares misfit, when there are more shells than fit parameters: a smooth
# dependence on the bead radius leaves ~0.002-0.003 on the catalog's shapes at spacings
# 0.7-0.45 b. The extrapolation step beyond the finest shell, always: healthy coarse
# series step 0.2-0.5 (the stresslet entries move most); a shell that lost beads gives
# a small change of bead radius with a large change of resistance, and steps of 3 and
# more (the U at r_p = 5 when its shells lost the beads on the inside of the bend). The
# change between the two finest shells is reported too.
RESIDUAL_TOL = 0.01
STEP_TOL = 1.0
# Jeffery B of the catalog's shape families: all are elongated open fibers, which
# align with the flow and tumble as prolate bodies do (0 < B < 1; Bretherton 1962);
# B <= 0 would be an oblate body.
B_RANGE = {"straight": (0.0, 1.0), "arc": (0.0, 1.0), "helix": (0.0, 1.0),
           "kinked": (0.0, 1.0), "points": (0.0, 1.0)}
# Isotropic-ensemble [eta] of elongated bodies lies above the sphere's 2.5 (prolate
# spheroids p = 2-10: 2.57-3.50; a single log-rolling orbit can be lower, an ensemble of
# the catalog's slender fibers does not come near it).
ETA_MIN = 2.5


class ImplausibleResultWarning(UserWarning):
    """A sweep result failed an extrapolation or plausibility check (see its flags)."""


@dataclass(frozen=True)
class FiberResult:
    """Hydrodynamic summary of one rigid fiber (JSON-able via ``dataclasses.asdict``).

    ``fit_residual`` / ``fit_last_change`` / ``fit_step`` are the extrapolation's
    quality measures (``resistance.ShellFit``); ``flags`` names the failed checks
    (``check_result``), empty when all pass. ``shell_seconds`` is the solve time of each
    shell (``n_beads`` beads); ``seconds`` the whole analysis of this fiber.
    """

    shape: str
    kind: str
    aspect_ratio: float
    radius: float
    curl_index: float
    kink_index: float
    i3: float
    jeffery_b: float
    period: float | None
    intrinsic_viscosity: float
    intrinsic_viscosity_stderr: float
    n_beads: list[int]
    shell_seconds: list[float]
    fit_residual: float | None
    fit_last_change: float
    fit_step: float
    flags: list[str]
    seconds: float


def check_result(kind: str, fit: ShellFit, jeffery_b: float,
                 intrinsic_viscosity: float) -> list[str]:
    """Names of the failed checks: ``residual``, ``step``, ``B``, ``eta``.

    ``residual`` (only for an overdetermined fit) against ``RESIDUAL_TOL``, ``step``
    against ``STEP_TOL``, ``B`` against ``B_RANGE[kind]``, [eta] against ``ETA_MIN``.
    """
    flags = []
    if fit.residual is not None and fit.residual > RESIDUAL_TOL:
        flags.append("residual")
    if fit.step > STEP_TOL:
        flags.append("step")
    lo, hi = B_RANGE[kind]
    if not lo < jeffery_b < hi:
        flags.append("B")
    if intrinsic_viscosity < ETA_MIN:
        flags.append("eta")
    return flags


def analyse_fiber(name: str, kind: str, centreline: Centreline, aspect_ratio: float,
                  model: ModelSpec, ensemble: EnsembleSpec) -> FiberResult:
    """Resistance, measures and isotropic-ensemble [eta] of one fiber, checked.

    The radius follows from ``aspect_ratio = L / (2 b)`` with ``L`` the contour length.
    A failed check (``check_result``) is listed in ``flags`` and warned about
    (``ImplausibleResultWarning``). An extrapolated resistance that is not positive
    definite is flagged ``not_positive``; its B, I3 and [eta] are NaN.
    """
    t0 = time.perf_counter()
    radius = centreline.length / (2.0 * aspect_ratio)
    fit = tube_resistance(centreline, radius, model.eta, model.spacings, model.order,
                          model.caps)
    res = fit.resistance
    nan = float("nan")
    period: float | None = None
    if np.linalg.eigvalsh(res.matrix)[0] > 0.0:
        try:
            period = orbit_period(res, dstrain=ensemble.dstrain,
                                  max_strain=10 * _FALLBACK_STRAIN)
            window = ensemble.periods * period
        except RuntimeError:
            window = _FALLBACK_STRAIN
        est = intrinsic_viscosity_ensemble(res, window, ensemble.orientations,
                                           ensemble.replicates, dstrain=ensemble.dstrain)
        b, i3, eta, eta_err = (jeffery_parameter(res), friction_invariant_i3(res.A),
                               est.mean, est.stderr)
        flags = check_result(kind, fit, b, eta)
    else:
        # No dissipation is negative: the extrapolation itself has failed.
        b, i3, eta, eta_err = nan, nan, nan, nan
        flags = ["not_positive"] + check_result(kind, fit, 0.5, ETA_MIN)
    if flags:
        warnings.warn(f"{name} r_p={aspect_ratio:g}: failed {', '.join(flags)} "
                      f"(residual {fit.residual}, step {fit.step:.3g}, "
                      f"B {b:.3f}, [eta] {eta:.3f})", ImplausibleResultWarning,
                      stacklevel=2)
    return FiberResult(
        shape=name, kind=kind, aspect_ratio=aspect_ratio, radius=radius,
        curl_index=curl_index(centreline), kink_index=kink_index(centreline),
        i3=i3, jeffery_b=b, period=period,
        intrinsic_viscosity=eta, intrinsic_viscosity_stderr=eta_err,
        n_beads=[int(n) for n in fit.n_beads],
        shell_seconds=[float(t) for t in fit.seconds], fit_residual=fit.residual,
        fit_last_change=fit.last_change, fit_step=fit.step, flags=flags,
        seconds=time.perf_counter() - t0)


def sweep_shapes(scene: ShapeStudy) -> list[dict]:
    """Analyse every shape at every aspect ratio; one JSON-able dict per fiber."""
    out = []
    for spec in scene.shapes:
        c = spec.centreline(scene.model.length)
        for ar in spec.aspect_ratios:
            out.append(asdict(analyse_fiber(spec.name, spec.kind, c, ar, scene.model,
                                            scene.ensemble)))
    return out


# [eta] is plotted against these result fields.
_MEASURES = (("curl_index", "curl index L/R - 1"), ("kink_index", "kink index (1/length)"),
             ("i3", "I3 = l1 l2 l3 / l3^3"))


def plot_results(results: list[dict], path: Path) -> Path:
    """[eta] +- standard error against each shape measure, one row per aspect ratio.

    One marker series per shape; flagged results (``FiberResult.flags``) are drawn
    hollow.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ratios = sorted({r["aspect_ratio"] for r in results})
    names = list(dict.fromkeys(r["shape"] for r in results))
    fig, axes = plt.subplots(len(ratios), len(_MEASURES), squeeze=False,
                             figsize=(4.2 * len(_MEASURES), 3.2 * len(ratios)))
    for row, ar in zip(axes, ratios):
        for ax, (key, label) in zip(row, _MEASURES):
            for k, name in enumerate(names):
                for r in results:
                    if r["shape"] != name or r["aspect_ratio"] != ar:
                        continue
                    ax.errorbar([r[key]], [r["intrinsic_viscosity"]],
                                yerr=[r["intrinsic_viscosity_stderr"]], fmt="o", capsize=3,
                                color=f"C{k % 10}", mfc="none" if r["flags"] else None,
                                label=name)
            ax.set_xlabel(label)
        row[0].set_ylabel(f"[eta], r_p = {ar:g}")
        row[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
