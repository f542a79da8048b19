"""Fiber mechanics core (segments, joints and drag, without contacts): time step
against stiffness, accuracy against step and resolution, cost per segment-step."""
from __future__ import annotations

import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

import pyfiberlmp  # noqa: E402
from pyfiberlmp.datafile import Box  # noqa: E402
from pyfiberlmp.deck import Dynamics  # noqa: E402
from pyfiberlmp.fibers import JointType, from_rest_shape, quat_axes, straight  # noqa: E402
from pyfiberlmp.model import SegmentDrag, chain_jeffery_ratio, jeffery_period, relaxation_time  # noqa: E402
from pyfiberlmp.system import FiberSystem  # noqa: E402

L, B, ETA, RATE = 10.0, 0.1, 1.0, 1.0


def _sheared_fiber(n_seg: int) -> "pyfiberlmp.fibers.Fiber":
    l = L / (2 * n_seg)
    f = from_rest_shape(n_seg, l, B, theta_eq=0.1 / n_seg)
    return f.transformed(Rotation.from_euler("z", 160, degrees=True) * Rotation.from_euler("y", 90, degrees=True),
                         np.zeros(3))


def _runs_stably(folder: Path, n_seg: int, s_eff: float, dt: float, implicit: bool, steps: int = 300) -> bool:
    l = L / (2 * n_seg)
    sysm = FiberSystem(folder, [_sheared_fiber(n_seg)], [JointType.from_modulus(s_eff * ETA * RATE * L**4, l)],
                       Dynamics(eta=ETA, dt=dt, ghost_cutoff=L + 1, shear_rate=RATE, implicit=implicit),
                       Box.cube(3 * L, triclinic=True))
    try:
        sysm.run(steps)
        ok = np.isfinite(sysm.bond_energy())
    except Exception:
        ok = False
    sysm.close()
    return ok


def _bead_chains(folder: Path, s_eff: float, dt: float, centres: np.ndarray, directions: np.ndarray):
    """LAMMPS's own free-draining bead chains: beads of diameter 2b touching,
    harmonic bonds and angles (K_angle = EI / (2 d)), overdamped (fix brownian
    at vanishing temperature) with Stokes drag 3 pi eta d per bead, in shear."""
    d = 2 * B
    n = int(round(L / d))
    EI = s_eff * ETA * RATE * L**4
    k_bond = 100.0 * EI / d**3          # stiff enough that stretching stays < 1% under bending loads
    side = 3 * L if len(centres) == 1 else 6 * L
    m = len(centres)
    lines = ["bead chains", "", f"{n * m} atoms", f"{(n - 1) * m} bonds", f"{(n - 2) * m} angles", "1 atom types",
             "1 bond types", "1 angle types", ""] + [f"{-side / 2} {side / 2} {a}lo {a}hi" for a in "xyz"]
    lines += ["0 0 0 xy xz yz", "", "Masses", "", "1 1.0", "", "Atoms # angle", ""]
    bonds, angles = [], []
    for f, (c, p) in enumerate(zip(centres, directions)):
        for i in range(n):
            x = c + (i - (n - 1) / 2) * d * p + np.array([0, 0, 0.01 * d * np.sin(np.pi * i / (n - 1))])
            lines.append(f"{f * n + i + 1} {f + 1} 1 {x[0]} {x[1]} {x[2]}")
        bonds += [f"{len(bonds) + 1} 1 {f * n + i + 1} {f * n + i + 2}" for i in range(n - 1)]
        angles += [f"{len(angles) + 1} 1 {f * n + i + 1} {f * n + i + 2} {f * n + i + 3}" for i in range(n - 2)]
    (folder / "beads.data").write_text("\n".join(lines + ["", "Bonds", ""] + bonds + ["", "Angles", ""] + angles)
                                       + "\n")
    lmp = pyfiberlmp.lammps_instance()
    lmp.commands_list([
        "units lj", "atom_style angle", "boundary p p p", f"read_data {folder}/beads.data",
        "bond_style harmonic", f"bond_coeff 1 {0.5 * k_bond} {d}", "angle_style harmonic",
        f"angle_coeff 1 {EI / (2 * d)} 180.0", "special_bonds lj 0 0 0", "pair_style zero 1.0",
        "pair_coeff * *", f"comm_modify cutoff {L}", f"timestep {dt}",
        f"fix shear all deform 1 xy erate {RATE} remap v flip yes",
        f"fix bd all brownian 1e-30 1 gamma_t {3 * np.pi * ETA * d}", "thermo_style custom step ebond eangle"])
    return lmp, n * m, EI


