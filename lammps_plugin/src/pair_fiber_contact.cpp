/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

#include "pair_fiber_contact.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "bond_fiber.h"
#include "fix_fiber_contact_history.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include "contact_joint.h"
#include "fiber_geometry.h"
#include "fiber_math.h"
#include "fiber_selfcontact.h"

#include <algorithm>
#include <cmath>

using namespace LAMMPS_NS;
using namespace FiberMath;

static const char *HISTORY_ID = "FIBER_CONTACT_HISTORY";
static constexpr int NLAW = 6;    // F0 a h_cut mu_s mu_k kt

PairFiberContact::PairFiberContact(LAMMPS *lmp) :
    Pair(lmp), record_flag(0), link_flag(0), nrow(0), cut_user(0.0), cut_auto(0.0), hl_max(0.0), b_max(0.0), hl_index(-1), history(nullptr)
{
  // contact forces act at the contact points and only on owned atoms (half
  // list, newton off): the virial is tallied per pair, not from f.r
  no_virial_fdotr_compute = 1;
  restartinfo = 1;
  single_enable = 0;
}

PairFiberContact::~PairFiberContact()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
  if (modify && modify->get_fix_by_id(HISTORY_ID)) modify->delete_fix(HISTORY_ID);
}

void PairFiberContact::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  memory->create(cutsq, n, n, "pair:cutsq");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
  nrow = n;
  laws.assign(n * n, Law{{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}});
}

// pair_style fiber/contact [cutoff]
void PairFiberContact::settings(int narg, char **arg)
{
  if (narg > 1)
    error->all(FLERR, "pair_style fiber/contact: expected 'pair_style fiber/contact [cutoff]', got {} "
               "arguments", narg);
  cut_user = narg ? utils::numeric(FLERR, arg[0], false, lmp) : 0.0;
  if (narg && !(cut_user > 0.0))
    error->all(FLERR, "pair_style fiber/contact: cutoff must be > 0 (or omitted), got {}", cut_user);
}

// pair_coeff I J F0 a h_cut mu_s mu_k [kt]   (kt only matters with friction)
void PairFiberContact::coeff(int narg, char **arg)
{
  if (narg != 1 + NLAW && narg != 2 + NLAW)
    error->all(FLERR, "pair_style fiber/contact: pair_coeff needs 'I J F0 a h_cut mu_s mu_k [kt]', got {} "
               "values", narg);
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  double c[NLAW] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (int k = 0; k < narg - 2; k++) c[k] = utils::numeric(FLERR, arg[2 + k], false, lmp);
  const double F0 = c[0], a = c[1], hcut = c[2], mus = c[3], muk = c[4], kt = c[5];
  if (!(F0 > 0.0) || !(a > 0.0) || !(hcut > 0.0))
    error->all(FLERR, "pair_style fiber/contact: pair_coeff F0, a and h_cut must be > 0 (got {} {} {})",
               F0, a, hcut);
  if (!(mus >= 0.0) || !(muk >= 0.0) || !(kt >= 0.0))
    error->all(FLERR, "pair_style fiber/contact: pair_coeff mu_s, mu_k and kt must be >= 0 (got {} {} {})",
               mus, muk, kt);
  if (muk > mus)
    error->all(FLERR, "pair_style fiber/contact: kinetic friction mu_k = {} exceeds static friction "
               "mu_s = {}; pair_coeff needs mu_s >= mu_k", muk, mus);
  if (mus > 0.0 && !(kt > 0.0 && std::isfinite(kt)))
    error->all(FLERR, "pair_style fiber/contact: friction (mu_s = {}) needs a tangential stiffness: "
               "give kt > 0 as the last pair_coeff value (got {})", mus, kt);
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      law(i, j) = Law{{F0, a, hcut}, {kt, mus, muk}};
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "pair_style fiber/contact: pair_coeff {} {} sets no type pair", arg[0], arg[1]);
}

