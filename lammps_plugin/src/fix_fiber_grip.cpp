#include "fix_fiber_grip.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_fiber_stokes.h"
#include "group.h"
#include "modify.h"
#include "update.h"
#include "utils.h"

#include "fiber_math.h"
#include "grip_drive.h"

#include <algorithm>
#include <cmath>
#include <vector>

using namespace LAMMPS_NS;
using namespace FixConst;
using namespace FiberMath;

// fix ID group fiber/grip dim X1 X2 u_p [implicit yes|no]
FixFiberGrip::FixFiberGrip(LAMMPS *lmp, int narg, char **arg) :
    FixPerAtomState(lmp, narg, arg, NGRIP), dim(0), speed(0.0), disp(0.0), gripped(0), implicit(0), eta(0.0),
    a_over_l(1.0), hl_index(-1), summed(true)
{
  if (narg != 7 && narg != 9)
    error->all(FLERR, "fix fiber/grip {}: expected 'fix ID group fiber/grip x|y|z X1 X2 u_p [implicit yes|no]', "
               "got {} arguments", id, narg - 3);
  const std::string d = arg[3];
  if (d != "x" && d != "y" && d != "z")
    error->all(FLERR, "fix fiber/grip {}: direction must be x, y or z, got '{}'", id, d);
  dim = d[0] - 'x';
  plane[0] = utils::numeric(FLERR, arg[4], false, lmp);
  plane[1] = utils::numeric(FLERR, arg[5], false, lmp);
  speed = utils::numeric(FLERR, arg[6], false, lmp);
  if (!(plane[0] < plane[1]))
    error->all(FLERR, "fix fiber/grip {}: needs X1 < X2, got {} {}", id, plane[0], plane[1]);
  if (plane[0] < domain->boxlo[dim] || plane[1] > domain->boxhi[dim])
    error->all(FLERR, "fix fiber/grip {}: planes {} {} outside the box [{}, {}] in {}", id, plane[0], plane[1],
               domain->boxlo[dim], domain->boxhi[dim], d);
  if (!std::isfinite(speed)) error->all(FLERR, "fix fiber/grip {}: u_p must be finite, got {}", id, speed);
  if (narg == 9) {
    if (std::string(arg[7]) != "implicit")
      error->all(FLERR, "fix fiber/grip {}: unknown keyword '{}' (known: implicit)", id, arg[7]);
    implicit = utils::logical(FLERR, arg[8], false, lmp);
  }

  for (int k = 0; k < 4; k++) local[k] = sums[k] = 0.0;
  vector_flag = 1;
  size_vector = 6;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  start_state();
}

int FixFiberGrip::setmask() { return INITIAL_INTEGRATE | (implicit ? 0 : POST_FORCE); }

void FixFiberGrip::init()
{
  if (!atom->quat_flag || !atom->radius_flag || !atom->torque_flag)
    error->all(FLERR, "fix fiber/grip {} requires atom_style bpm/sphere", id);
  int flag, cols;
  hl_index = atom->find_custom("hl", flag, cols);
  if (hl_index < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "fix fiber/grip {} needs per-atom segment half-lengths d_hl (fix property/atom)", id);
  // the drive uses the segments' own drag, as fix fiber/stokes computes it
  // (implicit: the pins must be known when fix fiber/stokes's setup solves, so it comes after)
  const FixFiberStokes *stokes = nullptr;
  bool after = false;
  for (auto *ifix : modify->get_fix_list()) {
    if (ifix == this) after = true;
    if (!stokes && (stokes = dynamic_cast<FixFiberStokes *>(ifix)) && !after && implicit)
      error->all(FLERR, "fix fiber/grip {}: 'implicit yes' needs fix fiber/stokes {} defined after it", id,
                 stokes->id);
  }
  if (!stokes) error->all(FLERR, "fix fiber/grip {} needs fix fiber/stokes (defined after it)", id);
  eta = stokes->viscosity();
  a_over_l = stokes->semiaxis();
}

void FixFiberGrip::find_crossing()
{
  double **x = atom->x, **quat = atom->quat;
  const double *hl = atom->dvector[hl_index];
  int local[2] = {0, 0}, bad = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    set_arrays(i);
    if (!(atom->mask[i] & groupbit)) continue;
    double p[3];
    quat_axis(quat[i], p);
    const double reach = hl[i] * std::fabs(p[dim]);
    for (int side = 0; side < 2; side++) {
      if (!(x[i][dim] - reach < plane[side] && plane[side] < x[i][dim] + reach)) continue;
      if (state[i][0] != 0.0) bad = 1;
      const double s = (plane[side] - x[i][dim]) / p[dim];
      state[i][0] = side ? 1.0 : -1.0;
      state[i][1] = s;
      for (int k = 0; k < 3; k++) state[i][2 + k] = x[i][k] + s * p[k];
      local[side]++;
    }
  }
  int anybad, count[2];
  MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, world);
  if (anybad)
    error->all(FLERR, "fix fiber/grip {}: a segment crosses both planes; move them further apart", id);
  MPI_Allreduce(local, count, 2, MPI_INT, MPI_SUM, world);
  for (int side = 0; side < 2; side++)
    if (count[side] == 0)
      error->all(FLERR, "fix fiber/grip {}: no segment of group {} crosses the plane {} = {}", id,
                 group->names[igroup], "xyz"[dim], plane[side]);
  if (implicit) refuse_fibers_at_both_planes();
  gripped = 1;
}

