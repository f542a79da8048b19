"""Validation benchmark of the rigid-fiber RPY bead-shell model (pyfiberlmp.rigid).

``run(outdir, quick)`` reports:
- time to 1% accuracy per shape (sphere, prolate spheroids, flat cylinder vs the
  boundary-integral reference),
- cost of one shell solve vs bead count (dense RPY + Cholesky, expected ~n^3),
- prolate spheroid p = 10: Jeffery period and [eta] (tumbling, log-rolling, isotropic),
- flat-ended cylinders: the boundary-integral reference (pyfiberlmp.rigid.axisym) at
  24-192 panels (observed order, limit, error of the 48 panels the tests use), and the
  bead shell (default series, a finer series, a coarse linear fit of the kind behind
  TGT) and the Tirado-Garcia de la Torre fits against that limit; for p = 2, linear and
  quadratic extrapolations over sliding windows of shells,
- Jeffery B of a straight bead-shell fiber against the free-draining segment chain,
- bead shells of curved and kinked tubes: count against 1/spacing^2 (a shell that
  loses the beads on the inside of a bend falls below it),
- the U (arc 180) at r_p = 5 against the 135 and 240 degree arcs, at the shipped
  scene's spacings and converged (default series, quadratic),
- the shipped catalog (inputs/rigid_shapes.toml) at r_p = 50: time per shape, bead
  counts, solve cost against bead count.
"""

from __future__ import annotations

import time
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from pyfiberlmp.model import chain_jeffery_ratio, jeffery_period, spheroid_functions
from pyfiberlmp.rigid import axisym, orbits, reference, shapes
from pyfiberlmp.rigid.beads import spheroid_shell, tube_shell
from pyfiberlmp.scenes import load_scene
from pyfiberlmp.rigid.sweep import analyse_fiber
from pyfiberlmp.rigid.resistance import (
    DEFAULT_SPACINGS,
    GrandResistance,
    shell_resistance,
    spheroid_resistance,
    to_five,
    tube_resistance,
)

Z = np.array([0.0, 0.0, 1.0])
# Refinement levels: multiples of the default spacings, coarse to fine.
_LEVELS = (1.6, 1.3, 1.0, 0.85)
_COARSE_LINEAR = (0.55, 0.42, 0.32)
_CATALOG = Path(__file__).resolve().parents[1] / "inputs" / "rigid_shapes.toml"


def _spheroid_errors(res, p: float) -> dict:
    """Relative errors of A_par, A_perp, C_perp, YH against Kim & Karrila (b = 1)."""
    c = spheroid_functions(p, 1.0)
    e = np.zeros((3, 3))
    e[0, 2] = e[2, 0] = 1.0
    torque = (res.coupling_torque_strain @ to_five(e))[1]
    vals = {
        "A_par": (res.A[2, 2], 6 * np.pi * p * c['XA']),
        "A_perp": (res.A[0, 0], 6 * np.pi * p * c['YA']),
        "C_perp": (res.C[0, 0], 8 * np.pi * p**3 * c['YC']),
    }
    if p > 1:
        vals["H"] = (torque, 8 * np.pi * p**3 * c['YH'])
        vals["C_par"] = (res.C[2, 2], 8 * np.pi * p**3 * c['XC'])
    return {k: float(a / b - 1.0) for k, (a, b) in vals.items()}


_CYL_KEYS = ("axial", "transverse", "mean_translation", "rotation")


def _shell_cylinder(res) -> dict:
    """Axial, transverse, orientation-averaged and end-over-end friction of a shell
    cylinder (axis x)."""
    return {"axial": float(res.A[0, 0]), "transverse": float(res.A[1, 1]),
            "mean_translation": float(3.0 / np.trace(np.linalg.inv(res.A))),
            "rotation": float(res.C[1, 1])}


def _cylinder_errors(values: dict, ref: dict) -> dict:
    return {k: float(values[k] / ref[k] - 1.0) for k in values if k in ref}