void PairFiberContact::init_style()
{
  if (!atom->quat_flag || !atom->radius_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "pair_style fiber/contact requires atom_style bpm/sphere (per-atom quat, radius, "
               "omega, torque)");
  int flag, cols;
  hl_index = atom->find_custom("hl", flag, cols);
  if (hl_index < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "pair_style fiber/contact needs per-atom segment half-lengths: define "
               "'fix Segments all property/atom d_hl d_qw d_qx d_qy d_qz ghost yes' before read_data");
  if (!comm->ghost_velocity)
    error->all(FLERR, "pair_style fiber/contact needs ghost orientations and velocities: add "
               "'comm_modify vel yes'");

  // the neighbor cutoff must reach every pair of segments whose surfaces
  // can come within h_cut: centre distance l_i + l_j + b_i + b_j + h_cut
  double local[2] = {0.0, 0.0}, global[2];
  int bad = 0, anybad;
  const double *hl = atom->dvector[hl_index];
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(hl[i] > 0.0) || !(atom->radius[i] > 0.0)) bad = 1;
    local[0] = std::max(local[0], hl[i]);
    local[1] = std::max(local[1], atom->radius[i]);
  }
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, world);
  if (anybad)
    error->all(FLERR, "pair_style fiber/contact: every segment needs a half-length d_hl > 0 and a "
               "radius > 0; check the data file's Segments section and diameters");
  double hcutmax = 0.0;
  bool friction = false;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (!setflag[i][j])
        error->all(FLERR, "pair_style fiber/contact: no pair_coeff for atom types {} {} (there is no "
                   "mixing rule)", i, j);
      hcutmax = std::max(hcutmax, law(i, j).normal.hcut);
      friction = friction || law(i, j).tangential.active();
    }
  hl_max = global[0];
  b_max = global[1];
  cut_auto = 2.0 * global[0] + 2.0 * global[1] + hcutmax;
  if (cut_user > 0.0 && cut_user < cut_auto)
    error->all(FLERR, "pair_style fiber/contact: cutoff {} is too short for the segments: contacts "
               "need 2*max(hl) + 2*max(radius) + max(h_cut) = {}; omit the cutoff or use at least that",
               cut_user, cut_auto);

  check_box();

  // the joint rule reads the chain neighbours at the joints (joint_neighbor): an
  // owned segment's are within 2 max(hl) < cutoff; a ghost's matter only if they come
  // within h_cut + b of the owned partner, so within cutoff + max(b) of the subdomain
  const double need = (cut_user > 0.0 ? cut_user : cut_auto) + neighbor->skin + b_max;
  if (comm->cutghostuser < need) {
    comm->cutghostuser = need;
    if (comm->me == 0)
      utils::logmesg(lmp, "pair_style fiber/contact: ghost cutoff {:.6g} (the chain neighbours at the joints)\n",
                     need);
  }

  build_self_exclusions();

  // half list with newton off (as granular styles with fix neigh/history and
  // newton off): a pair of two owned atoms is evaluated once, a pair with a
  // ghost by both owners, so the history of a pair lives with both atoms and
  // never has to be sent back to an owner
  neighbor->add_request(this, NeighConst::REQ_NEWTON_OFF);

  // frictionless contacts keep no history at all
  history = nullptr;
  if (friction) {
    history = dynamic_cast<FixFiberContactHistory *>(modify->get_fix_by_id(HISTORY_ID));
    if (!history)
      history = dynamic_cast<FixFiberContactHistory *>(
          modify->add_fix(std::string(HISTORY_ID) + " all fiber/contact/history"));
    if (!history)
      error->all(FLERR, "pair_style fiber/contact: fix ID {} exists but is not fix fiber/contact/history",
                 HISTORY_ID);
  }
}

// the box at init, at each setup and at each reneighboring (a shrinking or
// tilting box, fix deform): the cutoff must stay within half of every
// perpendicular periodic width, or a segment could touch two images of one
// partner (or its own image); the force cutoff counts, not cutoff + skin: the
// neighbor list may hold a further image of a partner, but only the minimum
// image can be within the force cutoff, and only it can be in contact
void PairFiberContact::check_box() const
{
  double width;
  if (!images_in_reach(&width)) return;
  const double cut = cut_user > 0.0 ? cut_user : cut_auto;
  error->all(FLERR, "pair_style fiber/contact: cutoff {:.6g} is over half the periodic box width {:.6g} (the "
             "smallest perpendicular width of the box at step {}): a segment could touch two images "
             "of one partner; use a box at least {:.6g} wide in every periodic direction, shorter "
             "segments or a smaller h_cut", cut, width, update->ntimestep, 2.0 * cut);
}

