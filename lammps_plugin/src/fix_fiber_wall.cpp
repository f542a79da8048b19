#include "fix_fiber_wall.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_fiber_stokes.h"
#include "modify.h"
#include "update.h"
#include "utils.h"

#include "fiber_math.h"
#include "wall_contact.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;
using namespace FiberMath;

// fix ID group fiber/wall face coord F0 a h_cut [friction mu_s mu_k kt] [piston load drag] [implicit yes|no]
FixFiberWall::FixFiberWall(LAMMPS *lmp, int narg, char **arg) :
    FixPerAtomState(lmp, narg, arg, NHIST), dim(2), side(1), coord(0.0), normal{0.0, 0.0, 0.0}, tangential{0.0, 0.0, 0.0},
    piston(0), implicit(0), load(0.0), drag(0.0), drag_local(0.0), drag_fibers(0.0), drag_summed(false),
    speed(0.0), hl_index(-1), stokes(nullptr)
{
  const std::string me = fmt::format("fix fiber/wall {}", id);
  if (narg < 8)
    error->all(FLERR, "{}: expected 'fix ID group fiber/wall face coord F0 a h_cut [friction mu_s mu_k kt] "
               "[piston load drag] [implicit yes|no]', got {} arguments", me, narg - 3);
  const std::string face = arg[3];
  static const char *faces[6] = {"xlo", "xhi", "ylo", "yhi", "zlo", "zhi"};
  dim = -1;
  for (int k = 0; k < 6; k++)
    if (face == faces[k]) dim = k / 2, side = (k % 2) ? -1 : 1;
  if (dim < 0) error->all(FLERR, "{}: face must be xlo, xhi, ylo, yhi, zlo or zhi, got '{}'", me, face);
  if (domain->periodicity[dim])
    error->all(FLERR, "{}: a {} wall needs a non-periodic box in {} (boundary f or s)", me, face, "xyz"[dim]);
  if (dim == 2 && domain->dimension == 2) error->all(FLERR, "{}: no z wall in a 2d simulation", me);
  coord = utils::numeric(FLERR, arg[4], false, lmp);
  normal.F0 = utils::numeric(FLERR, arg[5], false, lmp);
  normal.a = utils::numeric(FLERR, arg[6], false, lmp);
  normal.hcut = utils::numeric(FLERR, arg[7], false, lmp);
  if (!(normal.F0 > 0.0) || !(normal.a > 0.0) || !(normal.hcut > 0.0))
    error->all(FLERR, "{}: F0, a and h_cut must be > 0 (got {} {} {})", me, normal.F0, normal.a, normal.hcut);

  int iarg = 8;
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    if (kw == "friction") {
      if (iarg + 3 >= narg) error->all(FLERR, "{}: keyword 'friction' needs 3 values: mu_s mu_k kt", me);
      tangential.mu_s = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      tangential.mu_k = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      tangential.kt = utils::numeric(FLERR, arg[iarg + 3], false, lmp);
      if (!(tangential.mu_s >= tangential.mu_k) || !(tangential.mu_k >= 0.0))
        error->all(FLERR, "{}: friction needs mu_s >= mu_k >= 0 (got {} {})", me, tangential.mu_s,
                   tangential.mu_k);
      if (!(tangential.kt > 0.0)) error->all(FLERR, "{}: friction needs kt > 0 (got {})", me, tangential.kt);
      iarg += 4;
    } else if (kw == "piston") {
      if (iarg + 2 >= narg) error->all(FLERR, "{}: keyword 'piston' needs 2 values: load drag", me);
      load = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      drag = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (!(load >= 0.0)) error->all(FLERR, "{}: piston load must be >= 0 (got {})", me, load);
      if (!(drag > 0.0)) error->all(FLERR, "{}: piston drag must be > 0 (got {})", me, drag);
      piston = 1;
      iarg += 3;
    } else if (kw == "implicit") {
      if (iarg + 1 >= narg) error->all(FLERR, "{}: keyword 'implicit' needs a value: yes or no", me);
      implicit = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else
      error->all(FLERR, "{}: unknown keyword '{}' (known: friction piston implicit)", me, kw);
  }

  flow[0] = flow[1] = flow[2] = 0.0;
  sums[0] = sums[1] = sums[2] = 0.0;
  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 4;
  global_freq = 1;
  extscalar = 1;
  extvector = 0;
  energy_global_flag = 0;
  restart_global = piston;
  start_state();
}

