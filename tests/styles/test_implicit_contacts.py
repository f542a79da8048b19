"""fix fiber/stokes 'contacts implicit': the contact forces of the end of the
step, solved for across fibers.  A pressed contact converges to the explicit
solution as dt falls and settles exactly where the repulsion balances the load
at 20x the explicit limit; a pressed stack does the same; a frictional contact in
shear flow, sticking and sliding in a turning direction, converges at first order;
the fallback after the Newton passes is the linearly implicit step, with a
warning, and holds frictional contacts stuck where sliding friction would press
them shut faster than the repulsion opens them; Coulomb friction holds
without creep below mu_s N and slides at the free-draining velocity above it, at
10x the explicit step; the pair virial holds the end-of-step contact force; 1 and 2
ranks agree through box flips; a restart in the middle of the run is exact."""
from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fiberlab import segment_drag, state  # noqa: E402
from pyfiberlmp.datafile import Box, write_data  # noqa: E402
from pyfiberlmp.deck import Deck, Dynamics  # noqa: E402
from test_contact_lammps import (HIST_BOX, HALF, TILT, X1, FLIP_SHEAR, JT, L_A, L_B, B, ETA, MU_S,  # noqa: E402
                                 MU_K, dump_commands, one_segment, read_dump, run_inprocess, run_ranks)

IMPLICIT = " contacts implicit tol 1e-12 order 1"
# a stiff law: decay length b/50, so that the normal stiffness a F_N dominates
# the geometric one F_N/(2b) by 100 (the implicit step linearizes only the former)
F0, ALPHA, HCUT = 1e4, 200.0, 0.2


def pair_commands(mu_s=0.0, mu_k=0.0, kt=0.0):
    return ["pair_style fiber/contact", f"pair_coeff * * {F0} {ALPHA} {HCUT} {mu_s} {mu_k} {kt}"]


def implicit(cmds: list[str], on: bool = True) -> list[str]:
    """The deck with fix fiber/stokes' contacts implicit (first order), or explicit first order."""
    return [c + (IMPLICIT if on else " order 1") if c.startswith("fix dyn") else c for c in cmds]


def stack(tmp_path: Path, n: int, load: float, dt: float, on: bool, pair: list[str], pull: str = "0.0",
          gap0: float = 0.1) -> list[str]:
    """n one-segment fibers stacked along z, crossing at right angles, the bottom
    one (along y) frozen, the top one pressed by `load` in -z and pulled along y
    by `pull` (an equal-style expression)."""
    fibers = [one_segment((0, 0, 0), (0, 1, 0), L_A, B)]
    for k in range(1, n):
        fibers.append(one_segment((0, 0, k * (2 * B + gap0)), (1, 0, 0) if k % 2 else (0, 1, 0), L_B, B))
    data = write_data(tmp_path / f"stack{n}.data", fibers, Box.cube(40.0))
    dyn = Dynamics(eta=ETA, dt=dt, ghost_cutoff=2 * L_A + 1.0, frozen_ids=(1,))
    return implicit(Deck(str(data), JT, dyn).setup_commands(forces=pair + [
        f"group top id {n}", f"variable T equal {pull}", f"fix press top addforce 0.0 v_T {-load}"]), on)


def gaps_at(cmds: list[str], steps: list[int]) -> np.ndarray:
    import pyfiberlmp
    lmp = pyfiberlmp.lammps_instance("-screen", "none", "-log", "none")
    for c in cmds:
        lmp.command(c)
    lmp.command("run 0 post no")
    out = []
    for s in steps:
        lmp.command(f"run {s - lmp.extract_global('ntimestep')} pre no post no")
        x, _ = state(lmp)
        out.append(np.diff(x[:, 2]) - 2 * B)
    lmp.close()
    return np.array(out)


def explicit_limit(load: float) -> float:
    """Largest stable explicit step of one pressed segment: dt a F_N / zeta_perp < 2."""
    return 2.0 * segment_drag(ETA, L_B, B)["zt_perp"] / (ALPHA * load)