// a partner within the cutoff must be unique: its history is keyed by atom
// ID, and a segment must not meet its own image.  A cutoff over half a
// periodic width makes that possible; fix fiber/stokes then checks each step.
bool PairFiberContact::images_in_reach(double *width_out) const
{
  // plane spacings of the (possibly tilted) box: 1/|rows of h_inv|
  const double *hi = domain->h_inv;
  const double rows[3][3] = {{hi[0], hi[5], hi[4]}, {0.0, hi[1], hi[3]}, {0.0, 0.0, hi[2]}};
  const int periodic[3] = {domain->xperiodic, domain->yperiodic, domain->zperiodic};
  double width = INFINITY;
  for (int d = 0; d < domain->dimension; d++)
    if (periodic[d]) width = std::min(width, 1.0 / norm(rows[d]));
  if (width_out) *width_out = width;
  return (cut_user > 0.0 ? cut_user : cut_auto) > 0.5 * width;
}

// calls visit(i, j, surface gap) for every neighbor pair of this rank that a
// contact law could see (special weight not 0), the partner's images included:
// a pair of owned atoms once, a pair with a ghost once on each owner's rank
template <class Visit> void PairFiberContact::for_each_neighbor_gap(Visit visit) const
{
  double **x = atom->x, **quat = atom->quat;
  const double *radius = atom->radius, *hl = atom->dvector[hl_index];
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    double pi[3], pj[3];
    quat_axis(quat[i], pi);
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      int j = list->firstneigh[i][jj];
      if (force->special_lj[sbmask(j)] == 0.0) continue;
      j &= NEIGHMASK;
      if (self_excluded(i, j)) continue;
      quat_axis(quat[j], pj);
      const double r[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
      const auto cp = FiberGeometry::closest_points(r, pi, hl[i], pj, hl[j]);
      visit(i, j, cp.dist - radius[i] - radius[j]);
    }
  }
}

tagint PairFiberContact::contact_with_two_images(tagint &other) const
{
  // (owned atom, partner) of each contact, from both sides of a pair of owned
  // atoms (the half list holds it once): a repeated partner of one atom, or
  // its own ID, is a second image
  std::vector<std::pair<tagint, tagint>> touching;
  for_each_neighbor_gap([&](int i, int j, double h) {
    if (!law(atom->type[i], atom->type[j]).normal.active(h)) return;
    touching.emplace_back(atom->tag[i], atom->tag[j]);
    if (j < atom->nlocal) touching.emplace_back(atom->tag[j], atom->tag[i]);
  });
  std::sort(touching.begin(), touching.end());
  for (size_t k = 0; k < touching.size(); k++)
    if (touching[k].first == touching[k].second || (k > 0 && touching[k] == touching[k - 1])) {
      other = touching[k].second;
      return touching[k].first;
    }
  return 0;
}

double PairFiberContact::max_friction_kt() const
{
  double kt = 0.0;
  for (const auto &l : laws)
    if (l.tangential.active()) kt = std::max(kt, l.tangential.kt);
  return kt;
}

double PairFiberContact::deepest_overlap(tagint &ti, tagint &tj) const
{
  double worst = 0.0;
  ti = tj = 0;
  for_each_neighbor_gap([&](int i, int j, double h) {
    if (atom->tag[i] == atom->tag[j]) return;
    const double depth = -h / std::min(atom->radius[i], atom->radius[j]);
    if (depth > worst) worst = depth, ti = atom->tag[i], tj = atom->tag[j];
  });
  return worst;
}

double PairFiberContact::init_one(int i, int j)
{
  if (!setflag[i][j])
    error->all(FLERR, "pair_style fiber/contact: no pair_coeff for atom types {} {}", i, j);
  law(j, i) = law(i, j);
  return cut_user > 0.0 ? cut_user : cut_auto;
}