int FixFiberWall::setmask() { return INITIAL_INTEGRATE | POST_FORCE; }

void FixFiberWall::init()
{
  if (!atom->quat_flag || !atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "fix fiber/wall {} requires atom_style bpm/sphere", id);
  int flag, cols;
  hl_index = atom->find_custom("hl", flag, cols);
  if (hl_index < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "fix fiber/wall {} needs per-atom segment half-lengths: define "
               "'fix Segments all property/atom d_hl d_qw d_qx d_qy d_qz ghost yes' before read_data", id);
  // a piston sums the forces of the fixes before it and the weight
  stokes = nullptr;
  for (auto *ifix : modify->get_fix_list())
    if (!stokes) stokes = dynamic_cast<FixFiberStokes *>(ifix);
  if (implicit && !stokes)
    error->all(FLERR, "fix fiber/wall {}: 'implicit yes' needs fix fiber/stokes, whose solve takes the wall's "
               "stiffness", id);
  if (piston) {
    bool after = false;
    for (auto *ifix : modify->get_fix_list()) {
      if (ifix == this) after = true;
      else if (after && (ifix->setmask() & POST_FORCE))
        error->all(FLERR, "fix fiber/wall {}: a piston must be defined after fix {} ({}), which adds forces",
                   id, ifix->id, ifix->style);
    }
  }
}

void FixFiberWall::setup(int vflag) { post_force(vflag); }

// the piston moves with the velocity of the forces of the step, as the segments do
void FixFiberWall::initial_integrate(int)
{
  coord += side * speed * update->dt;
}

template <class F> void FixFiberWall::each_cap(F &&f)
{
  double **quat = atom->quat;
  const double *hl = atom->dvector[hl_index];
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    double p[3];
    quat_axis(quat[i], p);
    for (int cap = 0; cap < 2; cap++) f(i, p, cap ? hl[i] : -hl[i], &state[i][NCAP * cap]);
  }
}

void FixFiberWall::post_force(int)
{
  double **x = atom->x, **f = atom->f, **torque = atom->torque;
  const double *radius = atom->radius;
  double n[3];
  inward_normal(n);
  const double c = side * coord;
  const double dt = update->dt;
  const bool friction = tangential.active();
  // setup forces re-evaluate the stored friction state without adding slip
  // and without changing it
  const bool advance = !update->setupflag;
  // the explicit piston's friction sees the speed it moved with
  const double before = speed;
  if (piston) update_speed(advance);
  const double moving = implicit ? speed : before;
  // local sums: normal force, contacts, energy
  double local[3] = {0.0, 0.0, 0.0};
  each_cap([&](int i, const double *p, double s, double *hc) {
    // setup forces use a copy: re-deciding the state of a sliding spring,
    // clamped to the limit, is a tie that rounding would break either way
    double scratch[NCAP];
    if (!advance) hc = std::copy(hc, hc + NCAP, scratch) - NCAP;
    const double h = WallContact::cap_gap(x[i], p, s, radius[i], n, c);
    // the law lets a cap press into the surface as into another fiber's; the axis itself never passes
    if (h < -radius[i])
      error->one(FLERR, "fix fiber/wall {}: the axis of segment {} (fiber {}) passed the plane at step {} "
                 "(cap gap {:.3g} radii): a cap carries more than the law holds at a radius' overlap, "
                 "F0 exp(a b) = {:.3g}; lower the load or the time step", id, atom->tag[i], atom->molecule[i],
                 update->ntimestep, h / radius[i], normal.F0 * std::exp(normal.a * radius[i]));
    double fi[3] = {0.0, 0.0, 0.0}, ti[3] = {0.0, 0.0, 0.0};
    const double fn = WallContact::add_cap_force(normal, h, s, p, n, fi, ti);
    if (fn == 0.0) {
      reset_cap(hc);
      return;
    }
    if (implicit && moving != 0.0) {
      // the wall moves over the step: k w J of the end-of-step force (wall_contact.h)
      const double kw = dt * normal.a * fn * moving;
      for (int k = 0; k < 3; k++) fi[k] += kw * n[k];
      const double arm[3] = {s * p[0], s * p[1], s * p[2]};
      double an[3];
      cross(arm, n, an);
      for (int k = 0; k < 3; k++) ti[k] += kw * an[k];
    }
    if (friction) {
      if (hc[4] == 0.0) reset_cap(hc), hc[4] = 1.0;
      // implicit: the last solve's end-of-step stretch (settle_springs)
      else if (implicit && advance) std::copy(hc + 5, hc + 8, hc);
      const double arm[3] = {s * p[0], s * p[1], s * p[2]};
      double vrel[3], ft[3], tt[3];
      cap_slip_velocity(i, arm, n, moving, vrel);
      tangential.apply(hc, hc[3], n, vrel, implicit ? 0.0 : dt, advance, fn, ft);
      cross(arm, ft, tt);
      for (int k = 0; k < 3; k++) fi[k] += ft[k], ti[k] += tt[k];
    }
    for (int k = 0; k < 3; k++) {
      f[i][k] += fi[k];
      torque[i][k] += ti[k];
    }
    local[0] += fn;
    local[1] += 1.0;
    local[2] += normal.energy(h);
  });
  MPI_Allreduce(local, sums, 3, MPI_DOUBLE, MPI_SUM, world);
}