def _bem_cylinder(p: float, panels) -> dict:
    """Boundary-integral friction of the cylinder p = L/d (radius 1) at several panel
    counts; observed order of the error and Richardson limit from the three finest."""
    c = axisym.cylinder_curve(2.0 * p, 1.0)
    sols, secs = [], []
    for n in panels:
        t0 = time.process_time()
        sols.append(axisym.axisym_friction(c, n))
        secs.append(time.process_time() - t0)
    npan = np.array([s.panels for s in sols], float)
    out = {"p": p, "panels": npan.astype(int).tolist(), "cpu_seconds": secs, "limit": {},
           "order": {}, "error_48": {}}
    for k in _CYL_KEYS:
        v = np.array([getattr(s, k) for s in sols])
        d1, d2 = v[-2] - v[-3], v[-1] - v[-2]
        ratio = npan[-1] / npan[-2]
        order = float(np.log(d1 / d2) / np.log(npan[-2] / npan[-3])) if d1 * d2 > 0 else 2.0
        limit = float(v[-1] + d2 / (ratio**order - 1.0))
        out["limit"][k], out["order"][k] = limit, order
        out[k] = v.tolist()
        i48 = int(np.argmin(np.abs(npan - 48)))
        out["error_48"][k] = float(v[i48] / limit - 1.0)
    return out


def _pct(errors: dict, key: str) -> str:
    return f"{100 * errors[key]:+.2f}%" if key in errors else "-"


def _tgt_cylinder(p: float) -> dict:
    length, d = 2.0 * p, 2.0
    return {"mean_translation": reference.cylinder_translational_friction(length, d),
            "rotation": reference.cylinder_rotational_friction(length, d)}


def _time_to_accuracy(name: str, build, errors, levels) -> dict:
    rows = []
    for lev in levels:
        t0 = time.perf_counter()
        fit = build(tuple(lev * h for h in DEFAULT_SPACINGS))
        dt = time.perf_counter() - t0
        err = errors(fit.resistance)
        rows.append({"level": lev, "max_beads": int(fit.n_beads.max()), "seconds": dt,
                     "errors": err, "max_abs_error": max(abs(v) for v in err.values())})
    # Ring rounding makes the error non-monotonic: take the first level from which
    # every finer level also stays within 1%.
    ok = [r["max_abs_error"] < 0.01 for r in rows]
    first = next((i for i in range(len(rows)) if all(ok[i:])), None)
    return {"shape": name, "rows": rows,
            "seconds_to_1pct": None if first is None else rows[first]["seconds"]}


def _cost_vs_beads(spacings) -> list[dict]:
    rows = []
    for h in spacings:
        sh = spheroid_shell(1.0, 1.0, h)
        t0 = time.perf_counter()
        shell_resistance(sh)
        rows.append({"n_beads": sh.n, "seconds": time.perf_counter() - t0})
    return rows


def _spheroid10(quick: bool) -> dict:
    p = 10.0
    res = spheroid_resistance(p, 1.0, spacings=(0.4, 0.3, 0.22) if quick else
                              DEFAULT_SPACINGS).resistance
    period = orbits.orbit_period(res, dstrain=0.02)
    exact_t = jeffery_period(p, 1.0)
    tum = orbits.intrinsic_viscosity_orbit(res, orbits.quat_aligning(Z, [1, 0, 0]),
                                           period, 0.02)
    roll = orbits.intrinsic_viscosity_orbit(res, orbits.quat_aligning(Z, Z), 1.0, 0.02)
    ens = orbits.intrinsic_viscosity_ensemble(res, strain=period,
                                              n_per_replicate=32 if quick else 128,
                                              dstrain=0.02)
    ref = {"tumbling": 4.484, "log_rolling": 2.010, "isotropic": 3.497}
    got = {"tumbling": tum, "log_rolling": roll, "isotropic": ens.mean}
    return {"period": period, "period_exact": exact_t,
            "period_error": period / exact_t - 1.0,
            "eta": got, "eta_reference": ref, "isotropic_stderr": ens.stderr,
            "eta_error": {k: got[k] / ref[k] - 1.0 for k in ref}}


def _cylinders(ps, panels) -> list[dict]:
    rows = []
    for p in ps:
        bem = _bem_cylinder(p, panels)
        ref = bem["limit"]
        # long cylinders: coarser shells to stay under MAX_BEADS
        scale = 1.0 if p <= 10 else 1.3
        series = {"default": (tuple(scale * h for h in DEFAULT_SPACINGS), 2)}
        if p <= 5:
            series["finer (x0.85)"] = (tuple(0.85 * h for h in DEFAULT_SPACINGS), 2)
        series["coarse linear"] = (_COARSE_LINEAR, 1)
        shell = {}
        for label, (sp, order) in series.items():
            fit = tube_resistance(shapes.Centreline.straight(2.0 * p), 1.0, caps="flat",
                                  spacings=sp, order=order)
            shell[label] = {"max_beads": int(fit.n_beads.max()),
                            "errors": _cylinder_errors(_shell_cylinder(fit.resistance), ref)}
        rows.append({"p": p, "bem": bem, "spacing_scale": scale, "shell": shell,
                     "tgt": _cylinder_errors(_tgt_cylinder(p), ref)})
    return rows