void PairFiberContact::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  // the box may have shrunk or tilted since init: checked where the lists
  // are built (each setup and reneighboring), a few flops
  if (neighbor->ago == 0) check_box();
  double **x = atom->x, **v = atom->v, **omega = atom->omega, **quat = atom->quat;
  double **f = atom->f, **torque = atom->torque;
  const double *radius = atom->radius, *hl = atom->dvector[hl_index];
  const tagint *tag = atom->tag;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const double *special_lj = force->special_lj;
  const double dt = update->dt;
  // forces of the setup step re-evaluate the stored state: no slip is added
  const bool advance = !update->setupflag;

  records.clear();
  ncontact.assign(nlocal, 0);
  links.clear();
  pending.clear();
  // the history is read from the last step's store (a contact crossing a
  // joint reads its neighbour's, on a ghost when on another rank) and written
  // to next, swapped in at the end
  if (history) {
    if (comm->nprocs > 1) history->forward_ghosts();
    if (next.size() < static_cast<size_t>(nlocal)) next.resize(nlocal);
    for (int i = 0; i < nlocal; i++) next[i].clear();
  }

  const int inum = list->inum;
  const int *ilist = list->ilist, *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    double pi[3];
    quat_axis(quat[i], pi);
    const int *jlist = firstneigh[i];
    for (int jj = 0; jj < numneigh[i]; jj++) {
      int j = jlist[jj];
      // special weight 0 (adjacent segments, special_bonds lj 0 1 1): no contact
      if (special_lj[sbmask(j)] == 0.0) continue;
      j &= NEIGHMASK;
      const Law &lw = law(type[i], type[j]);
      const double rij[3] = {x[i][0] - x[j][0], x[i][1] - x[j][1], x[i][2] - x[j][2]};
      // bounding spheres first: most neighbor pairs end here
      const double reach = hl[i] + hl[j] + radius[i] + radius[j] + lw.normal.hcut;
      if (dot(rij, rij) >= reach * reach) continue;
      if (tag[j] == tag[i]) continue;    // a periodic image of the segment itself
      if (self_excluded(i, j)) continue;    // the fiber's own shape at rest, not contact

      // the pair is evaluated in one orientation (lower atom ID first), so that
      // both owners of a pair with a ghost agree on the geometry and the history
      const bool first = tag[i] < tag[j];
      const int a = first ? i : j, b = first ? j : i;
      double pj[3], pa[3], pb[3];
      quat_axis(quat[j], pj);
      for (int k = 0; k < 3; k++) {
        pa[k] = first ? pi[k] : pj[k];
        pb[k] = first ? pj[k] : pi[k];
      }
      const double r[3] = {x[a][0] - x[b][0], x[a][1] - x[b][1], x[a][2] - x[b][2]};
      if (FiberGeometry::farther_than(r, pa, hl[a], pb, hl[b], radius[a] + radius[b] + lw.normal.hcut)) continue;
      const auto cp = FiberGeometry::closest_points(r, pa, hl[a], pb, hl[b]);
      const double h = cp.dist - (radius[a] + radius[b]);
      if (!lw.normal.active(h)) continue;
      // near a joint the contact is shared with the neighbouring segment's
      const double weight = joint_weight(a, cp.s, b) * joint_weight(b, cp.t, a);
      if (weight == 0.0) continue;

      double n[3];
      if (cp.dist > 0.0) {
        for (int k = 0; k < 3; k++) n[k] = cp.d[k] / cp.dist;
      } else {
        // axes intersect (deep overlap): push apart normal to both axes
        cross(pa, pb, n);
        double nn = norm(n);
        if (nn == 0.0) {    // collinear: any direction normal to the axis
          const double e[3] = {std::fabs(pa[0]) < 0.9 ? 1.0 : 0.0, std::fabs(pa[0]) < 0.9 ? 0.0 : 1.0, 0.0};
          cross(pa, e, n);
          nn = norm(n);
        }
        for (int k = 0; k < 3; k++) n[k] /= nn;
      }
      // a share of a contact is the law with F0 and kt scaled by it
      const double fn = weight * lw.normal.force(h);
      double fa[3] = {fn * n[0], fn * n[1], fn * n[2]};    // force on a
      const double arm_a[3] = {cp.s * pa[0], cp.s * pa[1], cp.s * pa[2]};
      const double arm_b[3] = {cp.t * pb[0], cp.t * pb[1], cp.t * pb[2]};
      // half list, newton off: a pair of two owned atoms is met once and acts on
      // both; a pair with a ghost is met by each owner, for its own atom
      const bool both = j < nlocal;
      double ft_mag = 0.0, stick = 0.0, ft[3] = {0.0, 0.0, 0.0};
      if (lw.tangential.active()) {
        Entry e{tag[j], {0.0, 0.0, 0.0, 1.0}};
        if (const Entry *old = find_entry(i, tag[j]))
          e = *old;
        else
          handed_over(i, j, e);
        // the step starts from the spring the last solve ended its step with; a setup
        // re-evaluates the last step's own spring and so solves that step again
        if (link_flag && advance && e.value[7] != 0.0) {
          for (int k = 0; k < 3; k++) e.value[k] = e.value[4 + k];
          e.value[7] = 0.0;
        }
        double wa[3], wb[3], vrel[3];
        cross(omega[a], arm_a, wa);
        cross(omega[b], arm_b, wb);
        for (int k = 0; k < 3; k++) vrel[k] = v[a][k] + wa[k] - v[b][k] - wb[k];
        const ContactTangential::Coulomb tl{weight * lw.tangential.kt, lw.tangential.mu_s, lw.tangential.mu_k};
        // with links (implicit contacts) the spring holds the end-of-step force of the
        // last solve (set_spring): its slip over the step is in it, taken with the
        // step's contact geometry; adding it again here with this step's arms and
        // normal made a sticking contact at a free end flip back and forth
        tl.apply(e.value, e.value[3], n, vrel, link_flag ? 0.0 : dt, advance, fn, ft);
        for (int k = 0; k < 3; k++) fa[k] += ft[k];
        ft_mag = norm(ft);
        stick = e.value[3];
        next[i].push_back(e);
        if (both) {
          e.partner = tag[i];
          next[j].push_back(e);
        }
      }

      // the force and torque on one atom of the pair (o, partner p; sign +1 for a)
      const double sign_i = first ? 1.0 : -1.0;
      const bool slide = lw.tangential.active() && stick == 0.0 && ft_mag > 0.0;
      auto act = [&](int o, int p, double sign, const double *arm_o, const double *arm_p, double *fo) {
        for (int k = 0; k < 3; k++) fo[k] = sign * fa[k];
        double to[3];
        cross(arm_o, fo, to);
        for (int k = 0; k < 3; k++) {
          f[o][k] += fo[k];
          torque[o][k] += to[k];
        }
        ncontact[o]++;
        if (!link_flag) return;
        Link lk{p, 0, {0, 0, 0}, {0, 0, 0}, {sign * n[0], sign * n[1], sign * n[2]}, {0, 0, 0},
                {x[o][0] - x[p][0], x[o][1] - x[p][1], x[o][2] - x[p][2]}, {0, 0, 0},
                fn, fn, lw.normal.a, lw.normal.a * fn, lw.tangential.active() ? weight * lw.tangential.kt : 0.0,
                slide ? lw.tangential.mu_k : 0.0, lw.tangential.mu_s, lw.tangential.mu_k};
        for (int k = 0; k < 3; k++) {
          lk.arm_i[k] = arm_o[k];
          lk.arm_j[k] = arm_p[k];
          lk.ft[k] = sign * ft[k];
          if (slide) lk.t[k] = sign * ft[k] / ft_mag;
        }
        pending.push_back({o, lk});
      };
      double fi[3], fj[3];
      act(i, j, sign_i, first ? arm_a : arm_b, first ? arm_b : arm_a, fi);
      if (both) act(j, i, -sign_i, first ? arm_b : arm_a, first ? arm_a : arm_b, fj);
      if (record_flag && (first || both)) records.push_back({tag[a], tag[b], h, fn, ft_mag, stick});

      // a pair with a ghost is met twice (once per owner): half of it each time
      if (evflag) {
        const double e = 0.5 * weight * lw.normal.energy(h);
        if (eflag_global) eng_vdwl += both ? 2.0 * e : e;
        if (eflag_atom) {
          eatom[i] += e;
          if (both) eatom[j] += e;
        }
        if (vflag_either) {
          const double w[6] = {0.5 * rij[0] * fi[0], 0.5 * rij[1] * fi[1], 0.5 * rij[2] * fi[2],
                               0.25 * (rij[0] * fi[1] + rij[1] * fi[0]),
                               0.25 * (rij[0] * fi[2] + rij[2] * fi[0]),
                               0.25 * (rij[1] * fi[2] + rij[2] * fi[1])};
          for (int k = 0; k < 6; k++) {
            if (vflag_global) virial[k] += both ? 2.0 * w[k] : w[k];
            if (vflag_atom) {
              vatom[i][k] += w[k];
              if (both) vatom[j][k] += w[k];
            }
          }
        }
      }
    }
  }
  // the links of each owned atom contiguous, in the order they were met
  if (link_flag) {
    link_first.assign(nlocal, 0);
    for (int i = 1; i < nlocal; i++) link_first[i] = link_first[i - 1] + ncontact[i - 1];
    links.resize(pending.size());
    cursor.assign(link_first.begin(), link_first.end());
    for (const auto &pl : pending) links[cursor[pl.first]++] = pl.second;
  }
  if (history) {
    for (int i = 0; i < nlocal; i++) history->store[i].swap(next[i]);
    history->update_maxexchange();
  }
}