@pytest.mark.parametrize("n", [2, 3])
def test_pressed_contacts_converge_to_the_explicit_solution(tmp_path, n):
    # from gaps of 0.1 the load closes the stack in about 2 explicit limits
    # (the relaxation time of the pressed contact is half a limit)
    load = 1.0
    lim = explicit_limit(load)
    T = 2 * lim
    ref_dt = lim / 256
    ref = gaps_at(stack(tmp_path, n, load, ref_dt, False, pair_commands(), gap0=0.1), [round(T / ref_dt)])[0]
    err = []
    for k in (8, 16, 32):
        dt = lim / k
        g = gaps_at(stack(tmp_path, n, load, dt, True, pair_commands(), gap0=0.1), [round(T / dt)])[0]
        err.append(np.abs(g - ref).max())
    # first order: halving dt halves the error (the reference's own is 8x smaller)
    assert err[0] > err[1] > err[2]
    assert 1.5 < err[0] / err[1] < 2.6 and 1.5 < err[1] / err[2] < 2.6


def sheared_frictional_pair(tmp_path: Path, dt: float, on: bool, T: float) -> np.ndarray:
    """The top segment's positions at T/4, T/2, 3T/4 and T: two one-segment fibers
    crossing at right angles, the bottom one (along y) frozen, the top one (along x)
    touching it a unit off the bottom's centre (so the contact points have arms),
    pressed by 1 in -z, in shear flow u_x = gammadot (y - ylo), and pulled in the
    plane by a force turning at two frequencies that crosses mu N back and forth:
    the contact sticks, slides in a turning direction and sticks again."""
    load, lim = 1.0, friction_limit()
    zt = segment_drag(ETA, L_B, B)["zt_perp"]
    top = one_segment((0.0, 1.0, 2 * B + np.log(F0 / load) / ALPHA), (1, 0, 0), L_B, B)
    box = Box((-20.0, -1.5, -20.0), (20.0, 38.5, 20.0), (0.0, 0.0, 0.0))
    data = write_data(tmp_path / "sheared_pair.data", [one_segment((0, 0, 0), (0, 1, 0), L_A, B), top], box)
    dyn = Dynamics(eta=ETA, dt=dt, ghost_cutoff=2 * L_A + 1.0, frozen_ids=(1,), shear_rate=0.01)
    w, a = 2 * np.pi / (T / 2), 1.5 * MU_FR * load
    cmds = implicit(Deck(str(data), JT, dyn).setup_commands(forces=pair_commands(MU_FR, MU_FR, 10.0 * zt) + [
        "group top id 2", f"variable Ty equal {a!r}*sin({w!r}*step*{dt!r})",
        f"variable Tx equal {0.3 * a!r}*cos({1.3 * w!r}*step*{dt!r})", f"fix press top addforce v_Tx v_Ty {-load}"]),
        on)
    import pyfiberlmp
    lmp = pyfiberlmp.lammps_instance("-screen", "none", "-log", "none")
    for c in cmds:
        lmp.command(c)
    n, out = round(T / dt), []
    for k in range(4):
        # fix deform sets the flow in a run's setup: the first run needs it
        lmp.command(f"run {n // 4} pre {'yes' if k == 0 else 'no'} post no")
        out.append(state(lmp)[0][1])
    lmp.close()
    return np.array(out)


# mu_s = mu_k: no jump of the slip velocity when slip starts, whose timing to within a
# step makes the error of both paths irregular in dt (static and kinetic friction are
# tested at 10x the explicit step below)
MU_FR = 0.4


def friction_limit() -> float:
    """Largest stable explicit step of the pressed segment under the normal law and
    the tangential spring kt = 10 zeta_perp: dt kt / zeta_perp < 2."""
    zt = segment_drag(ETA, L_B, B)["zt_perp"]
    return min(explicit_limit(1.0), 2.0 * zt / (10.0 * zt))


def test_frictional_sheared_contact_converges_at_first_order(tmp_path):
    lim = friction_limit()
    T = 400 * lim
    # reference: explicit first order at lim/16 and lim/32, extrapolated (Richardson);
    # its change from the extrapolation of lim/8 and lim/16 bounds what it adds to the errors
    x8, x16, x32 = (sheared_frictional_pair(tmp_path, lim / k, False, T) for k in (8, 16, 32))
    ref = 2 * x32 - x16
    err = [np.abs(sheared_frictional_pair(tmp_path, f * lim, True, T) - ref).max() for f in (0.625, 0.3125, 0.15625)]
    assert np.abs(ref - (2 * x16 - x8)).max() < 0.05 * err[-1]
    # observed orders of each halving of dt: first order, told apart from the order 1/2
    # that held contacts stuck within the step and from second order (bounds: midpoints)
    order = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all((order > 0.75) & (order < 1.5)), order


