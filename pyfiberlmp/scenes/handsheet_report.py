"""The outcome of a handsheet (:mod:`pyfiberlmp.scenes.handsheet`): the summary, CSV
files and plots of one run, and the report of a sweep."""
from __future__ import annotations

import math
import typing
from pathlib import Path

import numpy as np

from ..fibers import quat_axes
from ..handsheet import LoadSearch, Pull, Rest, grips
from ..render import binned, plot_panels, plot_series, sheet_map, sheet_reference
from ..results import RunFiles, read_dump
from ..tables import check

if typing.TYPE_CHECKING:
    from .handsheet import HandsheetScene


# ---- analysis --------------------------------------------------------------------

def initial_slope(x: np.ndarray, y: np.ndarray, upto: float) -> float:
    """Least-squares slope of y over x in [0, upto] (the drag at zero strain is the intercept)."""
    sel = x <= upto + 1e-12
    check(sel.sum() >= 2, "elongation.modulus_strain", f"holds {sel.sum()} samples; need >= 2 (raise it)")
    return float(np.polyfit(x[sel], y[sel], 1)[0])


def phi_profile(scene: HandsheetScene, seg: dict, z_top: float, bins: int = 12,
                points: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """phi(z) between screen and piston: each segment's volume 2 pi b^2 l spread over
    ``points`` points along its axis, binned in z."""
    p = quat_axes(seg["quat"])
    s = (np.arange(points) + 0.5) / points * 2 - 1
    z = seg["x"][:, 2, None] + s[None] * (seg["d_hl"] * p[:, 2])[:, None]
    w = np.repeat((2 * math.pi * seg["radius"]**2 * seg["d_hl"] / points)[:, None], points, axis=1)
    edges = np.linspace(0.0, z_top, bins + 1)
    vol, _ = np.histogram(z.ravel(), bins=edges, weights=w.ravel())
    return 0.5 * (edges[1:] + edges[:-1]), vol / (scene.sheet.zeta**2 * np.diff(edges))


# ---- the summary of a run -------------------------------------------------------

def report(scene: HandsheetScene, files: RunFiles, search: LoadSearch, rest: Rest, pull: Pull, wall: dict) -> dict:
    """The summary, CSV files and plots of one handsheet (in the current folder)."""
    name, f, el = scene.scene.name, scene.fibers, scene.elongation
    n, b = scene.n_fibers, f.radius
    t_eta = pull.tension / b                        # T / (eta0 u_p L) with u_p = b, eta0 = L = 1
    t_ey = pull.tension / f.youngs_b2
    np.savetxt(files.path("-formation.csv"), rest.samples, delimiter=",", comments="", fmt="%.17g",
               header="time,z_piston,v_piston,screen_force,piston_force,dt")
    np.savetxt(files.path("-tension.csv"), np.column_stack([pull.strain, pull.tension, t_eta, t_ey, pull.contacts]),
               delimiter=",", comments="", fmt="%.17g", header="strain,T,T_over_eta0_up_L,T_over_EY_b2,contacts")
    # the curve starts with the pull: the sample before it is the grips' first drive, not a pulled state
    eps = pull.strain[1:]
    xs, ye = binned(eps, t_eta[1:], el.bin_strain)
    _, yy = binned(eps, t_ey[1:], el.bin_strain)
    np.savetxt(files.path("-curve.csv"), np.column_stack([xs, ye, yy]), delimiter=",", comments="", fmt="%.17g",
               header="strain,T_over_eta0_up_L,T_over_EY_b2")
    zc, phi_z = phi_profile(scene, rest.segments, rest.z_piston)
    np.savetxt(files.path("-profile.csv"), np.column_stack([zc, phi_z]), delimiter=",", comments="", fmt="%.17g",
               header="z,phi")
    peak = int(np.argmax(yy))
    seg = rest.segments
    p = quat_axes(seg["quat"])
    reach = seg["d_hl"] * np.abs(p[:, 2]) + seg["radius"]
    extent = float((seg["x"][:, 2] + reach).max() - (seg["x"][:, 2] - reach).min())
    out = dict(scene=name, kind=scene.scene.kind, n_fibers=n, n_segments=n * f.n_seg, aspect_ratio=f.aspect_ratio,
               stiffness=f.stiffness, shape=f.shape, theta_eq=f.bend, phi_eq=f.phi_eq, mu_s=scene.contacts.mu_s,
               mu_k=scene.contacts.mu_k, zeta=scene.sheet.zeta,
               load=search.load, load_trials=[dict(load=m, phi=p_) for m, p_ in search.trials],
               phi=rest.phi, phi_target=scene.sheet.phi, phi_tol=scene.sheet.phi_tol, piston_rested=rest.rested,
               piston_push_over_load=float(rest.samples[-1, 4] / search.load),
               screen_force_over_load=float(rest.samples[-1, 3] / search.load),
               formation_time=rest.time, z_piston=rest.z_piston, thickness=rest.z_piston,
               thickness_diameters=rest.z_piston / (2 * b), fiber_extent_diameters=extent / (2 * b),
               min_gap_screen=rest.min_gap_screen, min_gap_piston=rest.min_gap_piston,
               contacts_per_fiber_formed=2 * rest.contacts / n,
               contacts_per_fiber=2 * float(pull.contacts[0]) / n, contacts_per_fiber_end=2 * float(pull.contacts[-1]) / n,
               gauge=pull.gauge, cut_x=pull.cut_x, strain=float(pull.strain[-1]),
               modulus_eta=initial_slope(eps, t_eta[1:], el.modulus_strain),
               modulus_EY=initial_slope(eps, t_ey[1:], el.modulus_strain),
               strength_eta=float(ye[peak]), strength_EY=float(yy[peak]), strain_at_strength=float(xs[peak]),
               wall_seconds=wall["formation"] + wall["elongation"], wall_seconds_formation=wall["formation"],
               wall_seconds_elongation=wall["elongation"],
               formation_restart=rest.restart, elongation_restart=pull.restart)
    plot_panels(xs, {"T / (eta0 u_p L)": ye, "T / (E_Y b^2)": yy}, "strain", files.path("-curve.png"),
                f"{name}: phi {rest.phi:.3g}, S_eff {f.stiffness:g}, mu_s {scene.contacts.mu_s:g}",
                {"strength": float(xs[peak])})
    plot_series(zc, {"phi(z)": phi_z}, "z [L]", files.path("-profile.png"), f"{name}: formed sheet")
    grip = grips(scene)
    pictures = snapshot_maps(name, [(eps, read_dump(dump)[-1]) for eps, dump in pull.snapshots], (grip.x1, grip.x2),
                             files.path)
    out["snapshots"] = [dict(strain=eps, picture=png.name, dump=dump)
                        for (eps, dump), png in zip(pull.snapshots, pictures)]
    return out


def snapshot_maps(name: str, shots: list[tuple[float, object]], planes: tuple[float, float], path) -> list[Path]:
    """The pictures ``path("-strain-K.png")`` of a pull's snapshots ``(strain, frame)``: the
    first (strain 0) as the reference of the others, each later one as its displacement map
    (render.sheet_map) since the first; ``planes``: the grips at strain 0."""
    out = []
    for k, (eps, frame) in enumerate(shots):
        png = path(f"-strain-{k}.png")
        if k == 0:
            out.append(sheet_reference(frame, png, planes, f"{name}, strain {eps:.3f}: reference\n(fibers coloured "
                                       "one by one, grips dashed)"))
        else:
            out.append(sheet_map(frame, shots[0][1], png, planes, eps, f"{name}, strain {eps:.3f}"))
    return out


# ---- the report of a sweep -------------------------------------------------------

# the caption of the snapshots in report.md
SNAPSHOTS_TEXT = ("The first replicate of each case at the strains of its snapshots: at strain 0 the sheet seen "
                  "from above, fibers coloured one by one (the reference); then (a) the same view coloured by each "
                  "segment's x-displacement since strain 0 over the grips' (-1 at one grip, +1 at the other) and "
                  "(b) that ratio binned in x at strain 0, against the uniform stretch (dashed): a fracture zone "
                  "across x between the grips is a step of the profile, where the colour turns over a narrow band.")


def plot_group_curves(cases: list[dict], curves: dict[int, list[np.ndarray]], path: Path) -> Path:
    """The sweep's tensile curves, one row of panels per group (a case in two groups, the
    base, in both), T / (eta0 u_p L) left and T / (E_Y b^2) right: each case's replicate
    mean, the replicates' range shaded.  ``curves``: per run case, its replicates' binned
    curves (columns strain, T / (eta0 u_p L), T / (E_Y b^2))."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = list(dict.fromkeys(c["group"] for c in cases))
    fig, axes = plt.subplots(len(groups), 2, figsize=(10, 3.2 * len(groups)), squeeze=False)
    for row, group in zip(axes, groups):
        for k, c in enumerate(c for c in cases if c["group"] == group):
            reps = curves.get(c["case"] if c["same_as"] is None else c["same_as"], [])
            if not reps:
                continue
            n = min(len(r) for r in reps)
            stack = np.array([r[:n] for r in reps])
            label = ", ".join(f"{key.split('.')[1]} {v:g}" for key, v in c["parameters"].items())
            for ax, col in zip(row, (1, 2)):
                ax.plot(stack[0, :, 0], stack[:, :, col].mean(axis=0), color=f"C{k}", label=label)
                ax.fill_between(stack[0, :, 0], stack[:, :, col].min(axis=0), stack[:, :, col].max(axis=0),
                                color=f"C{k}", alpha=0.2, lw=0)
        for ax, name in zip(row, ("T / (eta0 u_p L)", "T / (E_Y b^2)")):
            ax.set(xlabel="strain", ylabel=name, title=group)
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=7)
    fig.suptitle("replicate mean, replicates' range shaded")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def write_report(scene: HandsheetScene, out: Path, cases: list[dict], curves: dict[int, list[np.ndarray]]) -> None:
    plot_group_curves(cases, curves, out / "curves.png")
    lines = [f"# Handsheet sweep {scene.scene.name}", "",
             f"{scene.sweep.replicates} replicates per case (seeds sheet.seed + K); mean +/- sample standard "
             "deviation; modulus = initial slope of T / (E_Y b^2) per strain, strength = maximum of the "
             f"curve binned over {scene.elongation.bin_strain} strain, contacts per fiber at the start of the "
             "pull, thickness between screen and piston in fiber diameters; wall time of the case (its "
             "replicates with their summaries and pictures) and of each replicate's formation and elongation.", "",
             "| case | group | parameters | runs | modulus | strength | strain at strength | contacts/fiber | phi "
             "| thickness | wall s (replicates) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in cases:
        cell = lambda k: f"{c[k]:.4g} +/- {c[k + '_spread']:.2g}"    # noqa: E731
        params = ", ".join(f"{k} = {v}" for k, v in c["parameters"].items())
        wall = (f"as case {c['same_as']}" if c["same_as"] is not None else
                f"{c['wall_seconds']:.0f} ({', '.join(f'{w:.0f}' for w in c['wall_seconds_replicates'])})")
        lines.append(f"| {c['case']} | {c['group']} | {params} | {c['replicates']} | {cell('modulus_EY')} | "
                     f"{cell('strength_EY')} | {cell('strain_at_strength')} | {cell('contacts_per_fiber')} | "
                     f"{cell('phi')} | {cell('thickness_diameters')} | {wall} |")
    for c in cases:
        if c["same_as"] is None:
            lines += [f"- case {c['case']}: {name} failed: {msg}" for name, msg in c["failed"].items()]
    lines += ["", "![curves](curves.png)", "", "## Snapshots", "", SNAPSHOTS_TEXT, ""]
    for c in cases:
        if c["same_as"] is None and c["folders"]:
            run = c["folders"][0]
            pictures = sorted((out / run).glob(f"{run}-strain-*.png"), key=lambda f: int(f.stem.rsplit("-", 1)[1]))
            lines += [f"Case {c['case']} ({run}): " + " ".join(f"![{f.stem}]({run}/{f.name})" for f in pictures), ""]
    (out / "report.md").write_text("\n".join(lines))