void PairFiberContact::set_spring(int i, const Link &lk, const double f_i[3])
{
  // the entry keeps the spring of the pair's lower-ID side, whose force is -kt xi
  const tagint partner = atom->tag[lk.j];
  const double sign = atom->tag[i] < partner ? -1.0 : 1.0;
  for (auto &e : history->store[i])
    if (e.partner == partner) {
      for (int k = 0; k < 3; k++) e.value[4 + k] = sign * f_i[k] / lk.kt;
      e.value[7] = 1.0;
      return;
    }
  error->one(FLERR, "pair fiber/contact: no history entry of atom {} for its contact with atom {}", atom->tag[i],
             partner);
}

static constexpr double JOINT_TOL = 1e-9;    // a closest point this close (relative) to a segment end is at it

double PairFiberContact::joint_weight(int u, double s, int v) const
{
  double weight = 1.0;
  for (const int side : {-1, 1})
    if (weight > 0.0) weight *= joint_share(u, s, side, v);
  return weight;
}

double PairFiberContact::joint_share(int u, double s, int side, int v) const
{
  const double *hl = atom->dvector[hl_index], *radius = atom->radius;
  const double ell = radius[u];
  // u's closest point, when not clamped at J, is the foot su itself: further
  // than ell (+ tol) from J it keeps the whole contact (rho = 1 or su > sw)
  if (hl[u] - side * s > ell + 2.0 * JOINT_TOL * (hl[u] + hl_max)) return 1.0;
  const int w = joint_neighbor(u, side);
  if (w < 0) return 1.0;
  // a neighbour beyond h_cut + ell cannot change the share of a pair within
  // h_cut (docs/model.md 5.1: the gaps of the legs differ by at most D)
  double sw;
  if (!(pair_gap(w, v, sw) < law(atom->type[w], atom->type[v]).normal.hcut + ell)) return 1.0;
  const double tol = JOINT_TOL * (hl[u] + hl[w]);
  return ContactJoint::share(foot_from_joint(u, side, v, hl[w]), foot_from_joint(w, -side, v, hl[u]), tol, ell,
                             atom->tag[u] < atom->tag[w]);
}

