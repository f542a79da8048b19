"""pair_style fiber/contact in LAMMPS: forces are minus the gradient of the
repulsive energy, a pressed contact settles where the repulsion balances the
load, Coulomb friction sticks below mu_s N and slides at the free-draining
velocity above it, and the contact history survives neighbor rebuilds, MPI
decomposition and restart files."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fiberlab import make_lammps, segment_drag, state
from pyfiberlmp.datafile import Box, write_data
from pyfiberlmp.deck import Deck, Dynamics
from pyfiberlmp.system import local_by_id
from pyfiberlmp.fibers import Fiber, JointType, straight
from kernels.test_contact_geometry import exact_distance  # tests/ is on sys.path (conftest.py)

JT = [JointType(kb=5.0, kt=3.0)]
F0, ALPHA, HCUT = 10.0, 20.0, 0.4


def pair_commands(mu_s=0.0, mu_k=0.0, kt=0.0):
    return ["pair_style fiber/contact", f"pair_coeff * * {F0} {ALPHA} {HCUT} {mu_s} {mu_k} {kt}"]


def one_segment(centre, direction, l, b) -> Fiber:
    return straight(1, l, b, direction=direction, centre=centre)


# ---------------------------------------------------------------- forces

def exact_energy(x, p, l, b):
    h = exact_distance(x[0], p[0], l[0], x[1], p[1], l[1]) - b[0] - b[1]
    return F0 / ALPHA * np.exp(-ALPHA * h)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_forces_and_torques_are_minus_energy_gradient(tmp_path, seed):
    rng = np.random.default_rng(seed)
    l, b = np.array([1.0, 0.7]), np.array([0.2, 0.15])
    rot = Rotation.random(2, random_state=rng)
    p = rot.apply([0.0, 0.0, 1.0])
    x = np.zeros((2, 3))
    # put segment 1 at gap 0.05 from segment 0 along a random direction
    x[1] = rng.normal(size=3)
    d = exact_distance(x[0], p[0], l[0], x[1], p[1], l[1])
    for _ in range(50):
        x[1] += (x[1] - x[0]) / np.linalg.norm(x[1] - x[0]) * (b.sum() + 0.05 - d)
        d = exact_distance(x[0], p[0], l[0], x[1], p[1], l[1])
    fibers = [one_segment(x[k], p[k], l[k], b[k]) for k in range(2)]
    lmp = make_lammps(tmp_path, fibers, JT, Dynamics(eta=1.0, dt=1e-3, ghost_cutoff=6.0),
                      Box.cube(20.0), extra=pair_commands())
    lmp.numpy.extract_atom("quat")[:2] = rot.as_quat(scalar_first=True)
    lmp.command("run 0 post no")
    f = np.array(lmp.numpy.extract_atom("f")[:2])
    t = np.array(lmp.numpy.extract_atom("torque")[:2])
    assert lmp.extract_compute("thermo_pe", 0, 0) == pytest.approx(exact_energy(x, p, l, b), rel=1e-12)
    eps, scale = 1e-6, np.abs(f).max()
    for seg in range(2):
        for k in range(3):
            e = []
            for sgn in (1, -1):
                xs = x.copy()
                xs[seg, k] += sgn * eps
                e.append(exact_energy(xs, p, l, b))
            assert f[seg, k] == pytest.approx(-(e[0] - e[1]) / (2 * eps), rel=1e-6, abs=1e-7 * scale)
            e = []
            for sgn in (1, -1):
                ps = p.copy()
                ps[seg] = Rotation.from_rotvec(sgn * eps * np.eye(3)[k]).apply(p[seg])
                e.append(exact_energy(x, ps, l, b))
            assert t[seg, k] == pytest.approx(-(e[0] - e[1]) / (2 * eps), rel=1e-6, abs=1e-7 * scale)
    # Newton's third law, and no net torque about any point (here the origin)
    assert np.allclose(f[0], -f[1], rtol=0, atol=1e-13 * scale)
    assert np.allclose(t.sum(0) + np.cross(x, f).sum(0), 0.0, atol=1e-12 * scale)


@pytest.mark.parametrize("z0", [0.0, 9.9], ids=["inside", "across_the_periodic_boundary"])
def test_energy_and_virial_of_a_pair_counted_once(tmp_path, z0):
    # two crossed segments at gap 0.05: inside the box both are owned and the half
    # list meets the pair once; across the z boundary each owner meets it with the
    # other's image.  Either way the energy is F0/a exp(-a h), shared equally by the
    # two atoms, and the pair virial W = r_ij f_i (r_ij = x_i - x_j, minimum image),
    # shared equally in compute stress/atom (which holds -W)
    b, h, side = 0.2, 0.05, 20.0
    z1 = z0 + 2 * b + h
    fibers = [one_segment((0.0, 0.0, z0), (1, 0, 0), 1.0, b),
              one_segment((0.0, 0.0, z1 - side if z1 > side / 2 else z1), (0, 1, 0), 1.0, b)]
    lmp = make_lammps(tmp_path, fibers, JT, Dynamics(eta=1.0, dt=1e-3, ghost_cutoff=3.0),
                      Box.cube(side), extra=pair_commands())
    for c in ("compute p all pressure NULL pair", "compute e all pe/atom pair", "compute s all stress/atom NULL pair",
              "thermo_style custom step pe c_p[1] c_p[2] c_p[3] c_p[4] c_p[5] c_p[6]", "run 0 post no"):
        lmp.command(c)
    f = local_by_id(lmp, "f")
    fn = F0 * np.exp(-ALPHA * h)
    assert np.allclose(f, [[0, 0, -fn], [0, 0, fn]], rtol=0, atol=1e-12 * fn)
    energy = F0 / ALPHA * np.exp(-ALPHA * h)
    assert lmp.extract_compute("thermo_pe", 0, 0) == pytest.approx(energy, rel=1e-12)
    order = np.argsort(np.asarray(lmp.numpy.extract_atom("id"))[:2])
    assert np.allclose(np.asarray(lmp.numpy.extract_compute("e", 1, 1))[:2][order], energy / 2, rtol=1e-12)
    rij = np.array([0.0, 0.0, -(2 * b + h)])
    w = np.outer(rij, f[0])
    expected = np.array([w[0, 0], w[1, 1], w[2, 2], 0.5 * (w[0, 1] + w[1, 0]), 0.5 * (w[0, 2] + w[2, 0]),
                         0.5 * (w[1, 2] + w[2, 1])])
    pressure = np.array(lmp.numpy.extract_compute("p", 0, 1))
    assert np.allclose(pressure * side**3, expected, rtol=1e-12, atol=1e-12 * fn)
    stress = np.asarray(lmp.numpy.extract_compute("s", 1, 2))[:2]
    assert np.allclose(stress, -expected / 2, rtol=1e-12, atol=1e-12 * fn)


def test_adjacent_segments_excluded_and_distant_ones_of_a_fiber_interact(tmp_path):
    # a U of 5 segments with a short base (half-length c): the legs face each other
    # across the gap 2c - 2b.  Segments 2 and 4 sit at that gap in the straight rest
    # shape as well (two apart across the base): excluded (docs/model.md section 5.1);
    # 1 faces 5 along its length.  1 touches 4 (2 touches 5) only at the joints 1-2
    # and 4-5, the end of that same line contact: 5 (1) holds it, not counted twice
    l, c, b = 1.0, 0.3, 0.27
    q = Rotation.from_rotvec(np.pi / 2 * np.array([[0, 1, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [0, -1, 0]]))
    centres = np.array([[-2 * l, 0.0, 0.0], [0.0, 0.0, 0.0], [l, c, 0.0], [0.0, 2 * c, 0.0], [-2 * l, 2 * c, 0.0]])
    fiber = Fiber(centres, q.as_quat(scalar_first=True), np.array([l, l, c, l, l]), np.full(5, b))
    assert np.allclose(fiber.joint_gaps(), 0.0, atol=1e-12)
    lmp = make_lammps(tmp_path, [fiber], JT, Dynamics(eta=1.0, dt=1e-3, ghost_cutoff=12.0),
                      Box.cube(20.0), extra=pair_commands())
    lmp.command("compute c all fiber/contacts/local")
    lmp.command("compute n all fiber/contacts/atom")
    lmp.command("run 0 post no")
    rows = np.array(lmp.numpy.extract_compute("c", 2, 2)).reshape(-1, 6)
    fn = F0 * np.exp(-ALPHA * (2 * c - 2 * b))
    assert sorted(map(tuple, rows[:, :2].astype(int))) == [(1, 5)]
    assert np.allclose(rows[:, 2], 2 * c - 2 * b, rtol=1e-12) and np.allclose(rows[:, 3], fn, rtol=1e-12)
    order = np.argsort(np.asarray(lmp.numpy.extract_atom("id"))[:5])
    assert np.array_equal(np.asarray(lmp.numpy.extract_compute("n", 1, 1))[:5][order], [1, 0, 0, 0, 1])
    f = local_by_id(lmp, "f")
    assert np.allclose(f, [[0, -fn, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, fn, 0]], rtol=0, atol=1e-12 * fn)


# ---------------------------------------------------------------- dynamics

L_A, L_B, B = 4.0, 1.0, 0.25
ETA = 1.0


def pressed_pair(tmp_path, pull, load, pair, dt, extra=(), box=Box.cube(40.0), shift=(0.0, 0.0, 0.0)):
    """Fiber B (one segment along x) across frozen fiber A (along y), pressed
    by `load` in -z and pulled along y by the equal-style expression `pull`."""
    s = np.asarray(shift)
    fibers = [one_segment(s, (0, 1, 0), L_A, B), one_segment(s + [0, 0, 2 * B + 0.1], (1, 0, 0), L_B, B)]
    forces = pair + ["group A id 1", "group B id 2", f"variable T equal {pull}",
                     f"fix press B addforce 0.0 v_T {-load}"]
    dyn = Dynamics(eta=ETA, dt=dt, ghost_cutoff=2 * L_A + 1.0, frozen_ids=(1,))
    return make_lammps(tmp_path, fibers, JT, dyn, box, extra=list(extra), forces=forces)


def gap(lmp):
    x, _ = state(lmp)
    return x[1, 2] - x[0, 2] - 2 * B


def test_frictionless_contact_settles_where_repulsion_balances_load(tmp_path):
    load = 1.0
    zt = segment_drag(ETA, L_B, B)["zt_perp"]
    # explicit relaxation of the gap: factor 1 - dt a load / zeta per step
    dt = 0.5 * zt / (ALPHA * load)
    lmp = pressed_pair(tmp_path, "0.0", load, pair_commands(), dt)
    lmp.command("run 100")
    h = np.log(F0 / load) / ALPHA
    assert gap(lmp) == pytest.approx(h, rel=1e-6)


MU_S, MU_K = 0.5, 0.3


def test_static_then_kinetic_friction_then_restick(tmp_path):
    load = 1.0
    d = segment_drag(ETA, L_B, B)
    zt = d["zt_perp"]
    kt = 0.4 * zt / 0.1
    dt = 0.1
    # pull 0.4 mu_s N until step 400, 1.6 mu_s N until 800, between mu_k N and
    # mu_s N until 1200 (still sliding), then 0.4 mu_k N (sticks again)
    pull = ('"0.2*(step<400) + 0.8*(step>=400 && step<800) + 0.4*(step>=800 && step<1200)'
            ' + 0.12*(step>=1200)"')
    lmp = pressed_pair(tmp_path, pull, load, pair_commands(MU_S, MU_K, kt), dt)

    def y_at(step):
        lmp.command(f"run {step - lmp.extract_global('ntimestep')} pre no post no")
        return state(lmp)[0][1, 1]

    lmp.command("run 0 post no")
    y = {s: y_at(s) for s in (200, 399, 600, 799, 1000, 1199, 1400, 1600)}
    assert abs(y[399] - y[200]) < 1e-6 * B
    v_slide = (0.8 - MU_K * load) / zt
    assert (y[799] - y[600]) / (199 * dt) == pytest.approx(v_slide, rel=0.02)
    v_between = (0.4 - MU_K * load) / zt
    assert (y[1199] - y[1000]) / (199 * dt) == pytest.approx(v_between, rel=0.02)
    assert abs(y[1600] - y[1400]) < 1e-6 * B


# ---------------------------------------------------------------- history

# the contact cutoff 2 L_A + 2 B + h_cut = 8.9 must stay under half of every
# perpendicular width of the box (pair_style fiber/contact refuses it
# otherwise), through the flip too: at |xy| = HALF the x planes are
# 2 HALF / sqrt(1.25) = 21.5 apart, over 2 x 8.9
HALF, TILT = 12.0, 8.0
HIST_BOX = Box((-HALF, -HALF, -HALF), (HALF, HALF, HALF), (TILT, 0.0, 0.0))
# pair 1 one unit left of the rank boundary of a 2 x 1 x 1 split at y = 0
# (x = xy/2 there), B1 reaching it
X1 = 0.5 * TILT - 1.0
# the shear of the flip tests: d(xy)/dt = 0.15 and flow +-0.075 at the y
# boundary, the flip at xy = HALF reached at step 267 (dt 0.1) from xy = TILT
FLIP_SHEAR = 0.075 / HALF
LOAD = 1.0
# stick for 100 steps (0.4 mu_s N), then slide (1.6 mu_s N)
PULL = '"0.2*(step<100) + 0.8*(step>=100)"'


def history_scene(tmp_path: Path) -> tuple[Path, list[str]]:
    """Two frictional contacts in a tilted periodic box: B1 across A1 at x = X1,
    on the boundary of a 2 x 1 x 1 decomposition, and B2 touching A2 through
    the tilted y boundary (its image is shifted by xy = TILT).  A1, A2 frozen;
    B1 pulled along y, B2 along x, both pressed onto their partner."""
    y2 = HALF - B - 0.05
    fibers = [one_segment((X1, 0, 0), (0, 1, 0), L_A, B), one_segment((X1, 0, 2 * B + 0.1), (1, 0, 0), L_B, B),
              one_segment((0, y2, 3.0), (1, 0, 0), L_B, B),
              one_segment((-TILT, y2 + 2 * B + 0.1 - 2 * HALF, 3.0), (0, 0, 1), L_B, B)]
    data = write_data(tmp_path / "hist.data", fibers, HIST_BOX)
    dt = 0.1
    kt = 0.4 * segment_drag(ETA, L_B, B)["zt_perp"] / dt
    dyn = Dynamics(eta=ETA, dt=dt, ghost_cutoff=2 * L_A + 1.0, frozen_ids=(1, 3))
    cmds = Deck(str(data), JT, dyn).setup_commands(forces=pair_commands(MU_S, MU_K, kt) + [
        "group B1 id 2", "group B2 id 4", f"variable T equal {PULL}",
        f"fix press1 B1 addforce 0.0 v_T {-LOAD}", f"fix press2 B2 addforce v_T {-LOAD} 0.0"])
    return data, cmds


def dump_commands(path: Path) -> list[str]:
    return [f"write_dump all custom {path} id x y z fx fy fz modify sort id format float %.17g"]


def read_dump(path: Path) -> np.ndarray:
    lines = path.read_text().split("\n")
    start = next(i for i, s in enumerate(lines) if s.startswith("ITEM: ATOMS")) + 1
    return np.array([[float(v) for v in s.split()] for s in lines[start:] if s.strip()])


def run_inprocess(cmds: list[str]) -> None:
    import pyfiberlmp
    lmp = pyfiberlmp.lammps_instance()
    for c in cmds:
        lmp.command(c)
    lmp.close()


def check_history_scene(out: np.ndarray) -> None:
    # both B's slide: contact history reached the kinetic branch in both
    assert out[1, 2] > 0.01 and out[3, 1] > -TILT + 0.01


def test_history_identical_across_forced_rebuilds_and_sorting(tmp_path):
    _, cmds = history_scene(tmp_path)
    run_inprocess(cmds + ["run 300"] + dump_commands(tmp_path / "plain.dump"))
    run_inprocess(cmds + ["neigh_modify every 1 delay 0 check no", "atom_modify sort 1 0.5", "run 300"]
                  + dump_commands(tmp_path / "rebuild.dump"))
    a, b = read_dump(tmp_path / "plain.dump"), read_dump(tmp_path / "rebuild.dump")
    check_history_scene(a)
    assert np.allclose(a, b, rtol=1e-12, atol=1e-12)


def test_history_identical_across_restart(tmp_path):
    _, cmds = history_scene(tmp_path)
    restart = tmp_path / "hist.restart"
    run_inprocess(cmds + ["run 150", f"write_restart {restart}", "run 150"] + dump_commands(tmp_path / "ref.dump"))
    dyn_fix = next(c for c in cmds if c.startswith("fix dyn"))
    comm = next(c for c in cmds if c.startswith("comm_modify"))
    # a restart keeps atoms, groups, styles and coefficients, not fixes or comm
    # settings; fixes defined after read_restart take their per-atom data back
    again = [f"read_restart {restart}", "fix Segments all property/atom d_hl d_qw d_qx d_qy d_qz ghost yes", comm,
             "neighbor 0.1 bin", "group frozen id 1 3", f"variable T equal {PULL}",
             f"fix press1 B1 addforce 0.0 v_T {-LOAD}", f"fix press2 B2 addforce v_T {-LOAD} 0.0", dyn_fix,
             "run 150"]
    run_inprocess(again + dump_commands(tmp_path / "restarted.dump"))
    a, b = read_dump(tmp_path / "ref.dump"), read_dump(tmp_path / "restarted.dump")
    check_history_scene(a)
    assert np.allclose(a, b, rtol=1e-12, atol=1e-12)


@pytest.mark.mpi
def test_history_identical_on_one_and_two_ranks(tmp_path):
    import pyfiberlmp  # noqa: F401  (LD_LIBRARY_PATH for the children)
    _, cmds = history_scene(tmp_path)
    out = run_ranks(tmp_path, cmds + ["run 300"])
    check_history_scene(out[1])
    assert np.allclose(out[1], out[2], rtol=1e-12, atol=1e-12)


def run_ranks(tmp_path: Path, cmds: list[str]) -> dict[int, np.ndarray]:
    """The deck run with ``lmp`` on 1 and on 2 ranks (split in x); final per-atom dumps."""
    bindir = Path(sys.executable).parent
    out = {}
    for np_ in (1, 2):
        deck = tmp_path / f"in.np{np_}"
        dump = tmp_path / f"np{np_}.dump"
        deck.write_text("\n".join(["processors 2 1 1" if np_ == 2 else "processors 1 1 1", *cmds,
                                   *dump_commands(dump)]) + "\n")
        subprocess.run([str(bindir / "mpirun"), "-np", str(np_), str(bindir / "lmp"), "-in", str(deck),
                        "-log", "none", "-screen", "none"], check=True, cwd=tmp_path, timeout=120)
        out[np_] = read_dump(dump)
    return out


@pytest.mark.mpi
def test_history_through_box_flips_on_one_and_two_ranks(tmp_path):
    """Two free pairs of crossing segments pressed together, one at the rank
    boundary (x = X1), one across the periodic y boundary, in a box sheared by
    fix deform from xy = TILT past the flip at xy = HALF (step 267); the shear
    rubs the second pair, a pull slides the first."""
    import pyfiberlmp  # noqa: F401  (LD_LIBRARY_PATH for the children)
    y2 = HALF - 0.5 * (2 * B + 0.1)
    fibers = [one_segment((X1, 0, 0), (0, 1, 0), L_A, B), one_segment((X1, 0, 2 * B + 0.1), (1, 0, 0), L_B, B),
              one_segment((0, y2, 3.0), (1, 0, 0), L_A, B),
              one_segment((2.0 - TILT, y2 + 2 * B + 0.1 - 2 * HALF, 3.0), (0, 0, 1), L_B, B)]
    data = write_data(tmp_path / "flip.data", fibers, HIST_BOX)
    dt = 0.1
    kt = 0.4 * segment_drag(ETA, L_B, B)["zt_perp"] / dt
    dyn = Dynamics(eta=ETA, dt=dt, ghost_cutoff=2 * L_A + 1.0, shear_rate=FLIP_SHEAR)
    cmds = Deck(str(data), JT, dyn).setup_commands(forces=pair_commands(MU_S, MU_K, kt) + [
        "group A1 id 1", "group B1 id 2", "group A2 id 3", "group B2 id 4", f"variable T equal {PULL}",
        f"fix press1 B1 addforce 0.0 v_T {-LOAD}", f"fix hold1 A1 addforce 0.0 0.0 {LOAD}",
        f"fix press2 B2 addforce 0.0 {-LOAD} 0.0", f"fix hold2 A2 addforce 0.0 {LOAD} 0.0"]) + [
        "compute c all fiber/contacts/local", "compute n all reduce sum c_c[4] inputs local",
        "run 270", 'print "$(epair:%.17g) $(c_n:%.17g)" file epair.txt', "run 30"]
    out = run_ranks(tmp_path, cmds)
    assert np.allclose(out[1], out[2], rtol=1e-12, atol=1e-12)
    epair, normal_forces = (float(v) for v in (tmp_path / "epair.txt").read_text().split())
    # after the flip both pairs still touch: a pair's normal force is at most about its load
    assert epair > 0.0 and normal_forces > 1.2 * LOAD
    lines = (tmp_path / "np2.dump").read_text().split("\n")
    bounds = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: BOX BOUNDS xy"))
    assert float(lines[bounds + 1].split()[2]) == pytest.approx(TILT + FLIP_SHEAR * 2 * HALF * 30.0 - 2 * HALF, rel=1e-9)


# ---------------------------------------------------------------- bad input

BAD = [
    (["pair_style fiber/contact", "pair_coeff * * -1 20 0.4 0 0"], "F0, a and h_cut must be > 0"),
    (["pair_style fiber/contact", "pair_coeff * * 10 20 0.4 -0.1 0"], "must be >= 0"),
    (["pair_style fiber/contact", "pair_coeff * * 10 20 0.4 0.3 0.5 1"], "mu_k = 0.5 exceeds static friction"),
    (["pair_style fiber/contact", "pair_coeff * * 10 20 0.4 0.3 0.2"], "needs a tangential stiffness"),
    (["pair_style fiber/contact 1.0", "pair_coeff * * 10 20 0.4 0 0"], "too short for the segments"),
    (["pair_style fiber/contact", "pair_coeff * * 10 20"], "pair_coeff needs"),
]


@pytest.mark.parametrize("cmds,message", BAD)
def test_bad_input_is_a_lammps_error_naming_the_style(tmp_path, cmds, message):
    fibers = [one_segment((0, 0, 0), (0, 1, 0), 1.0, B), one_segment((0, 0, 2 * B + 0.1), (1, 0, 0), 1.0, B)]
    with pytest.raises(Exception) as err:
        lmp = make_lammps(tmp_path, fibers, JT, Dynamics(eta=1.0, dt=1e-3, ghost_cutoff=6.0),
                          Box.cube(20.0), extra=cmds)
        lmp.command("run 0")
    assert "pair_style fiber/contact" in str(err.value) and message in str(err.value)


HALF_BOX_REFUSED = (r"pair_style fiber/contact: cutoff 8.9 is over half the periodic box width {} \(the smallest "
                    r"perpendicular width of the box at step {}\): a segment could touch two images of one "
                    r"partner; use a box at least 17.8 wide in every periodic direction, shorter segments or a "
                    r"smaller h_cut")


def long_pair() -> list[Fiber]:
    # cutoff 2 L_A + 2 B + h_cut = 8.9
    return [one_segment((0, 0, 0), (0, 1, 0), L_A, B), one_segment((0, 0, 2 * B + 0.1), (1, 0, 0), L_A, B)]


@pytest.mark.parametrize("box,width", [(Box.cube(17.0), "17"),
                                       # 19 wide, but its x planes are 19 * 19 / sqrt(19^2 + 9^2) apart
                                       (Box((-9.5,) * 3, (9.5,) * 3, (9.0, 0.0, 0.0)), "17.17")])
def test_cutoff_over_half_the_box_is_refused(tmp_path, box, width):
    lmp = make_lammps(tmp_path, long_pair(), JT, Dynamics(eta=ETA, dt=0.01, ghost_cutoff=2 * L_A + 1.0), box,
                      extra=pair_commands())
    with pytest.raises(Exception, match=HALF_BOX_REFUSED.format(width + r"\d*", 0)):
        lmp.command("run 0")
    lmp.close()
    # half a width just over the cutoff runs
    lmp = make_lammps(tmp_path, long_pair(), JT, Dynamics(eta=ETA, dt=0.01, ghost_cutoff=2 * L_A + 1.0),
                      Box.cube(17.9), extra=pair_commands())
    lmp.command("run 0")
    lmp.close()


def test_box_tilting_until_the_cutoff_is_over_half_a_width_stops_the_run(tmp_path):
    """fix deform tilts a 19-wide box from xy = 2: its x planes come within 17.8
    of each other at xy = 7.09, i.e. step 102 at d(xy)/dt = 0.5; the pair checks
    the box at each reneighboring (here every step)."""
    box = Box((-9.5,) * 3, (9.5,) * 3, (2.0, 0.0, 0.0))
    dyn = Dynamics(eta=ETA, dt=0.1, ghost_cutoff=2 * L_A + 1.0, shear_rate=0.5 / 19.0)
    lmp = make_lammps(tmp_path, long_pair(), JT, dyn, box,
                      extra=pair_commands() + ["neigh_modify every 1 delay 0 check no"])
    lmp.command("run 100")
    with pytest.raises(Exception, match=HALF_BOX_REFUSED.format(r"17.79\d*", 102)):
        lmp.command("run 10")
    lmp.close()


def _plain_lammps(cmds):
    import pyfiberlmp
    lmp = pyfiberlmp.lammps_instance()
    for c in cmds:
        lmp.command(c)


def test_wrong_atom_style_and_missing_half_lengths(tmp_path):
    box = ["units lj", "region r block 0 10 0 10 0 10", "create_box 1 r", "create_atoms 1 single 5 5 5"]
    pair = ["pair_style fiber/contact", "pair_coeff * * 10 20 0.4 0 0", "run 0"]
    with pytest.raises(Exception, match="pair_style fiber/contact requires atom_style bpm/sphere"):
        _plain_lammps(["atom_style atomic", *box, "mass 1 1", *pair])
    with pytest.raises(Exception, match="pair_style fiber/contact needs per-atom segment half-lengths"):
        _plain_lammps(["atom_style bpm/sphere", "comm_modify vel yes", *box, *pair])