/* An implicit wall's friction springs end the step stretched by the slip of the
   solved velocities with the step's arms (the solve's linearization, -dt kt P (v
   + omega x s p)), and the next step starts from that stretch: added at the next
   step with that step's arms, a fast-turning cap's spring would start from a
   force no step solved for.  The spring of the step's start stays, so that a
   setup (a split run, a restart) re-evaluates the forces of the last step and
   solves its velocities again. */
void FixFiberWall::settle_springs()
{
  if (!tangential.active()) return;
  double n[3];
  inward_normal(n);
  each_cap([&](int i, const double *p, double s, double *hc) {
    if (hc[4] == 0.0) return;
    const double arm[3] = {s * p[0], s * p[1], s * p[2]};
    double vrel[3];
    cap_slip_velocity(i, arm, n, speed, vrel);
    std::copy(hc, hc + 3, hc + 5);
    ContactTangential::Coulomb::add_slip(hc + 5, n, vrel, update->dt);
  });
}

// +-1 along axis dim: the normal into the fibers' side
void FixFiberWall::inward_normal(double n[3]) const
{
  for (int k = 0; k < 3; k++) n[k] = k == dim ? 1.0 * side : 0.0;
}

// the velocity of cap point x + arm of owned atom i relative to the wall moving at wall_speed along n
void FixFiberWall::cap_slip_velocity(int i, const double arm[3], const double n[3], double wall_speed,
                                     double vrel[3]) const
{
  double w[3];
  cross(atom->omega[i], arm, w);
  for (int k = 0; k < 3; k++) vrel[k] = atom->v[i][k] + w[k] - wall_speed * n[k];
}

/* Inertialess piston: load = drag * speed + the segments' push + the fluid's
   drag on the segments, which the fluid passes on to the piston.  Every
   segment is in force balance, so that drag is minus all other forces on
   them (weight included): the push cancels and what remains is the load and
   the segments' weight less what the other walls (the screen) hold, r(speed)
   = load + push(speed) - drag speed = 0; what the screen holds does not drive
   the flow.  Explicit: speed = (load + push) / drag with the forces of the
   step's start.  Implicit (docs/model.md 7.4): the screen's share responds
   to the speed within the step, up to the drag of all the group's segments
   (the plug flow pushes every held segment onto the screen) plus the
   stiffness k of the piston's own caps (its motion compresses them), so one
   Newton step on r per time step with that bound of the slope,
   speed += r / (drag + drag_fibers + sum k), contracts for any dt and is
   exact at rest. */
void FixFiberWall::update_speed(bool advance)
{
  double **x = atom->x, **f = atom->f, **quat = atom->quat;
  const double *radius = atom->radius, *hl = atom->dvector[hl_index];
  double n[3];
  inward_normal(n);
  const double c = side * coord;
  // the forces the segments feel from everything but the fluid and this wall, along n;
  // the stiffness of this wall's caps; the drag of the last solve
  double local[3] = {0.0, 0.0, drag_summed ? drag_local : 0.0};
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    local[0] += dot(f[i], n);
    if (stokes) {
      double fb[3];
      stokes->body_force(i, fb);
      local[0] += dot(fb, n);
    }
    if (!implicit) continue;
    double p[3];
    quat_axis(quat[i], p);
    for (int cap = 0; cap < 2; cap++) {
      const double h = WallContact::cap_gap(x[i], p, cap ? hl[i] : -hl[i], radius[i], n, c);
      if (normal.active(h)) local[1] += update->dt * normal.a * normal.force(h);
    }
  }
  double all[3];
  MPI_Allreduce(local, all, 3, MPI_DOUBLE, MPI_SUM, world);
  if (drag_summed) drag_fibers = all[2];
  drag_summed = false;
  drag_local = 0.0;
  if (!implicit)
    speed = (load + all[0]) / drag;
  else if (advance)
    speed += (load + all[0] - drag * speed) / (drag + drag_fibers + all[1]);
  for (int k = 0; k < 3; k++) flow[k] = speed * n[k];
}