double PairFiberContact::foot_from_joint(int u, int side, int v, double ext) const
{
  double **x = atom->x, **quat = atom->quat;
  const double *hl = atom->dvector[hl_index];
  double pu[3], pv[3];
  quat_axis(quat[u], pu);
  quat_axis(quat[v], pv);
  // u continued through J by 2 ext: centre moved by ext towards J
  const double r[3] = {x[u][0] + side * ext * pu[0] - x[v][0], x[u][1] + side * ext * pu[1] - x[v][1],
                       x[u][2] + side * ext * pu[2] - x[v][2]};
  const auto cp = FiberGeometry::closest_points(r, pu, hl[u] + ext, pv, hl[v]);
  return hl[u] - side * (cp.s + side * ext);
}

int PairFiberContact::joint_neighbor(int u, int side) const
{
  const tagint t = atom->tag[u] + side;
  if (t < 1 || t > atom->map_tag_max) return -1;    // atom->map does not check its range
  const int m = atom->map(t);
  if (m < 0 || atom->molecule[m] != atom->molecule[u]) return -1;
  const int w = domain->closest_image(u, m);
  double **x = atom->x;
  const double *hl = atom->dvector[hl_index];
  const double d[3] = {x[w][0] - x[u][0], x[w][1] - x[u][1], x[w][2] - x[u][2]};
  if (dot(d, d) <= 4.0 * (hl[u] + hl[w]) * (hl[u] + hl[w])) return w;
  // the image at the joint is not on this rank: beyond the ghost shell, a ghost's
  // neighbour touches no owned segment (see init_style), and neither shares nor hands
  // over a contact; an owned segment's neighbour is always within the shell
  if (u >= atom->nlocal) return -1;
  error->one(FLERR, "pair_style fiber/contact: segment {} touches a fiber near its joint with segment {}, "
             "whose image at the joint is not on this rank at step {}: use 'comm_modify cutoff {:.6g}' "
             "(pair cutoff + neighbor skin + max(radius)) or larger", atom->tag[u], t, update->ntimestep,
             (cut_user > 0.0 ? cut_user : cut_auto) + neighbor->skin + b_max);
}