def test_fallback_is_the_linearly_implicit_step_and_warns(tmp_path):
    # 'passes 1': one Newton pass cannot settle the exponential law, so every step falls
    # back to the law linearized at its start, F - dt a F w: zeta w = F - dt a F w - load
    load = 1.0
    zt = segment_drag(ETA, L_B, B)["zt_perp"]
    dt, h0, nsteps = 5 * explicit_limit(load), 0.06, 8
    cmds = [c.replace("contacts implicit tol 1e-12", "contacts implicit tol 1e-12 passes 1") for c in
            stack(tmp_path, 2, load, dt, True, pair_commands(), gap0=h0)]
    import pyfiberlmp
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
    log = tmp_path / "fallback.log"
    lmp = pyfiberlmp.lammps_instance("-screen", "none", "-log", str(log))
    for c in cmds:
        lmp.command(c)
    lmp.command("run 0 post no")
    gaps = []
    for _ in range(nsteps):
        lmp.command("run 1 pre no post no")
        gaps.append(state(lmp)[0][1, 2] - 2 * B)
        assert lmp.extract_fix("dyn", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, 5) == 1.0    # f_dyn[6]: fell back
    lmp.close()
    h, expect = h0, []
    for _ in range(nsteps):
        F = F0 * np.exp(-ALPHA * h)
        h += dt * (F - load) / (zt + dt * ALPHA * F)
        expect.append(h)
    assert np.allclose(gaps, expect, rtol=1e-9, atol=0)
    # one warning a step, and one for the first step, which the setup of 'run 0' solves
    assert log.read_text().count("Newton iterations did not converge in 1 passes") == nsteps + 1


def stack_step(tmp_path: Path, n: int, keywords: str) -> tuple[np.ndarray, str]:
    """Positions of the pressed stack after its first step at 20 explicit limits with
    `keywords` added to the implicit contacts, and the log's warnings."""
    dt = 20 * explicit_limit(1.0)
    cmds = [c.replace("contacts implicit tol 1e-12", f"contacts implicit tol 1e-12 {keywords}")
            for c in stack(tmp_path, n, 1.0, dt, True, pair_commands())]
    import pyfiberlmp
    log = tmp_path / f"stack_{keywords.replace(' ', '_')}.log"
    lmp = pyfiberlmp.lammps_instance("-screen", "none", "-log", str(log))
    try:
        for c in cmds:
            lmp.command(c)
        lmp.command("run 0 post no")
        lmp.command("run 1 pre no post no")
        x = state(lmp)[0].copy()
    finally:
        lmp.close()
    return x, "\n".join(line for line in log.read_text().splitlines() if line.startswith("WARNING"))


def test_a_newton_pass_whose_linear_solve_fails_falls_back(tmp_path):
    # six pressed segments at 20 explicit limits: with 2 Krylov iterations a pass, a late
    # Newton pass of the first step cannot reach its residual; the step is then the
    # linearly implicit one, as when the passes run out ('passes 1'), to the tolerance
    x, warnings = stack_step(tmp_path, 6, "maxiter 2")
    failed = re.search(r"the linear solve of Newton pass (\d+) did not converge in 2 iterations at step 0", warnings)
    # a pass within the default 20: the failed solve, not the end of the passes, fell back
    assert failed and int(failed.group(1)) < 20
    ref, ref_warnings = stack_step(tmp_path, 6, "passes 1")
    assert "Newton iterations did not converge in 1 passes" in ref_warnings
    # both solve the same linear system to tol 1e-12 of the velocity scale (the load's
    # velocity 1 / zeta_perp), so they differ by at most a few tol of its dt
    dt = 20 * explicit_limit(1.0)
    scale = dt / segment_drag(ETA, L_B, B)["zt_perp"]
    assert np.abs(x - ref).max() <= 10 * 1e-12 * scale
    # a linear solve that fails in the fallback itself is an error naming the step
    with pytest.raises(Exception, match="BiCGStab did not converge in 1 iterations at step 0 in the stuck fallback"):
        stack_step(tmp_path, 3, "maxiter 1")