// pinned at both planes, an inextensible fiber's points cannot move apart once the
// chain between them is straight (the explicit drive lets such points lag instead)
void FixFiberGrip::refuse_fibers_at_both_planes()
{
  tagint maxmol = 0, allmax;
  for (int i = 0; i < atom->nlocal; i++) maxmol = std::max(maxmol, atom->molecule[i]);
  MPI_Allreduce(&maxmol, &allmax, 1, MPI_LMP_TAGINT, MPI_MAX, world);
  std::vector<int> held(allmax + 1, 0), allheld(allmax + 1);
  for (int i = 0; i < atom->nlocal; i++)
    if (state[i][0] != 0.0) held[atom->molecule[i]] |= state[i][0] > 0.0 ? 2 : 1;
  MPI_Allreduce(held.data(), allheld.data(), static_cast<int>(held.size()), MPI_INT, MPI_BOR, world);
  for (tagint m = 1; m <= allmax; m++)
    if (allheld[m] == 3)
      error->all(FLERR, "fix fiber/grip {}: fiber {} crosses both planes; with 'implicit yes' its points "
                 "could not move apart once it is straight: move the planes further apart than its length", id, m);
}

void FixFiberGrip::setup(int vflag)
{
  if (!gripped) find_crossing();
  if (!implicit) post_force(vflag);
}

void FixFiberGrip::initial_integrate(int) { disp += speed * update->dt; }

// gripped local atom i: its axis p, the arm d from its centre to the point, and the
// velocity w that brings the point to its place on the path at the end of the step
void FixFiberGrip::point_velocity(int i, double p[3], double d[3], double w[3]) const
{
  const double dt = update->dt;
  double delta[3];
  quat_axis(atom->quat[i], p);
  for (int k = 0; k < 3; k++) {
    d[k] = state[i][1] * p[k];
    delta[k] = state[i][2 + k] - atom->x[i][k] - d[k];
  }
  delta[dim] += state[i][0] * (disp + speed * dt);
  domain->minimum_image(FLERR, delta);
  for (int k = 0; k < 3; k++) w[k] = delta[k] / dt;
}

// the force that, with the forces already on the segment, would bring each
// gripped point to its next position in one step if the segment were free;
// the rest of the fiber slows it, and the remaining lag is taken up on the
// following steps
void FixFiberGrip::post_force(int)
{
  double **f = atom->f, **torque = atom->torque;
  const double *radius = atom->radius, *hl = atom->dvector[hl_index];
  clear_pin_forces();
  for (int i = 0; i < atom->nlocal; i++) {
    if (state[i][0] == 0.0) continue;
    double p[3], d[3], w[3], F[3], t[3];
    point_velocity(i, p, d, w);
    const auto z = GripDrive::spheroid_drag(eta, a_over_l * hl[i], radius[i]);
    GripDrive::point_force(z, p, d, w, f[i], torque[i], F);
    cross(d, F, t);
    for (int k = 0; k < 3; k++) {
      f[i][k] += F[k];
      torque[i][k] += t[k];
    }
    add_pin_force(i, F);
  }
}

// the pin of owned atom i: gripped (0 or 1), its axial coordinate, the point's velocity
void FixFiberGrip::pin_fields(int i, double *b) const
{
  for (int k = 0; k < NPIN; k++) b[k] = 0.0;
  if (state[i][0] == 0.0) return;
  double p[3], d[3];
  point_velocity(i, p, d, b + 2);
  b[0] = 1.0;
  b[1] = state[i][1];
}

// the pin of pin_fields on the segment g (its velocity is the same in every frame)
void FixFiberGrip::set_pin(const double *b, FiberChain::Segment &g)
{
  g.pinned = b[0] != 0.0;
  g.pin_s = b[1];
  for (int k = 0; k < 3; k++) g.pin_w[k] = b[2 + k];
}

void FixFiberGrip::clear_pin_forces()
{
  for (double &s : local) s = 0.0;
  summed = false;
}

void FixFiberGrip::add_pin_force(int i, const double F[3])
{
  if (state[i][0] == 0.0) return;
  const int s = state[i][0] > 0.0 ? 0 : 1;
  local[s] += F[dim];
  local[2 + s] += 1.0;
}

// 1: tensile force (F+ - F-)/2, 2: force of the + grips along the axis,
// 3: of the - grips, 4: distance between the grips, 5, 6: gripped segments + and -
double FixFiberGrip::compute_vector(int i)
{
  // the forces' sum over ranks once they are asked for (every rank asks, as for thermo)
  if (!summed) {
    MPI_Allreduce(local, sums, 4, MPI_DOUBLE, MPI_SUM, world);
    summed = true;
  }
  switch (i) {
    case 0: return 0.5 * (sums[0] - sums[1]);
    case 1: return sums[0];
    case 2: return sums[1];
    case 3: return plane[1] - plane[0] + 2.0 * disp;
    case 4: return sums[2];
    default: return sums[3];
  }
}

// global state, the same on every rank: only rank 0 holds the file
void FixFiberGrip::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  const double list[2] = {disp, static_cast<double>(gripped)};
  const int size = sizeof(list);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list, sizeof(double), 2, fp);
}

void FixFiberGrip::restart(char *buf)
{
  const auto *list = reinterpret_cast<double *>(buf);
  disp = list[0];
  gripped = static_cast<int>(list[1]);
}

void FixFiberGrip::set_arrays(int i)
{
  for (int k = 0; k < NGRIP; k++) state[i][k] = 0.0;
}