double PairFiberContact::pair_gap(int w, int v, double &sw) const
{
  const tagint *tag = atom->tag;
  if (tag[w] == tag[v] || self_excluded(w, v)) return INFINITY;
  // bonded within the fiber (1-2, 1-3, 1-4 along the chain) with special weight 0
  const tagint apart = tag[w] > tag[v] ? tag[w] - tag[v] : tag[v] - tag[w];
  if (atom->molecule[w] == atom->molecule[v] && apart <= 3 && force->special_lj[apart] == 0.0) return INFINITY;
  double **x = atom->x, **quat = atom->quat;
  const double *hl = atom->dvector[hl_index], *radius = atom->radius;
  const bool first = tag[w] < tag[v];
  const int a = first ? w : v, b = first ? v : w;
  double pa[3], pb[3];
  quat_axis(quat[a], pa);
  quat_axis(quat[b], pb);
  const double r[3] = {x[a][0] - x[b][0], x[a][1] - x[b][1], x[a][2] - x[b][2]};
  const auto cp = FiberGeometry::closest_points(r, pa, hl[a], pb, hl[b]);
  sw = first ? cp.s : cp.t;
  return cp.dist - radius[a] - radius[b];
}

// the last step's history of the pair (x, partner), from x's store: local, or
// the ghost copy on several ranks (in serial a ghost is an image of a local atom)
const PairFiberContact::Entry *PairFiberContact::find_entry(int x, tagint partner) const
{
  if (x >= atom->nlocal) {
    const int m = atom->map(atom->tag[x]);
    if (m >= 0 && m < atom->nlocal)
      x = m;
    else if (comm->nprocs == 1)
      return nullptr;
  }
  for (const auto &e : history->store[x])
    if (e.partner == partner) return &e;
  return nullptr;
}

/* The pair (i, j) has no history.  If one of its segments u has a neighbour w
   whose closest point to the partner v is at their joint, the contact was w's
   at the last step and has moved across the joint: it keeps w's spring and
   state (the same axis point, continuous).  The lower ID's joints first, so
   that both owners of the pair choose alike. */
bool PairFiberContact::handed_over(int i, int j, Entry &e) const
{
  const tagint *tag = atom->tag;
  const double *hl = atom->dvector[hl_index];
  const int lower = tag[i] < tag[j] ? i : j, higher = lower == i ? j : i;
  for (const int u : {lower, higher}) {
    const int v = u == i ? j : i;
    for (const int side : {-1, 1}) {
      const int w = joint_neighbor(u, side);
      double sw;
      if (w < 0 || !law(atom->type[w], atom->type[v]).normal.active(pair_gap(w, v, sw)) ||
          -side * sw < hl[w] * (1.0 - JOINT_TOL))
        continue;
      const Entry *old = find_entry(w, tag[v]);
      if (!old) old = find_entry(v, tag[w]);
      if (!old) continue;
      // the spring is stored lower ID first
      const double flip = (tag[w] < tag[v]) == (tag[u] < tag[v]) ? 1.0 : -1.0;
      for (int k = 0; k < 3; k++) e.value[k] = flip * old->value[k], e.value[4 + k] = flip * old->value[4 + k];
      e.value[3] = old->value[3];
      e.value[7] = old->value[7];
      return true;
    }
  }
  return false;
}

void PairFiberContact::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (!setflag[i][j]) continue;
      const Law &l = law(i, j);
      const double c[NLAW] = {l.normal.F0, l.normal.a, l.normal.hcut, l.tangential.mu_s,
                              l.tangential.mu_k, l.tangential.kt};
      fwrite(c, sizeof(double), NLAW, fp);
    }
}

void PairFiberContact::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (comm->me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (!setflag[i][j]) continue;
      double c[NLAW];
      if (comm->me == 0) utils::sfread(FLERR, c, sizeof(double), NLAW, fp, nullptr, error);
      MPI_Bcast(c, NLAW, MPI_DOUBLE, 0, world);
      law(i, j) = Law{{c[0], c[1], c[2]}, {c[5], c[3], c[4]}};
    }
}

void PairFiberContact::write_restart_settings(FILE *fp) { fwrite(&cut_user, sizeof(double), 1, fp); }

void PairFiberContact::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) utils::sfread(FLERR, &cut_user, sizeof(double), 1, fp, nullptr, error);
  MPI_Bcast(&cut_user, 1, MPI_DOUBLE, 0, world);
}

double PairFiberContact::memory_usage()
{
  return Pair::memory_usage() + laws.size() * sizeof(Law) + records.capacity() * sizeof(Record) +
      ncontact.capacity() * sizeof(int) + links.capacity() * sizeof(Link) + link_first.capacity() * sizeof(int);
}