def bent_fiber_sliding(tmp_path: Path, dt: float, on: bool, passes: int | None, T: float = 0.3,
                       every: int = 1) -> tuple[np.ndarray, np.ndarray, float]:
    """The bent fiber's first segment on a frozen one: positions of its two segments
    every `every` steps over T, the fix's vector at each, and the run's fallbacks.
    The fiber (two segments, bent by 1 rad in the x-z plane, stiff joint) lies with
    its first segment along x across the frozen segment, half a unit off its centre,
    pressed by 1 and pulled by 100 along -x (5 mu_s N: it slides).  Its friction then
    turns the fiber into the contact: a unit tangential force at the contact closes
    the gap faster than mu_k^-1 times a unit normal force opens it (the Painleve case),
    so the sliding law, friction mu_k F_N following F_N, makes I + dt M K singular
    near dt a F_N (mu_k |m_tn| - m_nn) = 1; `passes` 1 makes every step with a
    contact fall back to the linearly implicit step."""
    from pyfiberlmp.fibers import JointType, from_points
    load, pull, mu, s = 1.0, 100.0, 20.0, 0.5
    zt = segment_drag(ETA, L_B, B)["zt_perp"]
    zc = 2 * B + np.log(F0 / load) / ALPHA
    top = from_points([(-s - L_B, 0, zc), (-s + L_B, 0, zc), (-s + L_B + 2 * L_B * np.cos(1.0), 0,
                                                                zc + 2 * L_B * np.sin(1.0))], B)
    theta, phi = top.joint_angles()[0]
    data = write_data(tmp_path / "bent.data", [one_segment((0, 0, 0), (0, 1, 0), L_A, B), top], Box.cube(40.0))
    dyn = Dynamics(eta=ETA, dt=dt, ghost_cutoff=2 * L_A + 1.0, frozen_ids=(1,))
    cmds = Deck(str(data), [JointType(kb=50.0, kt=50.0, theta_eq=theta, phi_eq=phi)], dyn).setup_commands(
        forces=pair_commands(mu, mu, 10.0 * zt) + ["group top molecule 2",
                                                  f"fix press top addforce {-pull / 2} 0.0 {-load / 2}"])
    extra = IMPLICIT.replace("order 1", f"passes {passes} order 1") if passes else IMPLICIT
    cmds = [c + (extra if on else " order 1") if c.startswith("fix dyn") else c for c in cmds]
    import pyfiberlmp
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR
    lmp = pyfiberlmp.lammps_instance("-screen", "none", "-log", "none")
    for c in cmds:
        lmp.command(c)
    lmp.command("run 0 post no")
    x, st = [], []
    for _ in range(round(T / dt) // every):
        lmp.command(f"run {every} pre no post no")
        x.append(state(lmp)[0][1:].copy())
        if on:
            st.append([lmp.extract_fix("dyn", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, i) for i in range(6)])
    fallbacks = lmp.extract_fix("dyn", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, 6) if on else 0.0
    lmp.close()
    return np.array(x), np.array(st), fallbacks


def test_fallback_sticks_the_contacts_and_stays_as_slow_as_the_motion(tmp_path):
    # the fallback holds every frictional contact stuck for the step (sliding friction
    # that follows F_N there moved the fiber 3 times faster than it ever moves): no
    # step is faster than the explicit reference's fastest (5% for its own sampling),
    # and the step converges at first order to the reference
    ref, _, _ = bent_fiber_sliding(tmp_path, 2e-4, False, None, every=5)
    ref_speed = np.linalg.norm(np.diff(ref[:, 0], axis=0), axis=1).max() / (5 * 2e-4)
    err = []
    for dt in (0.03, 0.015, 0.0075):
        x, st, fallbacks = bent_fiber_sliding(tmp_path, dt, True, 1)
        fell = st[:, 5] == 1.0
        # the fiber slides off after about 0.2; the count has the setup's step too
        assert fell.sum() >= 0.6 * len(st) and fallbacks == fell.sum() + 1
        # f_dyn[3]: no contact slides in a step that fell back
        assert np.all(st[fell, 2] == 0.0)
        speed = np.linalg.norm(np.diff(x[:, 0], axis=0), axis=1) / dt
        assert speed.max() < 1.05 * ref_speed
        err.append(np.abs(x[-1] - ref[-1]).max())
    order = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all((order > 0.75) & (order < 1.5)), order


@pytest.mark.parametrize("n", [2, 3])
def test_pressed_contacts_settle_at_twenty_times_the_explicit_limit(tmp_path, n):
    # every contact of the stack carries the load: F0 exp(-a h) = load
    load = 1.0
    dt = 20 * explicit_limit(load)
    g = gaps_at(stack(tmp_path, n, load, dt, True, pair_commands()), [60])[0]
    assert np.allclose(g, np.log(F0 / load) / ALPHA, rtol=1e-9)


def test_pair_virial_holds_the_end_of_step_contact_force(tmp_path):
    # a pressed pair 0.01 deeper than its rest gap (F = e^2 load), at 20 explicit limits:
    # the step's pair virial is r_ij . F with F the contact force at the end of the step,
    # which the implicit increment adds to the pair's start-of-step force.  The top
    # segment only translates along z, so its gap changes by dt n.w exactly and the
    # end-of-step force F0 exp(-a h) is the one the pair meets at the next step's gap h
    load = 1.0
    dt = 20 * explicit_limit(load)
    cmds = stack(tmp_path, 2, load, dt, True, pair_commands(), gap0=np.log(F0 / load) / ALPHA - 0.01)
    import pyfiberlmp
    lmp = pyfiberlmp.lammps_instance("-screen", "none", "-log", "none")
    for c in cmds + ["compute p all pressure NULL pair", "thermo_style custom step c_p[3]", "run 0 post no"]:
        lmp.command(c)
    side = lmp.extract_global("boxxhi") - lmp.extract_global("boxxlo")
    w = lmp.numpy.extract_compute("p", 0, 1)[2] * side**3
    z0 = state(lmp)[0][1, 2]
    lmp.command("run 1 pre no post no")
    z1 = state(lmp)[0][1, 2]
    lmp.close()
    force = lambda z: F0 * np.exp(-ALPHA * (z - 2 * B))    # noqa: E731
    assert w == pytest.approx(z0 * force(z1), rel=1e-9)
    # the start-of-step force alone (the explicit step's virial) is e^2 times the load
    assert force(z0) == pytest.approx(np.e**2 * load, rel=1e-9) and force(z1) < 1.5 * load


def slide_velocity(tmp_path, pull_factor: float) -> tuple[float, float]:
    """y drift rates of the pressed segment on a frictional contact, pulled by
    pull_factor mu_s N, at 10x the explicit step of the contact (normal law and
    tangential spring): over steps 100-200 and 200-400."""
    load = 1.0
    zt = segment_drag(ETA, L_B, B)["zt_perp"]
    kt = 10.0 * zt
    dt = 10 * min(explicit_limit(load), 2.0 * zt / kt)
    pull = pull_factor * MU_S * load
    cmds = stack(tmp_path, 2, load, dt, True, pair_commands(MU_S, MU_K, kt), pull=str(pull), gap0=np.log(F0) / ALPHA)
    import pyfiberlmp
    lmp = pyfiberlmp.lammps_instance("-screen", "none", "-log", "none")
    for c in cmds:
        lmp.command(c)
    lmp.command("run 0 post no")
    y = {}
    for s in (20, 60, 100):
        lmp.command(f"run {s - lmp.extract_global('ntimestep')} pre no post no")
        y[s] = state(lmp)[0][1, 1]
    lmp.close()
    return (y[60] - y[20]) / (40 * dt), (y[100] - y[60]) / (40 * dt)


def test_stick_holds_without_creep_at_ten_times_the_explicit_step(tmp_path):
    v1, v2 = slide_velocity(tmp_path, 0.95)
    assert abs(v1) < 1e-9 and abs(v2) < 1e-9


def test_slip_starts_at_mu_s_n_and_slides_at_mu_k_n(tmp_path):
    # above mu_s N the segment slides against mu_k N at its free-draining velocity
    zt = segment_drag(ETA, L_B, B)["zt_perp"]
    v1, v2 = slide_velocity(tmp_path, 1.05)
    v = (1.05 * MU_S - MU_K) / zt
    assert v1 == pytest.approx(v, rel=1e-6) and v2 == pytest.approx(v, rel=1e-6)


def flip_scene(tmp_path: Path) -> list[str]:
    """Two free pairs of crossing segments pressed together, one at the rank
    boundary (x = X1), one across the periodic y boundary, in a box sheared past
    its flip at xy = HALF (the scene of test_contact_lammps' flip test, stiff law,
    contacts implicit)."""
    y2 = HALF - 0.5 * (2 * B + 0.1)
    fibers = [one_segment((X1, 0, 0), (0, 1, 0), L_A, B), one_segment((X1, 0, 2 * B + 0.1), (1, 0, 0), L_B, B),
              one_segment((0, y2, 3.0), (1, 0, 0), L_A, B),
              one_segment((2.0 - TILT, y2 + 2 * B + 0.1 - 2 * HALF, 3.0), (0, 0, 1), L_B, B)]
    data = write_data(tmp_path / "flip.data", fibers, HIST_BOX)
    # 10x the explicit normal limit, 5x the tangential one
    zt = segment_drag(ETA, L_B, B)["zt_perp"]
    dt, kt = 10 * explicit_limit(1.0), 10.0 * zt
    dyn = Dynamics(eta=ETA, dt=dt, ghost_cutoff=2 * L_A + 1.0, shear_rate=FLIP_SHEAR)
    load = 1.0
    return implicit(Deck(str(data), JT, dyn).setup_commands(forces=pair_commands(MU_S, MU_K, kt) + [
        "group A1 id 1", "group B1 id 2", "group A2 id 3", "group B2 id 4",
        'variable T equal "0.2*(step<10) + 0.8*(step>=10)"',
        f"fix press1 B1 addforce 0.0 v_T {-load}", f"fix hold1 A1 addforce 0.0 0.0 {load}",
        f"fix press2 B2 addforce 0.0 {-load} 0.0", f"fix hold2 A2 addforce 0.0 {load} 0.0"]))


@pytest.mark.mpi
@pytest.mark.parametrize("passes", ["", " passes 1"])
def test_one_and_two_ranks_agree_through_box_flips(tmp_path, passes):
    # ' passes 1': every step with a contact is the stuck fallback, on both rank counts
    import pyfiberlmp  # noqa: F401  (LD_LIBRARY_PATH for the children)
    cmds = [c.replace(IMPLICIT, IMPLICIT.replace(" order 1", passes + " order 1")) for c in flip_scene(tmp_path)]
    cmds += ["compute c all fiber/contacts/local",
             "compute n all reduce sum c_c[4] inputs local", "run 40",
             'print "$(c_n:%.17g) $(xy:%.17g) $(f_dyn[7]:%.17g)" file fn.txt']
    out = run_ranks(tmp_path, cmds)
    fn, xy, fallbacks = (float(v) for v in (tmp_path / "fn.txt").read_text().split())
    # both pairs still touch after the flip
    assert xy < 0.0 and fn > 1.2
    assert (fallbacks > 0) == bool(passes)
    assert np.allclose(out[1], out[2], rtol=1e-10, atol=1e-10)


def test_restart_in_the_middle_of_an_implicit_run_is_exact(tmp_path):
    cmds = flip_scene(tmp_path)
    restart = tmp_path / "flip.restart"
    run_inprocess(cmds + ["run 20", f"write_restart {restart}", "run 20"] + dump_commands(tmp_path / "ref.dump"))
    keep = ("comm_modify", "fix dyn", "fix press", "fix hold", "variable T", "fix shear", "neighbor")
    again = [f"read_restart {restart}", "fix Segments all property/atom d_hl d_qw d_qx d_qy d_qz ghost yes",
             *[c for c in cmds if c.startswith(keep)], "run 20"]
    run_inprocess(again + dump_commands(tmp_path / "restarted.dump"))
    a, b = read_dump(tmp_path / "ref.dump"), read_dump(tmp_path / "restarted.dump")
    assert np.allclose(a, b, rtol=1e-12, atol=1e-12)