// what couple() needs of owned atom i: 0 outside the group, else 1 + the caps' stick flags (bits 1, 2)
double FixFiberWall::segment_code(int i) const
{
  if (!(atom->mask[i] & groupbit)) return 0.0;
  return 1.0 + (state[i][3] != 0.0 ? 2.0 : 0.0) + (state[i][NCAP + 3] != 0.0 ? 4.0 : 0.0);
}

void FixFiberWall::couple(double code, FiberChain::Segment &g, double dt)
{
  const int bits = static_cast<int>(code);
  if (!(bits & 1) || g.frozen) return;
  double n[3];
  inward_normal(n);
  if (piston) {
    const double pn = dot(g.p, n);
    drag_local += g.zt_perp + (g.zt_par - g.zt_perp) * pn * pn;
    drag_summed = true;
  }
  double K[6][6] = {};
  double k = 0.0;
  for (int cap = 0; cap < 2; cap++) {
    const double s = cap ? g.l : -g.l;
    const double kc = WallContact::add_cap_stiffness(normal, WallContact::cap_gap(g.r, g.p, s, g.b, n, side * coord),
                                                     s, g.p, n, dt, K);
    // a sticking spring is implicit too (its explicit limit dt kt m < 2 counts the
    // cap's rotational mobility l^2 / zr); a sliding one pulls mu_k F_N
    if (kc > 0.0 && tangential.active() && (bits & (2 << cap)))
      WallContact::add_cap_spring_stiffness(tangential.kt, s, g.p, n, dt, K);
    k += kc;
  }
  if (k == 0.0) return;
  if (!g.stiff) {
    g.stiff = true;
    for (int r = 0; r < 6; r++)
      for (int c = 0; c < 6; c++) g.K[r][c] = 0.0;
  }
  for (int r = 0; r < 6; r++)
    for (int c = 0; c < 6; c++) g.K[r][c] += K[r][c];
}

double FixFiberWall::compute_scalar() { return sums[2]; }

// 1: plane position, 2: its velocity along the axis, 3: normal force of the
// segments on the wall, 4: caps in contact
double FixFiberWall::compute_vector(int i)
{
  switch (i) {
    case 0: return coord;
    case 1: return side * speed;
    case 2: return sums[0];
    default: return sums[1];
  }
}

// the plug flow between screen and piston, read by fix fiber/stokes
void *FixFiberWall::extract(const char *name, int &dimension)
{
  if (strcmp(name, "fiber_flow") == 0) {
    dimension = 1;
    return flow;
  }
  return nullptr;
}

// an implicit piston's speed is its own state (one Newton step per time step); the
// state is global, the same on every rank, and only rank 0 holds the file
void FixFiberWall::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  const double list[3] = {coord, speed, drag_fibers};
  const int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 3, fp);
}

void FixFiberWall::restart(char *buf)
{
  // LAMMPS hands a restart's state to any fix of the same ID and style: a plane held
  // where a piston was (the handsheet's pull) keeps its own position, at rest, instead
  // of the piston's speed and plug flow
  if (!piston) return;
  const auto *list = reinterpret_cast<double *>(buf);
  coord = list[0];
  speed = list[1];
  drag_fibers = list[2];
  for (int k = 0; k < 3; k++) flow[k] = 0.0;
  flow[dim] = side * speed;
}

// no contact: no spring, sticking when it forms
void FixFiberWall::reset_cap(double *h)
{
  for (int k = 0; k < NCAP; k++) h[k] = 0.0;
  h[3] = 1.0;
}

void FixFiberWall::set_arrays(int i)
{
  reset_cap(state[i]);
  reset_cap(state[i] + NCAP);
}