def _cylinder_extrapolation(p: float, spacings, ref: dict) -> dict:
    """Shells of one cylinder at many spacings, extrapolated by linear and quadratic fits in
    the bead radius over sliding windows of four shells, against the reference."""
    c = shapes.Centreline.straight(2.0 * p)
    shells = [tube_shell(c, 1.0, h, "flat") for h in spacings]
    vals = [_shell_cylinder(GrandResistance(shell_resistance(sh), 1.0, sh.volume, sh.centre))
            for sh in shells]
    s = np.array([sh.radius for sh in shells])
    windows = []
    for lo in range(len(shells) - 3):
        row = {"spacings": [spacings[lo], spacings[lo + 3]]}
        for order in (1, 2):
            fitted = {k: float(np.polyfit(s[lo:lo + 4], [v[k] for v in vals[lo:lo + 4]],
                                          order)[-1]) for k in _CYL_KEYS}
            row[f"order{order}"] = _cylinder_errors(fitted, ref)
        windows.append(row)
    return {"p": p, "n_beads": [sh.n for sh in shells], "bead_radius": s.tolist(),
            "shell_errors": [_cylinder_errors(v, ref) for v in vals], "windows": windows}


def _jeffery_b(aspect_ratios, n_segs) -> list[dict]:
    rows = []
    for rp in aspect_ratios:
        length, b = 2.0 * rp, 1.0  # r_p = L / (2 b)
        res = tube_resistance(shapes.Centreline.straight(length), b,
                              spacings=_COARSE_LINEAR, order=1).resistance
        b_shell = orbits.jeffery_parameter(res)
        row = {"r_p": rp, "B_shell": b_shell, "r_e_shell": reference.aspect_ratio_from_b(b_shell)}
        for n in n_segs:
            l_seg = length / (2 * n)
            # segments shorter than wide would be oblate: outside the prolate formulas
            r_e = chain_jeffery_ratio(n, l_seg, b) if l_seg >= b else None
            row[f"B_free_draining_N{n}"] = None if r_e is None else reference.jeffery_b(r_e)
            row[f"r_e_free_draining_N{n}"] = r_e
        rows.append(row)
    return rows


def _shape_family(rp_list, spacings) -> list[dict]:
    """Bead counts of arcs 0-330 deg, a helix and kinked fibers; growth vs 1/h^2."""
    family = {f"arc{a}": (shapes.Centreline.arc(1.0, np.deg2rad(a)) if a else shapes.Centreline.straight(1.0))
              for a in (0, 45, 90, 135, 180, 240, 300, 330)}
    family["helix"] = shapes.Centreline.helix(1.0, 0.08, 0.35)
    family["kinked"] = shapes.Centreline.kinked(1.0, [0.33, 0.66], np.deg2rad([40.0, -60.0]))
    family["kink120"] = shapes.Centreline.kinked(1.0, [0.5], [np.deg2rad(120.0)])
    rows = []
    for rp in rp_list:
        b = 1.0 / (2.0 * rp)
        for name, c in family.items():
            n = [tube_shell(c, b, h * b).n for h in spacings]
            ratio = [(n[i + 1] / n[i]) / (spacings[i] / spacings[i + 1]) ** 2
                     for i in range(len(n) - 1)]
            rows.append({"shape": name, "r_p": rp, "n_beads": n, "growth_over_h2": ratio})
    return rows


def _u_between(quick: bool) -> list[dict]:
    """[eta], I3, B of the 135, 180, 240 deg arcs at r_p = 5, coarse and converged."""
    scene = load_scene(_CATALOG)
    series = {"catalog": (scene.model.spacings, scene.model.order)}
    if not quick:
        series["converged"] = (DEFAULT_SPACINGS, 2)
    rows = []
    for label, (sp, order) in series.items():
        model = replace(scene.model, spacings=tuple(sp), order=order)
        for ang in (135, 180, 240):
            r = analyse_fiber(f"arc{ang}", "arc", shapes.Centreline.arc(1.0, np.deg2rad(ang)), 5.0,
                              model, scene.ensemble)
            rows.append({"series": label, **asdict(r)})
    return rows