/* self-contact exclusions (docs/model.md section 5.1).  Every rank
   gathers the fibers' segments (ID, molecule, half-length, radius, type) and
   joint types, rebuilds each fiber's rest shape from the rest rotations of
   bond_style fiber and keeps the atom-ID pairs that fiber_selfcontact.h
   excludes.  Once per init: the rest shapes do not change during a run. */
bool PairFiberContact::self_excluded(int i, int j) const
{
  return atom->molecule[i] == atom->molecule[j] &&
      self_pairs.count({std::min(atom->tag[i], atom->tag[j]), std::max(atom->tag[i], atom->tag[j])});
}

void PairFiberContact::build_self_exclusions()
{
  self_pairs.clear();
  const auto *bond = dynamic_cast<BondFiber *>(force->bond_match("fiber"));
  if (!bond || !atom->molecule_flag) return;
  const double *hl = atom->dvector[hl_index];
  // per local atom: ID, molecule, hl, radius, type; per joint stored here: lower ID, bond type
  std::vector<double> seg, joint;
  for (int i = 0; i < atom->nlocal; i++) {
    const tagint t = atom->tag[i];
    seg.insert(seg.end(), {(double) t, (double) atom->molecule[i], hl[i], atom->radius[i], (double) atom->type[i]});
    for (int m = 0; m < atom->num_bond[i]; m++) {
      const tagint o = atom->bond_atom[i][m];
      if (o == t + 1 || o == t - 1) joint.insert(joint.end(), {(double) std::min(o, t), (double) atom->bond_type[i][m]});
    }
  }
  auto gather = [&](const std::vector<double> &mine) {
    int n = static_cast<int>(mine.size());
    std::vector<int> counts(comm->nprocs), displs(comm->nprocs, 0);
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
    for (int r = 1; r < comm->nprocs; r++) displs[r] = displs[r - 1] + counts[r - 1];
    std::vector<double> all(displs.back() + counts.back());
    MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, world);
    return all;
  };
  const std::vector<double> segs = gather(seg), joints = gather(joint);
  const size_t nseg = segs.size() / 5;
  std::vector<size_t> order(nseg);
  for (size_t k = 0; k < nseg; k++) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return segs[5 * a] < segs[5 * b]; });
  std::vector<std::pair<tagint, int>> jt;
  for (size_t k = 0; k < joints.size() / 2; k++) jt.emplace_back((tagint) joints[2 * k], (int) joints[2 * k + 1]);
  std::sort(jt.begin(), jt.end());
  auto joint_type = [&](tagint lower) {
    const auto it = std::lower_bound(jt.begin(), jt.end(), std::make_pair(lower, 0));
    return it != jt.end() && it->first == lower ? it->second : 0;
  };
  const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::vector<double> h, b, r0, x, p;
  std::vector<int> types;
  bigint beyond_adjacent = 0;
  // fibers: runs of consecutive IDs of one molecule (fix fiber/stokes checks the chains)
  for (size_t s = 0; s < nseg;) {
    size_t e = s + 1;
    while (e < nseg && segs[5 * order[e]] == segs[5 * order[e - 1]] + 1 &&
           segs[5 * order[e] + 1] == segs[5 * order[s] + 1])
      e++;
    const int n = static_cast<int>(e - s);
    const tagint first = (tagint) segs[5 * order[s]];
    h.resize(n), b.resize(n), types.resize(n), r0.assign(9 * (n > 1 ? n - 1 : 0), 0.0), x.resize(3 * n),
        p.resize(3 * n);
    for (int k = 0; k < n; k++) {
      const double *v = &segs[5 * order[s + k]];
      h[k] = v[2], b[k] = v[3], types[k] = (int) v[4];
      if (k + 1 < n) {
        const int t = joint_type(first + k);
        const double *r = (t > 0 && bond->has_type(t)) ? bond->rest_rotation(t) : identity;
        std::copy(r, r + 9, &r0[9 * k]);
      }
    }
    FiberSelfContact::excluded_pairs(
        n, h.data(), b.data(), r0.data(), [&](int i, int j) { return law(types[i], types[j]).normal.hcut; },
        [&](int i, int j) {
          self_pairs.insert({first + i, first + j});
          if (j > i + 1) beyond_adjacent++;
        },
        x.data(), p.data());
    s = e;
  }
  if (comm->me == 0)
    utils::logmesg(lmp, "pair_style fiber/contact: {} pairs of segments of one fiber are within h_cut + "
                   "radius at rest and never interact, {} of them not adjacent\n",
                   self_pairs.size(), beyond_adjacent);
}