def _bead_chain_runs_stably(folder: Path, s_eff: float, dt: float, steps: int = 300) -> bool:
    p = np.array([np.cos(np.radians(160)), np.sin(np.radians(160)), 0.0])
    lmp, _, EI = _bead_chains(folder, s_eff, dt, np.zeros((1, 3)), p[None, :])
    try:
        lmp.command(f"run {steps}")
        ok = np.isfinite(lmp.get_thermo("ebond")) and lmp.get_thermo("ebond") < 1e6 * EI / L
    except Exception:
        ok = False
    lmp.close()
    return ok


def _largest_stable(check, grid) -> float:
    best = 0.0
    for dt in grid:
        if not check(dt):
            break
        best = dt
    return best


def stable_steps(work: Path, quick: bool) -> dict:
    s_values = [1e-4, 1e-2, 1.0] if quick else [1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0]
    grid = 10.0 ** np.arange(-9, 0.01, 0.5)
    out = {"S_eff": s_values, "implicit": [], "explicit": [], "bead_chain": []}
    for s in s_values:
        for key, check in (("implicit", lambda dt: _runs_stably(work / "s", 10, s, dt, True)),
                           ("explicit", lambda dt: _runs_stably(work / "s", 10, s, dt, False)),
                           ("bead_chain", lambda dt: _bead_chain_runs_stably(work, s, dt))):
            out[key].append(_largest_stable(check, grid))
    return out


def jeffery_errors(work: Path, quick: bool) -> dict:
    l = 1.0

    def period_error(n_seg: int, dt: float) -> tuple[float, float]:
        """Relative period error and relative drift of the orbit constant over one period."""
        r_e = chain_jeffery_ratio(n_seg, l, B, ETA)
        T = jeffery_period(r_e, RATE)
        stiff = JointType.from_modulus(1e3 * ETA * RATE * (2 * l * n_seg) ** 4, l)
        p0 = (np.sin(1.0), 0.0, np.cos(1.0))
        sysm = FiberSystem(work / "j", [straight(n_seg, l, B, direction=p0)], [stiff],
                           Dynamics(eta=ETA, dt=dt, ghost_cutoff=2 * l * n_seg + 1, shear_rate=RATE),
                           Box.cube(4 * l * n_seg + 4, triclinic=True))
        every = max(1, int(T / dt / 400))
        phi, t, C = [], [], []
        for k in range(int(1.05 * T / dt / every)):
            sysm.run(every)
            p = quat_axes(sysm.state()[1]).mean(axis=0)
            p /= np.linalg.norm(p)
            ph = np.arctan2(p[1], p[0])
            phi.append(ph)
            t.append((k + 1) * every * dt)
            C.append(np.tan(np.arccos(p[2])) * np.sqrt(r_e**2 * np.sin(ph) ** 2 + np.cos(ph) ** 2) / r_e)
        sysm.close()
        phi = np.unwrap(phi)
        C = np.array(C)
        return float(np.interp(-2 * np.pi, phi[::-1], np.array(t)[::-1]) / T - 1), float(np.ptp(C) / C.mean())

    dts = [1e-3, 1e-2, 3e-2] if quick else [1e-3, 3e-3, 1e-2, 3e-2, 1e-1]
    nsegs = [1, 2, 5] if quick else [1, 2, 5, 10, 20]
    by_dt = [period_error(5, dt) for dt in dts]
    return {"dt": dts, "error_vs_dt_nseg5": [e for e, _ in by_dt], "orbit_drift_vs_dt_nseg5": [c for _, c in by_dt],
            "n_seg": nsegs, "error_vs_nseg_dt1e-2": [period_error(n, 1e-2)[0] for n in nsegs]}