def _catalog_scale(rp: float) -> dict:
    """The shipped catalog at aspect ratio ``rp``: rows, and the solve cost exponent."""
    scene = load_scene(_CATALOG)
    rows = [asdict(analyse_fiber(s.name, s.kind, s.centreline(scene.model.length), rp,
                                 scene.model, scene.ensemble)) for s in scene.shapes]
    n = np.concatenate([r["n_beads"] for r in rows]).astype(float)
    t = np.concatenate([r["shell_seconds"] for r in rows])
    return {"r_p": rp, "rows": rows,
            "cost_exponent": float(np.polyfit(np.log(n), np.log(t), 1)[0])}


def _plots(outdir: Path, conv: list[dict], cost: list[dict]) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for c in conv:
        a1.loglog([r["seconds"] for r in c["rows"]], [r["max_abs_error"] for r in c["rows"]],
                  "o-", label=c["shape"])
    a1.axhline(0.01, color="k", lw=0.8, ls="--")
    a1.set_xlabel("time per extrapolated resistance (s)")
    a1.set_ylabel("max relative error")
    a1.legend(fontsize=7)
    n = np.array([r["n_beads"] for r in cost], float)
    t = np.array([r["seconds"] for r in cost])
    a2.loglog(n, t, "o-")
    a2.set_xlabel("beads per shell")
    a2.set_ylabel("shell solve time (s)")
    fig.tight_layout()
    path = outdir / "rigid_convergence.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [str(path)]


def run(outdir: Path, quick: bool = False) -> dict:
    """Run the benchmark; figures go to ``outdir``."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    levels = _LEVELS[:3] if quick else _LEVELS
    conv = [_time_to_accuracy("sphere", lambda sp: spheroid_resistance(1.0, 1.0, spacings=sp),
                              lambda r: _spheroid_errors(r, 1.0), levels)]
    for p in ((2.0, 5.0) if quick else (2.0, 5.0, 10.0)):
        conv.append(_time_to_accuracy(
            f"spheroid p={p:g}", lambda sp, p=p: spheroid_resistance(p, 1.0, spacings=sp),
            lambda r, p=p: _spheroid_errors(r, p), levels))
    cyl = _cylinders((2.0, 5.0) if quick else (2.0, 3.0, 5.0, 10.0, 20.0),
                     (24, 48, 96) if quick else (24, 48, 96, 192))
    ref5 = next(c["bem"]["limit"] for c in cyl if c["p"] == 5.0)
    cyl_fits = _cylinder_extrapolation(
        2.0, (0.64, 0.52, 0.40, 0.32) if quick else (0.64, 0.52, 0.40, 0.32, 0.26, 0.21, 0.18, 0.15),
        next(c["bem"]["limit"] for c in cyl if c["p"] == 2.0))
    conv.append(_time_to_accuracy(
        "cylinder p=5 (vs boundary integral)",
        lambda sp: tube_resistance(shapes.Centreline.straight(10.0), 1.0, spacings=sp, caps="flat"),
        lambda r: _cylinder_errors(_shell_cylinder(r), ref5), levels))
    cost = _cost_vs_beads((0.3, 0.2, 0.15, 0.12) if quick else (0.2, 0.15, 0.12, 0.1, 0.085, 0.07))
    slope = float(np.polyfit(np.log([r["n_beads"] for r in cost[-3:]]),
                             np.log([r["seconds"] for r in cost[-3:]]), 1)[0])
    sph10 = _spheroid10(quick)
    jb = _jeffery_b((5.0, 10.0) if quick else (5.0, 10.0, 20.0), (1, 2, 5, 10))
    family = _shape_family((5.0, 10.0) if quick else (5.0, 10.0, 20.0, 50.0),
                           load_scene(_CATALOG).model.spacings)
    u_check = _u_between(quick)
    scale = _catalog_scale(20.0 if quick else 50.0)
    results = {"convergence": conv, "cost": cost, "cost_exponent": slope,
               "spheroid_p10": sph10, "cylinders": cyl, "cylinder_fits": cyl_fits, "jeffery_b": jb,
               "shape_family": family, "u_between": u_check, "catalog_scale": scale,
               "quick": quick, "seconds": time.perf_counter() - t_start}
    figures = _plots(outdir, conv, cost)
    return {"name": "rigid", "results": results, "markdown": _markdown(results),
            "figures": figures}


def _markdown(r: dict) -> str:
    out = ["## Rigid fibers: RPY bead-shell model", "",
           "Extrapolated grand resistance (default: 4 shells, quadratic in bead radius).",
           "", "### Time to 1% accuracy", "",
           "| shape | level | max beads | time (s) | max error |", "|---|---|---|---|---|"]
    for c in r["convergence"]:
        for row in c["rows"]:
            out.append(f"| {c['shape']} | {row['level']} | {row['max_beads']} | "
                       f"{row['seconds']:.2f} | {100 * row['max_abs_error']:.2f}% |")
    out += ["", "Seconds to reach 1%: " + ", ".join(
        f"{c['shape']}: {'not reached' if c['seconds_to_1pct'] is None else '%.2f' % c['seconds_to_1pct']}"
        for c in r["convergence"]), ""]
    out += ["### Cost vs bead count (one shell: dense RPY build + Cholesky)", "",
            "| beads | time (s) |", "|---|---|"]
    out += [f"| {c['n_beads']} | {c['seconds']:.3f} |" for c in r["cost"]]
    out += ["", f"Fitted exponent (largest three): {r['cost_exponent']:.2f} (O(n^3) expected).", ""]
    s = r["spheroid_p10"]
    out += ["### Prolate spheroid p = 10", "",
            f"Jeffery period gammadot T = {s['period']:.3f} (exact {s['period_exact']:.3f}, "
            f"{100 * s['period_error']:+.2f}%).", "", "| [eta] | model | reference | error |",
            "|---|---|---|---|"]
    for k in s["eta_reference"]:
        out.append(f"| {k} | {s['eta'][k]:.3f} | {s['eta_reference'][k]:.3f} | "
                   f"{100 * s['eta_error'][k]:+.2f}% |")
    out += ["", f"Isotropic standard error: {s['isotropic_stderr']:.4f}.", "",
            "### Flat-ended cylinders: boundary-integral reference", "",
            "Axisymmetric single-layer solver (pyfiberlmp.rigid.axisym), radius 1, "
            "p = L/d. Limit: Richardson from the three finest panel counts with the "
            "observed order.", "",
            "| p | panels | f_axial | f_transverse | f_t = 3/tr(A^-1) | f_rot | order (ax, tr, rot) "
            "| 48-panel error (max) | CPU s (finest) |", "|---|---|---|---|---|---|---|---|---|"]
    for c in r["cylinders"]:
        b = c["bem"]
        lim, od = b["limit"], b["order"]
        out.append(f"| {c['p']:g} | {b['panels']} | {lim['axial']:.4f} | {lim['transverse']:.4f} | "
                   f"{lim['mean_translation']:.4f} | {lim['rotation']:.3f} | "
                   f"{od['axial']:.2f}, {od['transverse']:.2f}, {od['rotation']:.2f} | "
                   f"{100 * max(abs(e) for e in b['error_48'].values()):.3f}% | "
                   f"{b['cpu_seconds'][-1]:.1f} |")
    out += ["", "### Flat-ended cylinders against the boundary-integral limit", "",
            "Relative error of the bead shell (default series; a finer one, spacings x0.85; "
            f"coarse linear = spacings {_COARSE_LINEAR} x radius, linear fit, the kind of "
            "extrapolation behind TGT) and of the Tirado-Martinez-Garcia de la Torre (1984) "
            "fits.", "",
            "| p | model | max beads | f_axial | f_transverse | f_t | f_rot |",
            "|---|---|---|---|---|---|---|"]

    for c in r["cylinders"]:
        for label, sh in c["shell"].items():
            e = sh["errors"]
            out.append(f"| {c['p']:g} | shell {label} | {sh['max_beads']} | {_pct(e, 'axial')} | "
                       f"{_pct(e, 'transverse')} | {_pct(e, 'mean_translation')} | {_pct(e, 'rotation')} |")
        e = c["tgt"]
        out.append(f"| {c['p']:g} | TGT fit | - | - | - | {_pct(e, 'mean_translation')} | "
                   f"{_pct(e, 'rotation')} |")
    f = r["cylinder_fits"]
    out += ["", f"### Extrapolation in bead radius, cylinder p = {f['p']:g}", "",
            "Fits over four consecutive shells (spacings in units of the radius) against the "
            "boundary-integral limit: linear (the extrapolation behind TGT) and quadratic "
            "(the default). Single shells are noisy at ~0.1% (integer ring counts).", "",
            "| spacings | linear f_t | linear f_rot | quadratic f_t | quadratic f_rot |",
            "|---|---|---|---|---|"]
    out += [f"| {w['spacings'][0]:.2f}-{w['spacings'][1]:.2f} | "
            f"{_pct(w['order1'], 'mean_translation')} | {_pct(w['order1'], 'rotation')} | "
            f"{_pct(w['order2'], 'mean_translation')} | {_pct(w['order2'], 'rotation')} |"
            for w in f["windows"]]
    out += ["", "### Jeffery B: bead-shell straight fiber vs free-draining segment chain", "",
            "Round-capped tube, centreline length L, r_p = L/(2b); free-draining chain of N "
            "spheroidal segments a = l = L/(2N), b (docs/model.md section 3). Reported, not "
            "asserted.", ""]
    keys = [k for k in r["jeffery_b"][0] if k.startswith("B_free")]
    out.append("| r_p | B shell (r_e) | " + " | ".join(k.replace("B_free_draining_", "free-draining ")
                                                    for k in keys) + " |")
    out.append("|---" * (2 + len(keys)) + "|")
    for row in r["jeffery_b"]:
        out.append(f"| {row['r_p']:g} | {row['B_shell']:.4f} ({row['r_e_shell']:.2f}) | " + " | ".join(
            "n/a" if row[k] is None else f"{row[k]:.4f} ({row['r_e' + k[1:]]:.2f})"
            for k in keys) + " |")
    out += _shape_markdown(r)
    out += ["", f"Total benchmark time {r['seconds']:.0f} s{' (quick)' if r['quick'] else ''}.", ""]
    return "\n".join(out)


def _shape_markdown(r: dict) -> list[str]:
    """Markdown of the curved-shape sections (bead growth, U check, catalog scale)."""
    out = ["", "### Bead shells of curved and kinked tubes", "",
            "Bead count growth between successive spacings of the shipped scene, divided "
            "by the 1/h^2 expectation (1 = exact).", "",
            "| shape | r_p | beads | growth / (1/h^2) |", "|---|---|---|---|"]
    out += [f"| {f['shape']} | {f['r_p']:g} | {f['n_beads']} | "
            + ", ".join(f"{g:.3f}" for g in f["growth_over_h2"]) + " |"
            for f in r["shape_family"]]
    out += ["", "### The U (arc 180) at r_p = 5 between the 135 and 240 degree arcs", "",
            "| series | shape | [eta] | I3 | B | beads | step | flags |",
            "|---|---|---|---|---|---|---|---|"]
    out += [_row_md(u, u["series"]) for u in r["u_between"]]
    c = r["catalog_scale"]
    out += ["", f"### Shipped catalog at r_p = {c['r_p']:g}", "",
            "| shape | [eta] | I3 | B | beads | shell solve (s) | total (s) | flags |",
            "|---|---|---|---|---|---|---|---|"]
    out += [f"| {x['shape']} | {x['intrinsic_viscosity']:.3f} +- "
            f"{x['intrinsic_viscosity_stderr']:.3f} | {x['i3']:.3f} | {x['jeffery_b']:.3f} | "
            f"{x['n_beads']} | {', '.join(f'{t:.1f}' for t in x['shell_seconds'])} | "
            f"{x['seconds']:.0f} | {', '.join(x['flags']) or '-'} |" for x in c["rows"]]
    out += ["", f"Shell solve time ~ n^{c['cost_exponent']:.2f} over these shells "
            "(dense RPY build O(n^2) + Cholesky O(n^3)).", ""]
    return out


def _row_md(u: dict, label: str) -> str:
    return (f"| {label} | {u['shape']} | {u['intrinsic_viscosity']:.3f} +- "
            f"{u['intrinsic_viscosity_stderr']:.3f} | {u['i3']:.3f} | {u['jeffery_b']:.3f} | "
            f"{u['n_beads']} | {u['fit_step']:.2f} | {', '.join(u['flags']) or '-'} |")


if __name__ == "__main__":
    import json
    import sys

    res = run(Path(sys.argv[1] if len(sys.argv) > 1 else "bench_out"), quick="--quick" in sys.argv)
    print(res["markdown"])
    print(json.dumps(res["figures"]))