def relaxation_errors(work: Path, quick: bool) -> dict:
    b, EI = 0.02, 1.0

    def tau_error(n_seg: int, steps_per_tau: int) -> float:
        l = L / (2 * n_seg)
        zeta = SegmentDrag.of(ETA, l, b).zt_perp / (2 * l)
        tau1 = relaxation_time(1, L, EI, zeta)
        dt = tau1 / steps_per_tau
        sysm = FiberSystem(work / "r", [from_rest_shape(n_seg, l, b, theta_eq=0.2 / n_seg)],
                           [JointType.from_modulus(EI, l)], Dynamics(eta=ETA, dt=dt, ghost_cutoff=L + 1),
                           Box.cube(2 * L + 4))
        every = max(1, steps_per_tau // 10)
        t, e = [], []
        for k in range(1, 3 * steps_per_tau // every + 1):
            sysm.run(every)
            t.append(k * every * dt)
            e.append(sysm.bond_energy())
        sysm.close()
        t, e = np.array(t), np.array(e)
        late = (t > tau1) & (t <= 3 * tau1)
        return float(-2.0 / np.polyfit(t[late], np.log(e[late]), 1)[0] / tau1 - 1)

    per_tau = [25, 100, 400] if quick else [10, 25, 50, 100, 200, 400]
    nsegs = [5, 10, 20] if quick else [5, 10, 20, 30, 40]
    return {"steps_per_tau": per_tau, "error_vs_dt_nseg20": [tau_error(20, s) for s in per_tau],
            "n_seg": nsegs, "error_vs_nseg": [tau_error(n, 200) for n in nsegs]}


def cost(work: Path, quick: bool) -> dict:
    """Element-steps per second for sheared suspensions without contacts: the
    segment model (implicit and explicit) and LAMMPS bead chains of the same fibers."""
    n_fib, n_seg = (100, 10) if quick else (400, 10)
    rng = np.random.default_rng(0)
    side = 6 * L
    rots = [Rotation.random(random_state=rng) for _ in range(n_fib)]
    centres = rng.uniform(-side / 2, side / 2, (n_fib, 3))
    fibers = [from_rest_shape(n_seg, L / (2 * n_seg), B, 0.02, 0.01).transformed(r, c) for r, c in zip(rots, centres)]
    steps = 100 if quick else 300
    out = {"fibers": n_fib, "segments": n_fib * n_seg}
    for implicit in (True, False):
        sysm = FiberSystem(work / "c", fibers, [JointType.from_modulus(ETA * RATE * L**4, L / (2 * n_seg))],
                           Dynamics(eta=ETA, dt=1e-7, ghost_cutoff=L + 1, shear_rate=RATE, implicit=implicit),
                           Box.cube(side, triclinic=True))
        sysm.run(10)
        t0 = time.perf_counter()
        sysm.run(steps)
        out["implicit" if implicit else "explicit"] = n_fib * n_seg * steps / (time.perf_counter() - t0)
        sysm.close()
    lmp, n_beads, _ = _bead_chains(work, 1.0, 1e-12, centres, np.array([r.apply([0.0, 0.0, 1.0]) for r in rots]))
    lmp.command("run 10")
    t0 = time.perf_counter()
    lmp.command(f"run {steps}")
    out["bead_chain"] = n_beads * steps / (time.perf_counter() - t0)
    out["beads"] = n_beads
    lmp.close()
    return out


def run(outdir: Path, quick: bool = False) -> dict:
    outdir = Path(outdir)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        steps = stable_steps(work, quick)
        jeff = jeffery_errors(work, quick)
        relax = relaxation_errors(work, quick)
        speed = cost(work, quick)

    figs = []
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for key, style in (("implicit", "o-"), ("explicit", "s--"), ("bead_chain", "^:")):
        ax.loglog(steps["S_eff"], np.maximum(steps[key], 1e-8), style, label=key.replace("_", " "))
    ax.set_xlabel("S_eff")
    ax.set_ylabel("largest stable gammadot dt")
    ax.legend()
    fig.tight_layout()
    figs.append(outdir / "core_stable_step.png")
    fig.savefig(figs[-1], dpi=120)
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.6))
    axs[0].loglog(jeff["dt"], np.abs(jeff["error_vs_dt_nseg5"]), "o-", label="Jeffery period, N=5")
    axs[0].loglog(jeff["dt"], jeff["orbit_drift_vs_dt_nseg5"], "d-", label="orbit constant drift, N=5")
    axs[0].loglog(1.0 / np.array(relax["steps_per_tau"]), np.abs(relax["error_vs_dt_nseg20"]), "s-",
                  label="tau_1, N=20 (dt/tau_1)")
    axs[0].set_xlabel("gammadot dt  or  dt/tau_1")
    axs[0].set_ylabel("relative error")
    axs[0].legend()
    axs[1].loglog(jeff["n_seg"], np.abs(jeff["error_vs_nseg_dt1e-2"]) + 1e-12, "o-", label="Jeffery period")
    axs[1].loglog(relax["n_seg"], np.abs(relax["error_vs_nseg"]), "s-", label="tau_1")
    axs[1].set_xlabel("N_seg")
    axs[1].legend()
    fig.tight_layout()
    figs.append(outdir / "core_accuracy.png")
    fig.savefig(figs[-1], dpi=120)
    plt.close("all")

    i1 = steps["S_eff"].index(1.0)
    speed_strain = {
        "implicit": speed["implicit"] / speed["segments"] * steps["implicit"][i1] / RATE,
        "explicit": speed["explicit"] / speed["segments"] * steps["explicit"][i1] / RATE,
        "bead_chain": speed["bead_chain"] / speed["beads"] * steps["bead_chain"][i1] / RATE,
    }
    speed["strain_per_second_at_S_eff_1"] = speed_strain
    rows = "\n".join(f"| {s:g} | {i:.3g} | {e:.3g} | {bc:.3g} |" for s, i, e, bc in
                     zip(steps["S_eff"], steps["implicit"], steps["explicit"], steps["bead_chain"]))
    md = f"""Largest stable step (gammadot dt, grid of half-decades up to 1; 300 steps in shear from the compressional
quadrant, N_seg = 10, r_p = 50). Bead chain: LAMMPS angle/harmonic chain of r_p beads, overdamped (fix brownian).

| S_eff | implicit | explicit | bead chain |
|---|---|---|---|
{rows}

Jeffery period error (N_seg = 5, stiff, started 57 degrees off the vorticity axis) vs gammadot dt {jeff['dt']}:
{[f'{e:.2e}' for e in jeff['error_vs_dt_nseg5']]}; orbit-constant drift over one period:
{[f'{e:.2e}' for e in jeff['orbit_drift_vs_dt_nseg5']]};
vs N_seg {jeff['n_seg']} at gammadot dt = 0.01: {[f'{e:.2e}' for e in jeff['error_vs_nseg_dt1e-2']]}.

Relaxation time tau_1 error (N_seg = 20) vs steps per tau_1 {relax['steps_per_tau']}:
{[f'{e:.2e}' for e in relax['error_vs_dt_nseg20']]}; vs N_seg {relax['n_seg']} (200 steps per tau_1):
{[f'{e:.2e}' for e in relax['error_vs_nseg']]}.

Cost, sheared suspension of {speed['fibers']} fibers, 1 rank, in one run: segment model
({speed['segments']} segments) implicit {speed['implicit']:.3g} segment-steps/s, explicit
{speed['explicit']:.3g} segment-steps/s; LAMMPS bead chains of the same fibers ({speed['beads']} beads)
{speed['bead_chain']:.3g} bead-steps/s.  Simulated strain per wall-clock second at each method's
largest stable step for S_eff = 1: implicit {speed_strain['implicit']:.3g}, explicit
{speed_strain['explicit']:.3g}, bead chain {speed_strain['bead_chain']:.3g}."""
    return {"name": "core", "results": {"stable_step": steps, "jeffery": jeff, "relaxation": relax, "cost": speed},
            "markdown": md, "figures": [str(f) for f in figs]}
