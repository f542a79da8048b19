/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

#include "fix_fiber_stokes.h"

#include "atom.h"
#include "bond_fiber.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_fiber_grip.h"
#include "fix_fiber_wall.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "pair_fiber_contact.h"
#include "update.h"
#include "utils.h"

#include "fiber_checks.h"
#include "fiber_math.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstring>
#include <iterator>

using namespace LAMMPS_NS;
using namespace FixConst;
using namespace FiberMath;

enum { COMM_JTYPE, COMM_VEC };
// per slot of the gather: tag, x, quat, f, torque, hl, radius, frozen, joint type
static constexpr int NSEG = 18;    // then one code per implicit wall (FixFiberWall::segment_code), an implicit grip's pin
// passes of Newton and stick/slip updates in one implicit contact step (keyword passes)
static constexpr int MAXPASS = 20;
// each pass (a Newton step) solves its linear system to this fraction of its starting
// residual: on floc_helix at 10x its explicit step, 0.3 takes the fewest Krylov
// iterations a step (19, against 27 at 0.1 and 49 at 0.01)
static constexpr double NEWTON_REDUCTION = 0.3;
// from this pass on, in a pass whose nonlinear residual rose over the pass before, no
// link starts sliding and a sliding link whose normal force or direction has not settled
// sticks (a last resort before the fallback: a jammed link holds for the whole step, an
// error of the order of its slip). A jam at pass 3 whatever the residual held 6-8 links
// a step stuck beyond mu_s F_N on floc_helix at 10x and cut the order of convergence in
// dt to about 0.5; at pass 10 whatever the residual, it broke passes that were about to
// converge (directions still turning by more than 1e-6 of the largest contact force
// where the residual was already within the tolerance): 4 fallbacks in 300 steps at
// strain 10, 1 with the residual condition
static constexpr int JAMPASS = 10;
// a link has settled when its forces move by less than this fraction of the
// largest contact force
static constexpr double NEWTON_TOL = 1e-6;
// virial components 3..5 (xy xz yz) from vector components VA, VB
static constexpr int VA[3] = {0, 0, 1}, VB[3] = {1, 2, 2};

FixFiberStokes::FixFiberStokes(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), eta(0.0), a_over_l(1.0), implicit(1), order(2), gravity_flag(0), drho(0.0),
    frozen_bit(0), hl_index(-1), nmax(0), move(nullptr), jtype(nullptr),
    comm_mode(COMM_VEC), gather(world), ghost_copies(world), nwork(0), contact_implicit(0), cg_maxiter(500),
    cg_maxpass(MAXPASS), cg_iterations(0), cg_tol(1e-6), kry{}, commvec(nullptr)
{
  if (narg < 4)
    error->all(FLERR, "fix fiber/stokes: expected 'fix ID group fiber/stokes eta0 [keyword value ...]'");
  eta = utils::numeric(FLERR, arg[3], false, lmp);
  if (!(eta > 0.0)) error->all(FLERR, "fix fiber/stokes: viscosity eta0 must be > 0, got {}", eta);
  uniform_flow[0] = uniform_flow[1] = uniform_flow[2] = 0.0;
  gravity[0] = gravity[1] = gravity[2] = 0.0;

  int iarg = 4;
  auto need = [&](int n, const char *kw) {
    if (iarg + n >= narg)
      error->all(FLERR, "fix fiber/stokes: keyword '{}' needs {} value(s)", kw, n);
  };
  while (iarg < narg) {
    const std::string kw = arg[iarg];
    if (kw == "implicit") {
      need(1, "implicit");
      implicit = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (kw == "flow") {
      need(3, "flow");
      for (int k = 0; k < 3; k++) uniform_flow[k] = utils::numeric(FLERR, arg[iarg + 1 + k], false, lmp);
      iarg += 4;
    } else if (kw == "gravity") {
      need(4, "gravity");
      for (int k = 0; k < 3; k++) gravity[k] = utils::numeric(FLERR, arg[iarg + 1 + k], false, lmp);
      drho = utils::numeric(FLERR, arg[iarg + 4], false, lmp);
      gravity_flag = 1;
      iarg += 5;
    } else if (kw == "frozen") {
      need(1, "frozen");
      const int ig = group->find(arg[iarg + 1]);
      if (ig < 0) error->all(FLERR, "fix fiber/stokes: frozen group '{}' does not exist", arg[iarg + 1]);
      frozen_bit = group->bitmask[ig];
      iarg += 2;
    } else if (kw == "order") {
      need(1, "order");
      order = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      if (order != 1 && order != 2)
        error->all(FLERR, "fix fiber/stokes: order must be 1 or 2, got {}", order);
      iarg += 2;
    } else if (kw == "semiaxis") {
      need(1, "semiaxis");
      a_over_l = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(a_over_l > 0.0))
        error->all(FLERR, "fix fiber/stokes: semiaxis (a/l) must be > 0, got {}", a_over_l);
      iarg += 2;
    } else if (kw == "drag") {    // hydrodynamic model (docs/model.md section 3)
      need(1, "drag");
      const std::string m = arg[iarg + 1];
      if (m != "fiber" && m != "segment")
        error->all(FLERR, "fix fiber/stokes: drag must be 'fiber' or 'segment', got '{}'", m);
      drag_model = m == "fiber" ? FiberDrag::FIBER : FiberDrag::SEGMENT;
      iarg += 2;
    } else if (kw == "contacts") {
      // contacts explicit | implicit [tol TOL] [maxiter N] [passes N]
      need(1, "contacts");
      const std::string mode = arg[iarg + 1];
      if (mode != "explicit" && mode != "implicit")
        error->all(FLERR, "fix fiber/stokes: contacts must be 'explicit' or 'implicit', got '{}'", mode);
      contact_implicit = mode == "implicit";
      iarg += 2;
      for (std::string k; iarg + 1 < narg && ((k = arg[iarg]) == "tol" || k == "maxiter" || k == "passes");
           iarg += 2) {
        if (k == "tol") cg_tol = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        else if (k == "maxiter") cg_maxiter = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
        else cg_maxpass = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      }
      // f_ID: Krylov iterations of the last step (all passes); maxiter is per pass
      scalar_flag = vector_flag = contact_implicit;
      extscalar = extvector = 0;
      size_vector = NSTAT;
      if (!(cg_tol > 0.0 && cg_tol < 1.0) || cg_maxiter < 1 || cg_maxpass < 1)
        error->all(FLERR, "fix fiber/stokes: contacts implicit needs 0 < tol < 1, maxiter >= 1 and passes >= 1 "
                   "(got {} {} {})", cg_tol, cg_maxiter, cg_maxpass);
    } else
      error->all(FLERR, "fix fiber/stokes: unknown keyword '{}' (known: implicit order flow gravity frozen "
                 "semiaxis drag contacts)", kw);
  }

  time_integrate = 1;
  comm_forward = 6;
  comm_reverse = 1;
  for (int k = 0; k < 6; k++) stress_local[k] = 0.0;
}

FixFiberStokes::~FixFiberStokes()
{
  memory->destroy(move);
  memory->destroy(jtype);
  for (double **a : kry) memory->destroy(a);
}

int FixFiberStokes::setmask() { return INITIAL_INTEGRATE | POST_INTEGRATE | FINAL_INTEGRATE | END_OF_STEP; }

void FixFiberStokes::init()
{
  if (!atom->quat_flag || !atom->torque_flag || !atom->molecule_flag || !atom->radius_flag ||
      !atom->omega_flag)
    error->all(FLERR, "fix fiber/stokes requires atom_style bpm/sphere");
  int flag, cols;
  hl_index = atom->find_custom("hl", flag, cols);
  if (hl_index < 0 || flag != 1 || cols != 0)
    error->all(FLERR, "fix fiber/stokes needs per-atom segment half-lengths: define "
               "'fix Segments all property/atom d_hl d_qw d_qx d_qy d_qz ghost yes' before read_data "
               "and read them with 'read_data FILE fix Segments NULL Segments'");
  const char *qn[4] = {"qw", "qx", "qy", "qz"};
  for (int k = 0; k < 4; k++) {
    qprop[k] = atom->find_custom(qn[k], flag, cols);
    if (qprop[k] < 0 || flag != 1 || cols != 0)
      error->all(FLERR, "fix fiber/stokes needs the segment orientations d_qw d_qx d_qy d_qz next to "
                 "d_hl (d_{} is missing): define 'fix Segments all property/atom d_hl d_qw d_qx d_qy "
                 "d_qz ghost yes' and give 'id hl qw qx qy qz' per atom in the Segments section", qn[k]);
  }
  if (!comm->ghost_velocity)
    error->all(FLERR, "fix fiber/stokes needs ghost orientations: add 'comm_modify vel yes'");
  fiber_bond = dynamic_cast<BondFiber *>(force->bond_match("fiber"));
  contact_pair = dynamic_cast<PairFiberContact *>(force->pair_match("fiber/contact", 1));
  if (!fiber_bond)
    error->all(FLERR, "fix fiber/stokes requires bond_style fiber (alone or as a bond_style hybrid "
               "sub-style) for the joints of the fibers");
  if (domain->deform_flag && !domain->deform_vremap)
    error->all(FLERR, "fix fiber/stokes: fix deform must use 'remap v' (remap x would move segments "
               "with the flow twice)");
  if (force->newton_bond == 0)
    error->all(FLERR, "fix fiber/stokes requires 'newton on' for bonds");
  if (contact_implicit) link_contacts();
  // the ghost cutoff is set here, before comm->init() uses it
  build_fiber_table();
  check_ghost_cutoff();
  // fix deform sets the box of step n in its end_of_step, after the step has
  // moved the atoms to step n: without post_integrate below, the in-run
  // solve, contacts and periodic images would see the box of step n-1 and a
  // run's setup that of step n, so where a run is split would change the
  // trajectory.  Only 'fix deform' itself: its end_of_step depends on the
  // step number alone, so calling it twice in a step sets the same box.
  deform_fixes.clear();
  for (auto *ifix : modify->get_fix_list())
    if (std::strcmp(ifix->style, "deform") == 0) deform_fixes.push_back(ifix);
  flow_sources.clear();
  for (auto *ifix : modify->get_fix_list()) {
    int dim = 0;
    const auto *u = static_cast<const double *>(ifix->extract("fiber_flow", dim));
    if (u && dim == 1) flow_sources.push_back(u);
  }
  // implicit walls (fix fiber/wall)
  stiff_walls.clear();
  for (auto *ifix : modify->get_fix_list()) {
    auto *wall = dynamic_cast<FixFiberWall *>(ifix);
    if (wall && wall->implicit_contacts()) stiff_walls.push_back(wall);
  }
  // an implicit grip (fix fiber/grip): one, a segment has one pin at most
  pin_grip = nullptr;
  for (auto *ifix : modify->get_fix_list()) {
    auto *grip = dynamic_cast<FixFiberGrip *>(ifix);
    if (!grip || !grip->implicit_pins()) continue;
    if (pin_grip)
      error->all(FLERR, "fix fiber/stokes: fix fiber/grip {} and {} both have 'implicit yes'; one implicit grip "
                 "at most", pin_grip->id, grip->id);
    pin_grip = grip;
  }
  // read_data leaves atom->quat at identity: take the orientations of the
  // Segments section here, before setup computes forces with them; after a
  // restart both agree and nothing changes
  for (int i = 0; i < atom->nlocal; i++) {
    double *q = atom->quat[i];
    const double qd[4] = {atom->dvector[qprop[0]][i], atom->dvector[qprop[1]][i],
                          atom->dvector[qprop[2]][i], atom->dvector[qprop[3]][i]};
    if (!FiberChecks::unit_quaternion(qd))
      error->one(FLERR, "fix fiber/stokes: atom {} (fiber {}) has the orientation ({} {} {} {}) in "
                 "the Segments section, not a unit quaternion (to {}); give every atom a row "
                 "'id hl qw qx qy qz' with qw^2+qx^2+qy^2+qz^2 = 1", atom->tag[i], atom->molecule[i],
                 qd[0], qd[1], qd[2], qd[3], FiberChecks::QUAT_TOLERANCE);
    if (q[0] == 1.0 && q[1] == 0.0 && q[2] == 0.0 && q[3] == 0.0) {
      for (int k = 0; k < 4; k++) q[k] = qd[k];
      quat_normalize(q);
    }
  }
}

// molecule ID -> (first atom ID, count), identical on every rank
void FixFiberStokes::build_fiber_table()
{
  // IDs index the tables: check them all before any is used
  tagint maxmol = 0, badatom = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    maxmol = std::max(maxmol, atom->molecule[i]);
    if (atom->molecule[i] <= 0) badatom = std::max(badatom, atom->tag[i]);
  }
  tagint allmax, anybad;
  MPI_Allreduce(&maxmol, &allmax, 1, MPI_LMP_TAGINT, MPI_MAX, world);
  MPI_Allreduce(&badatom, &anybad, 1, MPI_LMP_TAGINT, MPI_MAX, world);
  if (anybad)
    error->all(FLERR, "fix fiber/stokes: atom {} has molecule ID <= 0; every segment needs the "
               "molecule (fiber) ID > 0 of its fiber in the data file's Atoms section", anybad);
  const size_t n = allmax + 1;
  std::vector<tagint> first(n, MAXTAGINT), last(n, 0);
  std::vector<int> count(n, 0);
  for (int i = 0; i < atom->nlocal; i++) {
    const tagint m = atom->molecule[i];
    first[m] = std::min(first[m], atom->tag[i]);
    last[m] = std::max(last[m], atom->tag[i]);
    count[m]++;
  }
  mol_first.resize(n);
  mol_count.resize(n);
  std::vector<tagint> alllast(n);
  MPI_Allreduce(first.data(), mol_first.data(), n, MPI_LMP_TAGINT, MPI_MIN, world);
  MPI_Allreduce(last.data(), alllast.data(), n, MPI_LMP_TAGINT, MPI_MAX, world);
  MPI_Allreduce(count.data(), mol_count.data(), n, MPI_INT, MPI_SUM, world);
  for (size_t m = 1; m < n; m++) {
    if (mol_count[m] == 0) continue;
    if (alllast[m] - mol_first[m] + 1 != mol_count[m])
      error->all(FLERR, "fix fiber/stokes: the segments of fiber {} must have consecutive atom IDs "
                 "in chain order", m);
  }
}

void FixFiberStokes::check_ghost_cutoff()
{
  double *hl = atom->dvector[hl_index];
  const size_t n = mol_count.size();
  std::vector<double> len(n, 0.0), alllen(n);
  for (int i = 0; i < atom->nlocal; i++) len[atom->molecule[i]] += 2.0 * hl[i];
  MPI_Allreduce(len.data(), alllen.data(), n, MPI_DOUBLE, MPI_SUM, world);
  mol_length = alllen;    // the fiber length of 'drag fiber'
  // the spheroid of the model must be prolate: the segment's, or the fiber's
  int bad = 0, anybad;
  for (int i = 0; i < atom->nlocal; i++) {
    const double a = a_over_l * (drag_model == FiberDrag::FIBER ? 0.5 * alllen[atom->molecule[i]] : hl[i]);
    if (!(hl[i] > 0.0) || !(atom->radius[i] > 0.0) || !(a > atom->radius[i])) bad = 1;
  }
  MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, world);
  if (anybad)
    error->all(FLERR, "fix fiber/stokes: segments need radius b > 0 and hydrodynamic semi-axis "
               "a > b (prolate): a = semiaxis*hl with 'drag segment', semiaxis*L/2 of the fiber with "
               "'drag fiber'; check the data file's diameters and half-lengths");
  // the fibers are gathered on their solving ranks (plan_gather), so ghosts are needed only
  // for the joints' partners: bonded centres at most 2 hl_max (and a joint's round-off)
  // apart, after each moved by up to a skin
  double hlmax = 0.0, allhl;
  for (int i = 0; i < atom->nlocal; i++) hlmax = std::max(hlmax, hl[i]);
  MPI_Allreduce(&hlmax, &allhl, 1, MPI_DOUBLE, MPI_MAX, world);
  const double need = 2.1 * allhl + 2.0 * neighbor->skin;
  if (comm->cutghostuser < need && comm->get_comm_cutoff() < need) {
    if (update->setupflag)
      error->all(FLERR, "fix fiber/stokes: segments of half-length up to {} need a ghost cutoff of {} for "
                 "the partners of their joints, more than {}; use 'comm_modify cutoff {}' or larger",
                 allhl, need, comm->get_comm_cutoff(), need);
    comm->cutghostuser = need;
    if (comm->me == 0) utils::logmesg(lmp, "fix fiber/stokes: ghost cutoff {:.6g} (the joints' partners)\n", need);
  }
}

void FixFiberStokes::grow_move()
{
  if (atom->nmax > nmax) {
    nmax = atom->nmax;
    memory->grow(move, nmax, 12, "fiber/stokes:move");
    memory->grow(jtype, nmax, "fiber/stokes:jtype");
    if (contact_implicit)
      for (double **&a : kry) memory->grow(a, nmax, 6, "fiber/stokes:krylov");
  }
}

// type of the joint to the next segment, for local atoms and their ghosts
void FixFiberStokes::update_joint_types()
{
  grow_move();
  const int nall = atom->nlocal + atom->nghost;
  for (int i = 0; i < nall; i++) jtype[i] = 0.0;
  for (int i = 0; i < atom->nlocal; i++)
    for (int m = 0; m < atom->num_bond[i]; m++) {
      const tagint t = atom->bond_atom[i][m];
      const int type = atom->bond_type[i][m];
      if (!fiber_bond->has_type(type)) continue;    // another hybrid sub-style: an external force
      if (t == atom->tag[i] + 1) jtype[i] = type;
      else if (t == atom->tag[i] - 1) {
        const int j = atom->map(t);
        if (j < 0)
          error->one(FLERR, "fix fiber/stokes: bonded atom {} of atom {} is missing on this rank; "
                     "increase 'comm_modify cutoff'", t, atom->tag[i]);
        jtype[j] = type;
      } else
        error->one(FLERR, "fix fiber/stokes: bond {}-{} does not join consecutive segments; "
                   "fibers must be chains with consecutive atom IDs", atom->tag[i], t);
    }
  comm_mode = COMM_JTYPE;
  comm->reverse_comm(this, 1);
}

void FixFiberStokes::setup(int)
{
  // setup solves with the forces of the fixes set up before this one
  bool after = false;
  for (auto *ifix : modify->get_fix_list()) {
    if (ifix == this) after = true;
    else if (after && (ifix->setmask() & POST_FORCE))
      error->all(FLERR, "fix fiber/stokes must be defined after fix {} ({}), which adds forces",
                 ifix->id, ifix->style);
  }
  setup_begin = update->beginstep;
  setup_end = update->endstep;
  build_fiber_table();
  check_ghost_cutoff();
  check_ghost_properties();
  check_whole_fibers();
  if (first_setup) check_joints_closed();
  check_contacts_at_start();
  first_setup = 0;
  // fix deform sets its rate when a run with steps is set up, so 'run 0'
  // followed by 'run N pre no' keeps a zero rate
  const double *hr = domain->h_rate;
  if (domain->deform_flag && update->endstep > update->beginstep && comm->me == 0 &&
      hr[0] == 0.0 && hr[1] == 0.0 && hr[2] == 0.0 && hr[3] == 0.0 && hr[4] == 0.0 && hr[5] == 0.0)
    error->warning(FLERR, "fix fiber/stokes: fix deform imposes no flow in this run; after 'run 0' "
                   "start the next run with 'pre yes'");
  final_integrate();
  check_motion();
  check_partner_images();
}

/* The box of the current step before the step's pbc, reneighboring, ghost
   communication and forces (fix deform would set it only in end_of_step):
   the step then sees positions and box of the same step, as a run's setup
   does.  A box flip that fix deform scheduled for this step (next_reneighbor)
   stays scheduled; its flipped tilts are then those of this step. */
void FixFiberStokes::post_integrate()
{
  for (auto *ifix : deform_fixes) {
    if (update->ntimestep % ifix->nevery) continue;
    const bigint scheduled = ifix->next_reneighbor;
    ifix->end_of_step();
    if (scheduled == update->ntimestep) ifix->next_reneighbor = scheduled;
  }
}

/* The first step of a run without setup ('run N pre no'): init() and setup()
   did not run.  This fix needs neither (the moves of this step are those the
   last step solved, as in one run), but fix deform would keep the start,
   stop and rate of the previous run, so that its box jumped back to that
   run's start: it is set up for this run, as 'pre yes' would.  After a run
   without steps the moves were solved without the rate fix deform sets only
   for a run with steps: refused. */
void FixFiberStokes::start_without_setup()
{
  if (!deform_fixes.empty()) {
    if (setup_end == setup_begin)
      error->all(FLERR, "fix fiber/stokes: 'run N pre no' after 'run 0' with fix deform {}: the setup of "
                 "'run 0' solved the first step without the flow, which fix deform sets only for a run "
                 "with steps; start this run with 'pre yes'", deform_fixes.front()->id);
    for (auto *ifix : deform_fixes) ifix->init();
  }
  setup_begin = update->beginstep;
  setup_end = update->endstep;
}

void FixFiberStokes::end_of_step()
{
  check_motion();
  check_partner_images();
}

// contacts with two images of one partner, possible when the pair cutoff is
// over half the box: the history of such a pair would be mixed up.  The pair
// refuses such a box at init and each reneighboring; this catches a box that
// fix deform shrinks or tilts that far between two reneighborings
void FixFiberStokes::check_partner_images()
{
  auto *pair = contact_pair;
  if (!pair || !pair->images_in_reach()) return;
  tagint other = 0;
  const tagint seg = pair->contact_with_two_images(other);
  if (seg)
    error->one(FLERR, "pair_style fiber/contact: segment {} (fiber {}) touches two periodic images of "
               "segment {} at step {}: the box is too small for the contact cutoff; enlarge the box to "
               "at least twice the cutoff in every periodic direction", seg,
               atom->molecule[atom->map(seg)], other, update->ntimestep);
}

// fix property/atom without 'ghost yes' leaves the ghosts' d_hl and d_q* at
// zero, which the solve would only report as a blow-up
void FixFiberStokes::check_ghost_properties()
{
  bool ghost = false;
  const auto &fixes = modify->get_fix_list();
  for (int k = 0; k < atom->nextra_border; k++)
    ghost = ghost || fixes[atom->extra_border[k]]->style == std::string("property/atom");
  const double *hl = atom->dvector[hl_index];
  tagint bad = 0;
  for (int i = atom->nlocal; i < atom->nlocal + atom->nghost; i++)
    if (!(hl[i] > 0.0)) bad = std::max(bad, atom->tag[i]);
  tagint anybad;
  MPI_Allreduce(&bad, &anybad, 1, MPI_LMP_TAGINT, MPI_MAX, world);
  if (!ghost || anybad)
    error->all(FLERR, "fix fiber/stokes needs d_hl and d_q* on ghost atoms too{}: add 'ghost yes' to the "
               "fix property/atom that defines them",
               anybad ? fmt::format(" (the ghost copy of atom {} has d_hl = 0)", anybad) : std::string());
}

// a fiber partly outside the group would be solved with frozen segments and
// its joints would open: the group must hold whole fibers
void FixFiberStokes::check_whole_fibers()
{
  const size_t n = mol_count.size();
  std::vector<int> in(n, 0), allin(n);
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit) in[atom->molecule[i]]++;
  MPI_Allreduce(in.data(), allin.data(), n, MPI_INT, MPI_SUM, world);
  for (size_t m = 1; m < n; m++)
    if (allin[m] != 0 && allin[m] != mol_count[m])
      error->all(FLERR, "fix fiber/stokes: group {} holds {} of the {} segments of fiber {}; the fix "
                 "moves whole fibers: use a group of whole molecules (group ID molecule ...) and the "
                 "'frozen' keyword to hold segments in place", group->names[igroup], allin[m],
                 mol_count[m], m);
}

// the first step would close open joints by moving segments: refuse joints
// of the data file (or restart) open beyond its round-off; with its
// orientations d_q*, since atom->quat may have been set since
void FixFiberStokes::check_joints_closed()
{
  double **x = atom->x, **dv = atom->dvector;
  const double *hl = atom->dvector[hl_index], *radius = atom->radius;
  // each joint on the rank owning its first segment, with the ghost of the next
  for (int i = 0; i < atom->nlocal; i++) {
    const tagint m = atom->molecule[i], t = atom->tag[i];
    if (!(atom->mask[i] & groupbit) || t - mol_first[m] + 1 >= mol_count[m]) continue;
    const int j = atom->map(t + 1);
    if (j < 0)
      error->one(FLERR, "fix fiber/stokes: segment {} of fiber {}, next to atom {} in the chain, is missing on "
                 "this rank; increase 'comm_modify cutoff'", t + 1, m, t);
    double r[3];
    unwrap_next(x[i], x[i], x[j], r);
    const double qa[4] = {dv[qprop[0]][i], dv[qprop[1]][i], dv[qprop[2]][i], dv[qprop[3]][i]};
    const double qb[4] = {dv[qprop[0]][j], dv[qprop[1]][j], dv[qprop[2]][j], dv[qprop[3]][j]};
    const double gap = FiberChecks::joint_gap(x[i], qa, hl[i], r, qb, hl[j]);
    if (!FiberChecks::joint_closed(gap, radius[i], radius[j]))
      error->one(FLERR, "fix fiber/stokes: joint {}-{} of fiber {} is open by {:.3g} (more than {} of "
                 "the smaller radius {:.3g}) at step {}: the head x + hl p of each segment must be "
                 "the tail x - hl p of the next; correct the positions or orientations in the data "
                 "file", t, t + 1, m, gap, FiberChecks::JOINT_TOLERANCE, std::min(radius[i], radius[j]),
                 update->ntimestep);
  }
}

// fibers crossing at the start, and a friction spring too stiff for the step
void FixFiberStokes::check_contacts_at_start()
{
  auto *pair = contact_pair;
  if (!pair) return;
  if (first_setup) {
    tagint ti, tj;
    const double depth = pair->deepest_overlap(ti, tj);
    if (depth > 1.0)
      error->one(FLERR, "fix fiber/stokes: segments {} (fiber {}) and {} (fiber {}) overlap by {:.3g} "
                 "radii at step {}: the fibers cross at the start and the contact force would blow "
                 "them apart; remove the overlap from the data file", ti,
                 atom->molecule[atom->map(ti)], tj, atom->molecule[atom->map(tj)], depth,
                 update->ntimestep);
  }
  const double kt = pair->max_friction_kt();
  // implicit contacts resolve the spring at any step
  if (kt == 0.0 || contact_implicit) return;
  // the most mobile segment: smallest translational drag
  const double *hl = atom->dvector[hl_index];
  double zeta = INFINITY, allzeta;
  for (int i = 0; i < atom->nlocal; i++) {
    // with drag fiber the middle segment has the least drag across its axis
    const double L = mol_length[atom->molecule[i]];
    const auto d = FiberDrag::segment(drag_model, eta, a_over_l, hl[i], atom->radius[i], L, 0.5 * L - hl[i]);
    zeta = std::min(zeta, std::min(d.zt_par, d.zt_perp));
  }
  MPI_Allreduce(&zeta, &allzeta, 1, MPI_DOUBLE, MPI_MIN, world);
  const double step = update->dt * kt / allzeta;
  const int verdict = FiberChecks::spring_step_verdict(update->dt, kt, allzeta);
  if (verdict == FiberChecks::SPRING_REFUSE)
    error->all(FLERR, "fix fiber/stokes: the friction spring of pair_style fiber/contact relaxes by "
               "dt*kt/zeta = {:.3g} per step (over {}): sticking contacts cannot be resolved; reduce the "
               "time step below {:.3g} or kt below {:.3g}", step, FiberChecks::SPRING_STEP_REFUSE,
               FiberChecks::SPRING_STEP_WARN * allzeta / kt, FiberChecks::SPRING_STEP_WARN * allzeta / update->dt);
  if (verdict == FiberChecks::SPRING_WARN && first_setup && comm->me == 0)
    error->warning(FLERR, "fix fiber/stokes: the friction spring of pair_style fiber/contact relaxes by "
                   "dt*kt/zeta = {:.3g} per step (over {}): sticking contacts overshoot and stick-slip "
                   "depends on the step; a time step below {:.3g} resolves it", step,
                   FiberChecks::SPRING_STEP_WARN, FiberChecks::SPRING_STEP_WARN * allzeta / kt);
}

// the velocities just solved, before they move anything: a segment that
// would move past its half-length relative to the flow has blown up (left
// alone, LAMMPS would lose it without a word on fiber or cause)
void FixFiberStokes::check_motion()
{
  const double *hl = atom->dvector[hl_index];
  const double dt = update->dt;
  for (int i = 0; i < atom->nlocal; i++) {
    // frozen segments stay put in any flow
    if (!(atom->mask[i] & groupbit) || (atom->mask[i] & frozen_bit)) continue;
    const double *vrel = &move[i][6];    // velocity relative to the flow
    if (!FiberChecks::runaway(vrel, dt, hl[i])) continue;
    const double vol = 2.0 * MathConst::MY_PI * atom->radius[i] * atom->radius[i] * hl[i];
    const double fg = gravity_flag ? std::fabs(drho) * vol * norm(gravity) : 0.0;
    const double ft = norm(atom->f[i]);
    const char *cause = fg > ft ? "gravity of fix fiber/stokes is too strong for the time step"
        : (force->pair ? "a contact or pair force is extreme (overlapping fibers, or too stiff a "
                         "contact law for the time step)"
                       : "an external force is extreme for the time step");
    error->one(FLERR, "fix fiber/stokes: fiber {} blew up at step {}: segment {} would move {:.3g} of "
               "its half-length relative to the flow in one step (pair/fix force {:.3g}, gravity "
               "{:.3g}); likely cause: {}; reduce the time step or the force",
               atom->molecule[i], update->ntimestep, atom->tag[i], norm(vrel) * dt / hl[i], ft, fg, cause);
  }
}

void FixFiberStokes::body_force(int i, double fb[3]) const
{
  body_force(atom->radius[i], atom->dvector[hl_index][i], fb);
}

void FixFiberStokes::body_force(double b, double hl, double fb[3]) const
{
  const double vol = 2.0 * MathConst::MY_PI * b * b * hl;
  for (int c = 0; c < 3; c++) fb[c] = gravity_flag ? drho * vol * gravity[c] : 0.0;
}

void FixFiberStokes::velocity_gradient(double g[3][3]) const
{
  const double *r = domain->h_rate, *hi = domain->h_inv;
  const double hd[3][3] = {{r[0], r[5], r[4]}, {0.0, r[1], r[3]}, {0.0, 0.0, r[2]}};
  const double hinv[3][3] = {{hi[0], hi[5], hi[4]}, {0.0, hi[1], hi[3]}, {0.0, 0.0, hi[2]}};
  matmul(hd, hinv, g);
}

void FixFiberStokes::initial_integrate(int)
{
  if (update->beginstep != setup_begin || update->endstep != setup_end) start_without_setup();
  double **x = atom->x, **quat = atom->quat;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    for (int k = 0; k < 3; k++) x[i][k] += move[i][k];
    quat_rotate_by(quat[i], &move[i][3]);
    if (qprop[0] >= 0)
      for (int k = 0; k < 4; k++) atom->dvector[qprop[k]][i] = quat[i][k];
  }
}

void FixFiberStokes::final_integrate()
{
  grow_move();
  if (neighbor->ago == 0) {
    update_joint_types();
    plan_gather();
    if (contact_implicit) plan_ghosts();
  }
  gather_steps += 1.0;
  gather_sent += gather.nsent();
  gather_solved += static_cast<double>(fiber_mol.size());
  for (int i = 0; i < atom->nlocal; i++)
    for (int k = 0; k < 12; k++) move[i][k] = 0.0;
  solve_fibers();
  if (contact_implicit) solve_contacts_implicit();
  gret.resize(12 * static_cast<size_t>(gather.nslot()));
  if (pin_grip) gpin.assign(3 * static_cast<size_t>(gather.nslot()), 0.0);
  for (int w = 0; w < nwork; w++) finish_one(work[w]);
  gather.scatter(12, gret, [&](int i, const double *b) {
    for (int k = 0; k < 12; k++) move[i][k] = b[k];
  });
  if (pin_grip) {
    pin_grip->clear_pin_forces();
    gather.scatter(3, gpin, [&](int i, const double *b) { pin_grip->add_pin_force(i, b); });
  }

  double u[3];
  const double dt = update->dt;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(atom->mask[i] & groupbit)) continue;
    flow.at(atom->x[i], u);
    for (int k = 0; k < 3; k++) {
      move[i][k] += u[k] * dt;
      atom->v[i][k] = u[k] + move[i][6 + k];
      atom->omega[i][k] = move[i][9 + k];
    }
  }
  for (auto *wall : stiff_walls) wall->settle_springs();
}

// values per slot of the gather: NSEG, a code per implicit wall, an implicit grip's pin
int FixFiberStokes::gather_fields() const
{
  return NSEG + static_cast<int>(stiff_walls.size()) + (pin_grip ? FixFiberGrip::NPIN : 0);
}

void FixFiberStokes::solve_fibers()
{
  for (int k = 0; k < 6; k++) stress_local[k] = 0.0;
  double g[3][3], c[3], lo[3];
  velocity_gradient(g);
  // the box-deformation flow u = G (x - boxlo) + h_ratelo (zero at boxlo, as in
  // LAMMPS's remap v and nvt/sllod) plus the uniform part, as u = G x + c
  matvec(g, domain->boxlo, lo);
  for (int k = 0; k < 3; k++) c[k] = domain->h_ratelo[k] + uniform_flow[k] - lo[k];
  for (const double *src : flow_sources)
    for (int k = 0; k < 3; k++) c[k] += src[k];
  flow.set(g, c);
  double **x = atom->x, **f = atom->f, **quat = atom->quat, **torque = atom->torque;
  const double *hl = atom->dvector[hl_index], *radius = atom->radius;
  const int nfield = gather_fields(), npin = nfield - FixFiberGrip::NPIN;
  gather.gather(nfield, [&](int i, double *b) {
    b[0] = static_cast<double>(atom->tag[i]);
    for (int c = 0; c < 3; c++) b[1 + c] = x[i][c], b[8 + c] = f[i][c], b[11 + c] = torque[i][c];
    for (int c = 0; c < 4; c++) b[4 + c] = quat[i][c];
    b[14] = hl[i];
    b[15] = radius[i];
    b[16] = frozen_bit && (atom->mask[i] & frozen_bit) ? 1.0 : 0.0;
    b[17] = jtype[i];
    for (size_t w = 0; w < stiff_walls.size(); w++) b[NSEG + w] = stiff_walls[w]->segment_code(i);
    if (pin_grip) pin_grip->pin_fields(i, b + npin);
  }, gseg);
  nwork = static_cast<int>(fiber_mol.size());
  if (static_cast<int>(work.size()) < nwork) work.resize(nwork);
  // first-order steps leave the velocities to the groups (respond); order 2 solves each fiber whole
  in_groups(fiber_all, [&](int w) { return solve_one(work[w], fiber_mol[w], &fiber_slots[fiber_first[w]]); },
            [&](const int *group, int ng) { respond(group, ng, true); });
}

/* answer(group, ng) for the fibers w of the list that take(w) picks, in order, up to
   FiberChain::GROUP at a time of the same length (the groups of Chain::apply_group) */
template <class Take, class Answer>
void FixFiberStokes::in_groups(const std::vector<int> &fibers, Take take, Answer answer)
{
  int group[FiberChain::GROUP], ng = 0;
  const int n = static_cast<int>(fibers.size());
  for (int f = 0; f <= n; f++) {
    const int N = f < n ? mol_count[fiber_mol[fibers[f]]] : 0;
    if (ng > 0 && (ng == FiberChain::GROUP || N != mol_count[fiber_mol[group[0]]])) {
      answer(group, ng);
      ng = 0;
    }
    if (f < n && take(fibers[f])) group[ng++] = fibers[f];
  }
}

/* The exchange plan of the gather (at each reneighboring): every fiber to the owner of
   its first segment, and the slots of each fiber solved here, in the order of their
   first segments' local indices as one rank would solve them. */
void FixFiberStokes::plan_gather()
{
  const int nlocal = atom->nlocal;
  std::vector<char> head(nlocal), active(nlocal);
  for (int i = 0; i < nlocal; i++) {
    active[i] = (atom->mask[i] & groupbit) != 0;
    head[i] = active[i] && atom->tag[i] == mol_first[atom->molecule[i]];
  }
  gather.plan(nlocal, atom->molecule, head.data(), active.data());
  for (int i = 0; i < nlocal; i++)
    if (active[i] && gather.solver(i) < 0)
      error->one(FLERR, "fix fiber/stokes: fiber {} of atom {} has no first segment {} in group {}",
                 atom->molecule[i], atom->tag[i], mol_first[atom->molecule[i]], group->names[igroup]);
  std::vector<double> tags;
  gather.gather(1, [&](int i, double *b) { b[0] = static_cast<double>(atom->tag[i]); }, tags);
  fiber_first.assign(1, 0);
  fiber_mol.clear();
  // a slot's fiber: the last fiber solved here whose first atom ID is at most the slot's
  // (IDs are consecutive within fibers)
  std::vector<std::pair<tagint, int>> firsts;
  for (int i = 0; i < nlocal; i++)
    if (head[i]) {
      const tagint m = atom->molecule[i];
      firsts.emplace_back(mol_first[m], static_cast<int>(fiber_mol.size()));
      fiber_mol.push_back(m);
      fiber_first.push_back(fiber_first.back() + mol_count[m]);
    }
  std::sort(firsts.begin(), firsts.end());
  fiber_slots.assign(fiber_first.back(), -1);
  for (int s = 0; s < gather.nslot(); s++) {
    const tagint t = static_cast<tagint>(tags[s]);
    const auto it = std::upper_bound(firsts.begin(), firsts.end(), std::make_pair(t, INT_MAX));
    const int w = it == firsts.begin() ? -1 : std::prev(it)->second;
    const tagint k = w < 0 ? -1 : t - std::prev(it)->first;
    if (w < 0 || k >= fiber_first[w + 1] - fiber_first[w])
      error->one(FLERR, "fix fiber/stokes: atom {} reached a rank that solves none of its fiber", t);
    fiber_slots[fiber_first[w] + k] = s;
  }
  for (size_t w = 0; w < fiber_mol.size(); w++)
    for (int k = fiber_first[w]; k < fiber_first[w + 1]; k++)
      if (fiber_slots[k] < 0)
        error->one(FLERR, "fix fiber/stokes: segment {} of fiber {} did not reach the rank solving it",
                   mol_first[fiber_mol[w]] + k - fiber_first[w], fiber_mol[w]);
  fiber_all.resize(fiber_mol.size());
  for (size_t w = 0; w < fiber_mol.size(); w++) fiber_all[w] = static_cast<int>(w);
  std::vector<int> own;
  for (auto &part : fiber_part) part.clear();
  for (size_t w = 0; w < fiber_mol.size(); w++) {
    const bool fed = std::any_of(&fiber_slots[fiber_first[w]], &fiber_slots[fiber_first[w + 1]],
                                 [&](int slot) { return slot >= gather.nown(); });
    (fed ? fiber_part[1] : own).push_back(static_cast<int>(w));
  }
  fiber_part[0].assign(own.begin(), own.begin() + own.size() / 2);
  fiber_part[2].assign(own.begin() + own.size() / 2, own.end());
}

// r: where a segment at xj sits next to its predecessor at xprev, unwrapped at rprev
void FixFiberStokes::unwrap_next(const double xprev[3], const double rprev[3], const double xj[3], double r[3]) const
{
  double d[3] = {xj[0] - xprev[0], xj[1] - xprev[1], xj[2] - xprev[2]};
  domain->minimum_image(FLERR, d);
  for (int c = 0; c < 3; c++) r[c] = rprev[c] + d[c];
}

// gathers fiber mol (head: its first segment) and solves its velocities; true if
// they are left to respond (first-order steps)
bool FixFiberStokes::solve_one(FiberWork &fw, tagint mol, const int *slots)
{
  const int N = mol_count[mol];
  const tagint first = mol_first[mol];
  const double dt = update->dt;
  const int nfield = gather_fields();

  // the fiber unwrapped from its head: each segment where the minimum image of its
  // predecessor puts it, from the owners' positions (gathered in slots)
  fw.mol = mol;
  auto &seg = fw.seg;
  fw.idx.assign(slots, slots + N);
  seg.resize(N);
  double along = 0.0;    // contour position of the segment's tail ('drag fiber')
  for (int k = 0; k < N; k++) {
    const double *b = &gseg[nfield * slots[k]];
    if (static_cast<tagint>(b[0]) != first + k)
      error->one(FLERR, "fix fiber/stokes: the fiber gather is out of date (segment {} of fiber {} "
                 "expected, atom {} found) at step {}", first + k, mol, static_cast<tagint>(b[0]),
                 update->ntimestep);
    FiberChain::Segment &g = seg[k];
    if (k > 0) unwrap_next(&gseg[nfield * slots[k - 1] + 1], seg[k - 1].r, b + 1, g.r);
    else
      for (int c = 0; c < 3; c++) g.r[c] = b[1 + c];
    g.frozen = b[16] != 0.0;
    for (int c = 0; c < 4; c++) g.q[c] = b[4 + c];
    quat_axis(g.q, g.p);
    g.l = b[14];
    g.b = b[15];
    // the one place the model picks the coefficients (fiber_drag.h)
    g.set_drag(FiberDrag::segment(drag_model, eta, a_over_l, g.l, g.b, mol_length[mol], along));
    along += 2.0 * g.l;
    flow.at(g.r, g.u);
    body_force(g.b, g.l, g.body);
    for (int c = 0; c < 3; c++) {
      g.f[c] = b[8 + c];
      g.torque[c] = b[11 + c];
    }
    // implicit walls: their caps' stiffness (fix fiber/wall)
    g.stiff = false;
    for (size_t w = 0; w < stiff_walls.size(); w++) stiff_walls[w]->couple(b[NSEG + w], g, dt);
    // an implicit grip's pin
    g.pinned = false;
    if (pin_grip) FixFiberGrip::set_pin(b + nfield - FixFiberGrip::NPIN, g);
  }

  // joint laws at the start of the step: type check and implicit Hessians
  auto *bond = fiber_bond;
  hess.resize(9 * (N > 1 ? N - 1 : 0));
  for (int k = 0; k + 1 < N; k++) {
    const int type = static_cast<int>(gseg[nfield * slots[k] + 17]);
    if (type <= 0)
      error->one(FLERR, "fix fiber/stokes: segments {} and {} of fiber {} are not bonded",
                 first + k, first + k + 1, mol);
    double tj[3], A[3][3];
    bond->joint(type, seg[k].q, seg[k + 1].q, tj, A);
    for (int c = 0; c < 9; c++) hess[9 * k + c] = implicit ? A[c / 3][c % 3] : 0.0;
  }

  // with order 1 the factors and velocities come in a group (respond)
  if (order == 1) fw.step.build(seg.data(), N, hess.data(), dt);
  else if (!fw.step.solve(seg.data(), N, hess.data(), dt, flow, order))
    blew_up(mol);
  return order == 1;
}

void FixFiberStokes::blew_up(tagint mol)
{
  error->one(FLERR, "fix fiber/stokes: fiber {} blew up (singular or non-finite velocities) at step {}; "
             "reduce the time step or check for overlapping fibers, extreme forces and invalid "
             "orientations", mol, update->ntimestep);
}

// advances fiber fw with its (final) velocities: moves and stress
void FixFiberStokes::finish_one(FiberWork &fw)
{
  const int N = static_cast<int>(fw.seg.size());
  const double dt = update->dt;
  FiberChain::Step &step = fw.step;
  step.advance(fw.seg.data(), N, dt);
  if (step.worst_gap > 0.5) {
    const tagint first = mol_first[fw.mol];
    // the likely cause, should the implicit contacts have fallen back at this step
    // (solve_contacts_implicit ran before finish_one)
    error->one(FLERR, "fix fiber/stokes: joint {}-{} of fiber {} opened by {:.3g} radii in one step "
               "at step {}{}; reduce the time step", first + step.worst_joint - 1, first + step.worst_joint,
               fw.mol, step.worst_gap, update->ntimestep,
               contact_implicit && cg_stats[5] > 0.0 ? " (the implicit contacts' Newton passes failed at this step: "
               "the linearly implicit fallback moved it)" : "");
  }
  // the pins' forces, of the final velocities (with implicit contacts the velocities of
  // the fiber's loads with their increments: solved again), on the segments for the stress
  if (pin_grip && std::any_of(fw.seg.begin(), fw.seg.end(), [](const FiberChain::Segment &g) { return g.pinned; })) {
    if (contact_implicit) {
      fw.resp.resize(6 * N);
      step.chain.velocities(step.assembled(fw.seg.data(), order), &flow, fw.resp.data());
    }
    for (int k = 0; k < N; k++) {
      const double *F = step.chain.pin_force(k);
      for (int c = 0; c < 3; c++) fw.seg[k].f[c] += F[c], gpin[3 * fw.idx[k] + c] = F[c];
    }
  }
  for (int k = 0; k < N; k++) {
    const FiberChain::Segment &g = fw.seg[k];
    // atom velocities are those of the step (contact history integrates them)
    double *mv = &gret[12 * fw.idx[k]];
    for (int c = 0; c < 3; c++) {
      mv[c] = step.disp[3 * k + c] - g.u[c] * dt;
      mv[3 + c] = step.vel[6 * k + 3 + c] * dt;
      mv[6 + c] = step.vel[6 * k + c] - g.u[c];
      mv[9 + c] = step.vel[6 * k + 3 + c];
    }
  }
  // the stress is that of the current configuration
  double st[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  FiberChain::add_stress(fw.seg.data(), N, step.now.data(), flow, st);
  stress_local[0] += st[0][0];
  stress_local[1] += st[1][1];
  stress_local[2] += st[2][2];
  stress_local[3] += st[0][1];
  stress_local[4] += st[0][2];
  stress_local[5] += st[1][2];
}

/* Relative velocity w of the contact points of link lk from i's side, for
   velocities p relative to the flow at the segment centres (the same on every
   image of an atom; rotation rates absolute), plus with g the share of the
   flow itself: the flow at the centres, G rij (a rigid segment carries its
   contact point with its centre's velocity and its rotation, not with the flow
   at the point), as the pair takes it from the atoms' velocities. */
static inline void link_velocity(const PairFiberContact::Link &lk, double **p, int i, const double (*g)[3],
                                 double w[3])
{
  double aw[3], bw[3];
  cross(&p[i][3], lk.arm_i, aw);
  cross(&p[lk.j][3], lk.arm_j, bw);
  for (int c = 0; c < 3; c++) w[c] = p[i][c] + aw[c] - p[lk.j][c] - bw[c];
  if (g) {
    for (int r = 0; r < 3; r++) w[r] += g[r][0] * lk.rij[0] + g[r][1] * lk.rij[1] + g[r][2] * lk.rij[2];
  }
}

/* K w on i of link lk (see PairFiberContact::Link), with ratio r the share of
   kt across the slip of a sliding link: its friction mu F_N T / |T| (T = ft -
   dt kt w_t, the stick force at w) turns by dt kt w / |T| across T, so r = mu
   F_N / |T| at the linearization point (Newton on the direction; 1 for a
   sticking link, whose force is T itself) */
static inline void link_force(const PairFiberContact::Link &lk, double r, double **p, int i,
                              const double (*g)[3], double df[3])
{
  double w[3];
  link_velocity(lk, p, i, g, w);
  const double wn = dot(lk.n, w), wt = lk.mu > 0.0 ? dot(lk.t, w) : 0.0, kp = lk.mu > 0.0 ? r * lk.kt : lk.kt;
  for (int c = 0; c < 3; c++)
    df[c] = lk.kn * wn * (lk.n[c] + lk.mu * lk.t[c]) + kp * (w[c] - wn * lk.n[c] - wt * lk.t[c]);
}

/* lk's end-of-step normal force F = fn exp(-a dt w_n) at the velocities p (known on
   ghosts), returned, and its stick force T = ft - dt kt w_t */
static inline double link_end_forces(const PairFiberContact::Link &lk, double **p, int i, const double (*g)[3],
                                     double dt, double T[3])
{
  double w[3];
  link_velocity(lk, p, i, g, w);
  const double wn = dot(lk.n, w);
  for (int c = 0; c < 3; c++) T[c] = lk.ft[c] - dt * lk.kt * (w[c] - wn * lk.n[c]);
  return lk.fn * std::exp(-lk.decay * dt * wn);
}

/* force on i of the linear law of lk at w = 0, less the pair's force fn n + ft.
   A sliding link's law is centred on its linearization point w*, where T is
   along t: the part of ft across t is dt kt w* there, and r of it offsets the
   law so that its force at w* is mu F_N t exactly. */
static inline void link_base(const PairFiberContact::Link &lk, double r, double bs[3])
{
  const double ftn = dot(lk.ft, lk.n), ftt = dot(lk.ft, lk.t);
  for (int c = 0; c < 3; c++)
    bs[c] = (lk.fnl - lk.fn) * lk.n[c] +
            (lk.mu > 0.0 ? lk.mu * lk.fnl * lk.t[c] - lk.ft[c] + r * (lk.ft[c] - ftn * lk.n[c] - ftt * lk.t[c]) : 0.0);
}

// implicit contacts need pair fiber/contact's linearization every force evaluation
void FixFiberStokes::link_contacts()
{
  if (!contact_pair) error->all(FLERR, "fix fiber/stokes: 'contacts implicit' needs pair_style fiber/contact");
  contact_pair->link_flag = 1;
  // the midpoint predictor would move the fibers by the explicit contact forces
  if (order != 1)
    error->all(FLERR, "fix fiber/stokes: 'contacts implicit' is first order in time: add 'order 1'");
}

/* Implicit contacts (docs/model.md section 5): the contact forces act with
   their values at the end of the step, linearized, F_c + dF with dF = -dt K V
   (K from the links of pair fiber/contact).  With the fibers' own step V = V0
   + M F (M: each fiber's mobility, factored in solve_one) the velocities
   solve (I + dt M K) V = V0.  K is not symmetric for sliding contacts (the
   friction follows F_N), so BiCGStab, started from the explicit V0; M is the
   preconditioner (each fiber's own solve is exact).  Velocities are taken
   relative to the flow, which makes them the same on every image of an atom
   under Lees-Edwards.  Vectors live on owned atoms; K needs the velocities of
   ghosts (comm_vec); M gathers the loads on the fibers' solving ranks and
   returns the velocities to the owners (apply_mobility).  dF enters the
   fibers' stress and the pair virial. */
void FixFiberStokes::solve_contacts_implicit()
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const double dt = update->dt;
  double **x = kry[0], **r = kry[1], **p = kry[3];
  double **load = kry[7], **v0 = kry[8];
  auto dots = [&](std::initializer_list<std::pair<double **, double **>> ab, double *out) {
    double loc[3] = {0.0, 0.0, 0.0};
    int m = 0;
    for (const auto &pr : ab) {
      for (int i = 0; i < nlocal; i++)
        for (int k = 0; k < 6; k++) loc[m] += pr.first[i][k] * pr.second[i][k];
      m++;
    }
    MPI_Allreduce(loc, out, m, MPI_DOUBLE, MPI_SUM, world);
  };
  // load = dF(x) = -dt K (x + flow) + base, the contact load increment at x (x known on ghosts)
  auto increment = [&]() {
    contact_stiffness(x, load, true, -dt);
    for (int i = 0; i < nlocal; i++) {
      const int lo = contact_pair->link_first[i], hi = lo + contact_pair->ncontact[i];
      for (int m = lo; m < hi; m++) {
        double bs[3], tq[3];
        link_base(contact_pair->links[m], slip_ratio[m], bs);
        cross(contact_pair->links[m].arm_i, bs, tq);
        for (int k = 0; k < 3; k++) load[i][k] += bs[k], load[i][3 + k] += tq[k];
      }
    }
  };

  // V0 relative to the flow, on owned atoms; the first guess x = V0
  for (int i = 0; i < nall; i++)
    for (int k = 0; k < 6; k++) v0[i][k] = 0.0;
  gout.resize(6 * static_cast<size_t>(gather.nslot()));
  for (int w = 0; w < nwork; w++)
    for (size_t k = 0; k < work[w].idx.size(); k++)
      for (int c = 0; c < 6; c++)
        gout[6 * work[w].idx[k] + c] = work[w].step.vel[6 * k + c] - (c < 3 ? work[w].seg[k].u[c] : 0.0);
  to_owned(v0);
  for (int i = 0; i < nlocal; i++)
    for (int k = 0; k < 6; k++) x[i][k] = v0[i][k];

  // the scales of the tolerances, from the pair's contact forces: the largest one (force
  // changes of the Newton and Coulomb updates), and the velocities they alone impose
  // (with V0, the velocity scale: V0 vanishes where the contacts balance the loads)
  double fmax = 0.0;
  for (int i = 0; i < nlocal; i++) {
    for (int k = 0; k < 6; k++) load[i][k] = 0.0;
    const int lo = contact_pair->link_first[i], hi = lo + contact_pair->ncontact[i];
    for (int m = lo; m < hi; m++) {
      const auto &lk = contact_pair->links[m];
      fmax = std::max(fmax, lk.fn);
      double fc[3], tq[3];
      for (int c = 0; c < 3; c++) fc[c] = lk.fn * lk.n[c] + lk.ft[c];
      cross(lk.arm_i, fc, tq);
      for (int c = 0; c < 3; c++) load[i][c] += fc[c], load[i][3 + c] += tq[c];
    }
  }
  double fscale;
  MPI_Allreduce(&fmax, &fscale, 1, MPI_DOUBLE, MPI_MAX, world);
  apply_mobility(load, p);
  cg_iterations = 0;
  double d[3];
  dots({{v0, v0}, {p, p}}, d);
  // converged when the end-of-step balance, with every link's law at x, misses by tol of that scale
  const double target = cg_tol * cg_tol * (d[0] + d[1]);
  start_links = contact_pair->links;
  slip_ratio.assign(start_links.size(), 1.0);
  // the pass after which the step is the linearly implicit one (Newton gave up)
  int linear_pass = -1, passes = 0;
  int krylov_failed = KRYLOV_CONVERGED;    // the last Newton pass's linear solve
  double rr_last = 0.0;    // the nonlinear residual of the pass before
  for (int pass = 0;; pass++) {
    passes = pass;
    // r = b - A x = V0 - x + M dF(x): after a relinearization at x, the nonlinear residual
    comm_vec(x);
    increment();
    apply_mobility(load, r);
    for (int i = 0; i < nlocal; i++)
      for (int k = 0; k < 6; k++) r[i][k] += v0[i][k] - x[i][k];
    dots({{r, r}}, d);
    double rr = d[0];
    // links jam only once Newton has stalled (the residual rose over the last pass)
    const bool jam = pass >= JAMPASS && rr > rr_last;
    // Newton's last phase: contact states settled, the residual falls by about
    // NEWTON_REDUCTION a pass (each pass solves its linear system that far), close to tol
    const bool closing = pass > 0 && rr <= 0.25 * rr_last && rr <= 1e4 * target;
    rr_last = rr;
    // after a failed linear solve the links were not relinearized at x: rr is then the
    // residual of the last pass's linear model, not of the contact laws, and never ends the step
    if (linear_pass >= 0 ? pass > linear_pass : pass > 0 && rr <= target && krylov_failed == KRYLOV_CONVERGED)
      break;
    // a step still closing in on tol at the end of the passes gets the few it needs (its
    // residual halving a pass from within 100 tol: at most 7 more); on floc_helix at 10x,
    // 4 of the first 5 fallbacks in 29000 steps ended their passes 2-20 tol off, the
    // residual falling to 0.15-0.32 of itself a pass
    if (linear_pass < 0 && (krylov_failed != KRYLOV_CONVERGED || (pass >= cg_maxpass && !closing))) {
      // Newton on the contact laws did not settle (it can cycle in a loaded network):
      // the step falls back to the linearly implicit one, every normal law linearized
      // at the start of the step as the pair left it and every frictional contact
      // stuck (jammed for the step), solved to the tolerance.  K is then symmetric
      // positive semi-definite, so I + dt M K is regular and the step dissipates.  A
      // sliding contact's friction mu_k F_N t would follow F_N, and where it presses
      // the contact shut faster than the repulsion opens it (mu_k m_tn < -m_nn, the
      // velocity responses of the gap to a unit tangential and normal force: the
      // Painleve case, common at mu_k 20) I + dt M K is singular near dt a F_N
      // (mu_k |m_tn| - m_nn) = 1: the velocities of such a step opened a joint
      if (comm->me == 0)
        error->warning(FLERR, "fix fiber/stokes: implicit contacts: {} at step {}; the step is linearly "
                       "implicit (normal laws linearized at its start, frictional contacts stuck)",
                       krylov_failed == KRYLOV_CONVERGED
                           ? fmt::format("Newton iterations did not converge in {} passes (residual {:.3g} of "
                                         "the velocity scale)", pass, cg_tol * std::sqrt(rr / target))
                           : fmt::format("the linear solve of Newton pass {} {}", pass - 1,
                                         krylov_failed == KRYLOV_MAXITER
                                             ? fmt::format("did not converge in {} iterations", cg_maxiter)
                                             : std::string("broke down")),
                       update->ntimestep);
      cg_fallbacks++;
      contact_pair->links = start_links;
      for (auto &lk : contact_pair->links) lk.mu = 0.0;
      slip_ratio.assign(start_links.size(), 1.0);
      for (int i = 0; i < nlocal; i++)
        for (int k = 0; k < 6; k++) x[i][k] = v0[i][k];
      linear_pass = pass + 1;
      continue;
    }
    // inexact Newton: each pass reduces its own residual by NEWTON_REDUCTION (or to tol / 10)
    const double inner = linear_pass >= 0 ? 0.01 * target
                                          : std::max(0.01 * target, NEWTON_REDUCTION * NEWTON_REDUCTION * rr);
    const int krylov = bicgstab(rr, inner);
    if (krylov != KRYLOV_CONVERGED) {
      if (linear_pass >= 0)
        error->all(FLERR, "fix fiber/stokes: implicit contacts: {} at step {} in the stuck fallback (residual "
                   "{:.3g} of the velocity scale); reduce the time step or raise maxiter",
                   krylov == KRYLOV_MAXITER ? fmt::format("BiCGStab did not converge in {} iterations", cg_maxiter)
                                            : std::string("BiCGStab broke down"),
                   update->ntimestep, cg_tol * std::sqrt(rr / target));
      // a Newton pass whose linear solve fails (the sliding laws can make I + dt M K
      // near singular, the Painleve case above) is a failed Newton step: fall back
      krylov_failed = krylov;
      continue;
    }
    comm_vec(x);
    if (linear_pass < 0) relinearize(x, jam, NEWTON_TOL * fscale);
  }

  cg_solves++;
  settle_links(x, fscale, passes, linear_pass >= 0);
  // the load increment at the solution
  increment();
  if (contact_pair->vflag_global) tally_increment_virial(x);

  // the solution and the load increments on the fibers' solving ranks
  double **xs = at_slots(x, slot_x), **ls = at_slots(load, slot_load);
  for (int w = 0; w < nwork; w++) {
    FiberWork &fw = work[w];
    FiberChain::Step &step = fw.step;
    for (size_t k = 0; k < fw.idx.size(); k++) {
      const int j = fw.idx[k];
      for (int c = 0; c < 6; c++) {
        const double vk = xs[j][c] + (c < 3 ? fw.seg[k].u[c] : 0.0);
        // 'now' (the stress's velocities) gets the same correction as vel
        step.now[6 * k + c] += vk - step.vel[6 * k + c];
        step.vel[6 * k + c] = vk;
      }
      // the torques too: the pins' forces are solved again with these loads (finish_one)
      for (int c = 0; c < 3; c++) fw.seg[k].f[c] += ls[j][c], fw.seg[k].torque[c] += ls[j][3 + c];
    }
  }
}

/* The links at the solution x (known on ghosts), in one pass: f_ID[1..NSTAT] of the
   step (its Krylov iterations and passes, whether it fell back (linear), the fallbacks
   so far, and the Coulomb state of each link's end-of-step force against mu_s and mu_k
   F_N within fscale's slack), and each frictional link's end-of-step tangential force
   into the pair's spring, which starts the next step from it (a sticking link's T = ft -
   dt kt w_t, a sliding one's mu F t, as the step solved them). */
void FixFiberStokes::settle_links(double **x, double fscale, int passes, bool linear)
{
  const double dt = update->dt;
  double st[NSTAT] = {static_cast<double>(cg_iterations), static_cast<double>(passes), 0.0, 0.0, 0.0,
                      linear ? 1.0 : 0.0, static_cast<double>(cg_fallbacks)};
  for (int i = 0; i < atom->nlocal; i++) {
    const int lo = contact_pair->link_first[i], hi = lo + contact_pair->ncontact[i];
    for (int m = lo; m < hi; m++) {
      const auto &lk = contact_pair->links[m];
      if (!(lk.mu_s > 0.0)) continue;
      double T[3];
      const double F = link_end_forces(lk, x, i, flow.G, dt, T);
      const double tm = norm(T), slack = NEWTON_TOL * fscale;
      if (lk.mu > 0.0) st[2] += 1.0;
      else if (tm > lk.mu_s * F + slack) st[3] += 1.0;
      else if (start_links[m].mu > 0.0 && tm > lk.mu_k * F + slack) st[4] += 1.0;
      if (!(lk.kt > 0.0)) continue;
      if (lk.mu > 0.0)
        for (int c = 0; c < 3; c++) T[c] = lk.mu * F * lk.t[c];
      contact_pair->set_spring(i, lk, T);
    }
  }
  MPI_Allreduce(st + 2, cg_stats + 2, 3, MPI_DOUBLE, MPI_SUM, world);
  cg_stats[0] = st[0], cg_stats[1] = st[1], cg_stats[5] = st[5], cg_stats[6] = st[6];
}

// the increments' share of the pair virial at the solution x (known on ghosts),
// tallied as the pair does (half per side)
void FixFiberStokes::tally_increment_virial(double **x)
{
  const double dt = update->dt;
  for (int i = 0; i < atom->nlocal; i++) {
    const int lo = contact_pair->link_first[i], hi = lo + contact_pair->ncontact[i];
    for (int m = lo; m < hi; m++) {
      const auto &lk = contact_pair->links[m];
      double dfi[3];
      double bs[3];
      link_force(lk, slip_ratio[m], x, i, flow.G, dfi);
      link_base(lk, slip_ratio[m], bs);
      for (int k = 0; k < 3; k++) dfi[k] = -dt * dfi[k] + bs[k];
      for (int k = 0; k < 3; k++) {
        contact_pair->virial[k] += 0.5 * lk.rij[k] * dfi[k];
        contact_pair->virial[3 + k] += 0.25 * (lk.rij[VA[k]] * dfi[VB[k]] + lk.rij[VB[k]] * dfi[VA[k]]);
      }
    }
  }
}

/* BiCGStab for the correction of x (kry[0]) from the residual r = b - A x
   (kry[1], |r|^2 = rr, left at the last iteration's) until |r|^2 <= inner:
   KRYLOV_CONVERGED, or KRYLOV_MAXITER after maxiter iterations, or
   KRYLOV_BREAKDOWN (a non-finite residual or a vanished omega).  The
   reductions are fused into the vector passes: r.r with the next iteration's
   rh.r, rh.v and t.s, t.t into the products' last pass, three allreduces an
   iteration. */
int FixFiberStokes::bicgstab(double &rr, double inner)
{
  const int nlocal = atom->nlocal;
  double **x = kry[0], **r = kry[1], **rh = kry[2], **p = kry[3], **v = kry[4], **s = kry[5], **t = kry[6];
  double rho = 1.0, alpha = 1.0, omega = 1.0, rhr = rr;    // rh = r: rh.r = r.r
  for (int i = 0; i < nlocal; i++)
    for (int k = 0; k < 6; k++) rh[i][k] = r[i][k], p[i][k] = v[i][k] = 0.0;
  for (int it = 0; rr > inner; it++) {
    if (it == cg_maxiter) return KRYLOV_MAXITER;
    cg_iterations++;
    const double beta = (rhr / rho) * (alpha / omega);
    rho = rhr;
    for (int i = 0; i < nlocal; i++)
      for (int k = 0; k < 6; k++) p[i][k] = r[i][k] + beta * (p[i][k] - omega * v[i][k]);
    double d[2];
    double **with_v[1] = {rh};
    apply_A(p, v, with_v, 1, d);
    alpha = rho / d[0];
    for (int i = 0; i < nlocal; i++)
      for (int k = 0; k < 6; k++) s[i][k] = r[i][k] - alpha * v[i][k];
    double **with_t[2] = {s, t};
    apply_A(s, t, with_t, 2, d);
    omega = d[1] > 0.0 ? d[0] / d[1] : 0.0;
    double loc[2] = {0.0, 0.0};
    for (int i = 0; i < nlocal; i++)
      for (int k = 0; k < 6; k++) {
        x[i][k] += alpha * p[i][k] + omega * s[i][k];
        r[i][k] = s[i][k] - omega * t[i][k];
        loc[0] += r[i][k] * r[i][k];
        loc[1] += rh[i][k] * r[i][k];
      }
    MPI_Allreduce(loc, d, 2, MPI_DOUBLE, MPI_SUM, world);
    rr = d[0], rhr = d[1];
    // the sums are over all ranks: every rank returns the same
    if (!std::isfinite(rr) || (omega == 0.0 && rr > inner)) return KRYLOV_BREAKDOWN;
  }
  return KRYLOV_CONVERGED;
}

/* out = A in = in + dt M K in (in known on owned atoms), and d[m] = out . with[m]
   over all ranks (m < nd), summed in the pass that finishes out */
void FixFiberStokes::apply_A(double **in, double **out, double **const *with, int nd, double *d)
{
  const int nlocal = atom->nlocal;
  double **load = kry[7];
  contact_stiffness(in, load, false, update->dt, true);
  apply_mobility(load, out);
  double loc[2] = {0.0, 0.0};
  for (int i = 0; i < nlocal; i++)
    for (int k = 0; k < 6; k++) {
      out[i][k] += in[i][k];
      for (int m = 0; m < nd; m++) loc[m] += with[m][i][k] * out[i][k];
    }
  MPI_Allreduce(loc, d, nd, MPI_DOUBLE, MPI_SUM, world);
}

/* Newton and Coulomb updates of the links at the velocities x (known on
   ghosts).  Normal law: the gap changes by dh = dt n.w; its force there is
   F = fn exp(-a dh), and the law is linearized about it again (kn = a F, fnl =
   F + kn dh): Newton's method for the end-of-step force.  Coulomb: the stick
   force there is T = ft - dt kt w_t; a sticking link with |T| > mu_s F slides
   (friction mu_k F along T), a sliding one with |T| <= mu_k F sticks again, as
   pair fiber/contact decides with the explicit velocities.  A link starts
   sliding at most once in a step, so that a link at the threshold cannot
   flip back and forth: it ends sticking (the pair settles the state with the
   step's velocities at the next step).  A sliding link's friction turns to
   oppose the end-of-step slip, mu_k F T / |T|, and its law is linearized
   about x with the direction's own tangent (slip_ratio, link_force): Newton
   on the direction, which settles in a few passes where the full kt across
   the slip (the stick law's tangent) made it creep by a factor mu F / |T| a
   pass and jam.  With jam, a sliding
   link whose normal force or direction still moves sticks: friction that
   presses the contact shut faster than the repulsion opens it has no
   end-of-step force (the Painleve paradox of large mu), and a slip that
   keeps reversing has stopped within the step.  ftol: the force change below
   which a link has settled. */
void FixFiberStokes::relinearize(double **x, bool jam, double ftol)
{
  const double dt = update->dt;
  for (int i = 0; i < atom->nlocal; i++) {
    const int lo = contact_pair->link_first[i], hi = lo + contact_pair->ncontact[i];
    for (int m = lo; m < hi; m++) {
      auto &lk = contact_pair->links[m];
      double w[3];
      link_velocity(lk, x, i, flow.G, w);
      const double wn = dot(lk.n, w);
      double dh = dt * wn;
      const double F = lk.fn * std::exp(-lk.decay * dh), lin = lk.fnl - lk.kn * dh;
      const bool off = std::fabs(F - lin) > ftol;
      // closed (the linear law's force above that of its tangent point, kn / a) far
      // beyond what the linear law allows (the exponential's force over e times the
      // linear one): the next tangent is where the exponential gives the linear law's
      // force, since Newton on the steep side of an exponential would creep back by
      // 1/a a pass, but no more open than the start of the step or the gap itself (a
      // flat tangent would predict next to no force, and the point would run off to
      // where the contact has no stiffness); otherwise the tangent at the gap itself
      // (plain Newton: the force-space point alone cycles in a loaded network)
      if (F > MathConst::MY_E * lin && lin > lk.kn / lk.decay) dh = std::min(std::log(lk.fn / lin) / lk.decay, std::max(dh, 0.0));
      const double Fl = lk.fn * std::exp(-lk.decay * dh);
      lk.kn = lk.decay * Fl;
      lk.fnl = Fl + lk.kn * dh;
      if (!(lk.mu_s > 0.0)) continue;
      if (off && jam && lk.mu > 0.0) {
        // the sliding friction drives the contact shut faster than the
        // repulsion opens it (no end-of-step force exists): it jams and sticks
        lk.mu = 0.0;
        lk.switched = 1;
        continue;
      }
      double T[3];
      for (int c = 0; c < 3; c++) T[c] = lk.ft[c] - dt * lk.kt * (w[c] - wn * lk.n[c]);
      const double tm = norm(T);
      // from the jam on no contact starts sliding: a slip that sets off others would
      // go on for as many passes as the network has contacts (the pair decides it at
      // the next step)
      if (lk.mu == 0.0 && tm > lk.mu_s * F && !lk.switched && !jam) {
        lk.mu = lk.mu_k;
        for (int c = 0; c < 3; c++) lk.t[c] = T[c] / tm;
        slip_ratio[m] = lk.mu * F / tm;
        lk.switched = 1;
      } else if (lk.mu > 0.0 && tm <= lk.mu_k * F) {
        lk.mu = 0.0;
        lk.switched = 1;
      } else if (lk.mu > 0.0) {
        // friction opposes the slip of the end of the step: its direction is
        // that of T (Newton on the direction); a slip that keeps turning over
        // has stopped within the step, and the contact sticks
        double turn = 0.0;
        for (int c = 0; c < 3; c++) turn = std::max(turn, std::fabs(T[c] / tm - lk.t[c]));
        if (turn * lk.mu * F > ftol && jam) {
          lk.mu = 0.0;
          lk.switched = 1;
        } else {
          for (int c = 0; c < 3; c++) lk.t[c] = T[c] / tm;
          slip_ratio[m] = lk.mu * F / tm;
        }
      }
    }
  }
}

/* out = scale K p on owned atoms (force, torque), p known on ghosts; with_flow adds the
   flow's share.  With send, p is sent to the ghosts first (comm_vec), and the links to
   owned atoms are evaluated while it travels; each link's force goes through link_df,
   so that every atom sums its links in their order either way. */
void FixFiberStokes::contact_stiffness(double **p, double **out, bool with_flow, double scale, bool send)
{
  const double(*g)[3] = with_flow ? flow.G : nullptr;
  const int nlocal = atom->nlocal;
  link_df.resize(3 * contact_pair->links.size());
  // the links of owned atoms to ghosts (to_ghosts) or to owned atoms
  auto evaluate = [&](bool to_ghosts) {
    for (int i = 0; i < nlocal; i++) {
      const int lo = contact_pair->link_first[i], hi = lo + contact_pair->ncontact[i];
      for (int m = lo; m < hi; m++)
        if ((contact_pair->links[m].j >= nlocal) == to_ghosts)
          link_force(contact_pair->links[m], slip_ratio[m], p, i, g, &link_df[3 * m]);
    }
  };
  if (send) comm_vec_start(p);
  evaluate(false);
  if (send) comm_vec_finish(p);
  evaluate(true);
  for (int i = 0; i < nlocal; i++) {
    double F[3] = {0.0, 0.0, 0.0}, T[3] = {0.0, 0.0, 0.0};
    const int lo = contact_pair->link_first[i], hi = lo + contact_pair->ncontact[i];
    for (int m = lo; m < hi; m++) {
      const double *df = &link_df[3 * m];
      double tq[3];
      cross(contact_pair->links[m].arm_i, df, tq);
      for (int c = 0; c < 3; c++) F[c] += df[c], T[c] += tq[c];
    }
    for (int c = 0; c < 3; c++) out[i][c] = F[c] * scale, out[i][3 + c] = T[c] * scale;
  }
}

// out = M r: each fiber's linear response to the loads r (owned atoms in, owned atoms
// out), the loads gathered on the fibers' solving ranks and the velocities sent back
void FixFiberStokes::apply_mobility(double **r, double **out)
{
  gather.gather_start(6, [&](int i, double *b) {
    for (int k = 0; k < 6; k++) b[k] = r[i][k];
  }, gin);
  gout.resize(gin.size());
  auto loaded = [&](int w) {
    FiberWork &fw = work[w];
    const int N = static_cast<int>(fw.idx.size());
    fw.load.resize(6 * N);
    fw.resp.resize(6 * N);
    double *loads = fw.load.data();
    bool any = false;
    for (int k = 0; k < N; k++)
      for (int c = 0; c < 3; c++) {
        loads[3 * k + c] = gin[6 * fw.idx[k] + c], loads[3 * N + 3 * k + c] = gin[6 * fw.idx[k] + 3 + c];
        any = any || loads[3 * k + c] != 0.0 || loads[3 * N + 3 * k + c] != 0.0;
      }
    // a fiber without contact loads does not move (its response would be exactly zero)
    if (!any)
      for (int k = 0; k < N; k++)
        for (int c = 0; c < 6; c++) gout[6 * fw.idx[k] + c] = 0.0;
    return any;
  };
  // the fibers of own segments answer while the others' loads travel here, and their
  // velocities back (fiber_part)
  auto answer = [&](const int *group, int ng) { respond(group, ng, false); };
  in_groups(fiber_part[0], loaded, answer);
  gather.finish();
  in_groups(fiber_part[1], loaded, answer);
  gather.scatter_start(6, gout);
  in_groups(fiber_part[2], loaded, answer);
  to_owned(out, true);
}

/* The ng fibers work[group[..]] (of the same length) solved together: with moving,
   their velocities in the flow (the first-order step, into step.now and vel); else
   their linear responses to their loads (into gout) */
void FixFiberStokes::respond(const int *group, int ng, bool moving)
{
  FiberChain::Chain *c[FiberChain::GROUP];
  const FiberChain::Segment *sg[FiberChain::GROUP];
  const double *df[FiberChain::GROUP], *dtq[FiberChain::GROUP];
  double *res[FiberChain::GROUP];
  bool ok[FiberChain::GROUP];
  const FiberChain::Flow *fl = moving ? &flow : nullptr;
  for (int g = 0; g < ng; g++) {
    FiberWork &fw = work[group[g]];
    const int N = static_cast<int>(fw.idx.size());
    c[g] = &fw.step.chain;
    sg[g] = fw.step.assembled(fw.seg.data(), order);
    df[g] = moving ? nullptr : fw.load.data(), dtq[g] = moving ? nullptr : fw.load.data() + 3 * N;
    res[g] = moving ? fw.step.now.data() : fw.resp.data();
  }
  // the first-order step's fibers are built (solve_one): their factors first
  if (moving) {
    if (ng == FiberChain::GROUP) FiberChain::Chain::factor_group<FiberChain::GROUP>(c, ok);
    else
      for (int g = 0; g < ng; g++) ok[g] = c[g]->factor();
    for (int g = 0; g < ng; g++)
      if (!ok[g]) blew_up(work[group[g]].mol);
  }
  if (ng == FiberChain::GROUP) FiberChain::Chain::apply_group<FiberChain::GROUP>(c, sg, fl, df, dtq, res, ok);
  else
    for (int g = 0; g < ng; g++) FiberChain::Chain::apply_group<1>(&c[g], &sg[g], fl, &df[g], &dtq[g], &res[g], &ok[g]);
  for (int g = 0; g < ng; g++) {
    FiberWork &fw = work[group[g]];
    if (moving) {
      if (!ok[g]) blew_up(fw.mol);
      fw.step.first_order();
      continue;
    }
    // non-finite loads come from a Krylov iterate that broke down: their response goes on
    // to the solver's sums, where every rank sees the breakdown; finite loads must answer
    if (!ok[g] && std::all_of(fw.load.begin(), fw.load.end(), [](double q) { return std::isfinite(q); }))
      error->one(FLERR, "fix fiber/stokes: implicit contacts: non-finite velocities of fiber {} at step {}; "
                 "reduce the time step", fw.mol, update->ntimestep);
    const int N = static_cast<int>(fw.idx.size());
    for (int k = 0; k < N; k++)
      for (int c = 0; c < 6; c++) gout[6 * fw.idx[k] + c] = fw.resp[6 * k + c];
  }
}

// a[i] (6 per owned atom) from gout, the slots' values; zero on atoms outside the group
// (started: gout's scatter_start was called)
void FixFiberStokes::to_owned(double **a, bool started)
{
  if (!started) gather.scatter_start(6, gout);
  for (int i = 0; i < atom->nlocal; i++)
    for (int k = 0; k < 6; k++) a[i][k] = 0.0;
  gather.scatter_finish(6, gout, [&](int i, const double *b) {
    for (int k = 0; k < 6; k++) a[i][k] = b[k];
  });
}

// a (6 per owned atom) on the slots of the fibers solved here, as rows indexed by slot
double **FixFiberStokes::at_slots(double **a, SlotRows &s)
{
  gather.gather(6, [&](int i, double *b) {
    for (int k = 0; k < 6; k++) b[k] = a[i][k];
  }, s.buf);
  s.rows.resize(gather.nslot());
  for (int j = 0; j < gather.nslot(); j++) s.rows[j] = &s.buf[6 * j];
  return s.rows.data();
}

// a 6-vector per atom from the owned atoms to their ghost copies (plan_ghosts)
void FixFiberStokes::comm_vec(double **a)
{
  comm_vec_start(a);
  comm_vec_finish(a);
}

// comm_vec in two parts: the values leave on start, the ghosts have them after finish
void FixFiberStokes::comm_vec_start(double **a)
{
  gvec.resize(6 * ghost_src.size());
  for (size_t s = 0; s < ghost_src.size(); s++)
    for (int k = 0; k < 6; k++) gvec[6 * s + k] = a[ghost_src[s]][k];
  ghost_copies.scatter_start(6, gvec);
}

void FixFiberStokes::comm_vec_finish(double **a)
{
  const int nlocal = atom->nlocal;
  ghost_copies.scatter_finish(6, gvec, [&](int g, const double *b) {
    for (int k = 0; k < 6; k++) a[nlocal + g][k] = b[k];
  });
}

/* The owner (rank, local index) of every ghost, from one forward comm at reneighboring,
   and the plan that sends each owned atom's values to its ghost copies: one message per
   partner rank in a single round, where LAMMPS's forward comm takes a round per swap (two
   per split direction, passed on through corners) - what sets the cost of the implicit
   contacts' Krylov iterations, each of which needs the ghosts' velocities twice. */
void FixFiberStokes::plan_ghosts()
{
  const int nlocal = atom->nlocal, nghost = atom->nghost;
  for (int i = 0; i < nlocal; i++) move[i][0] = comm->me, move[i][1] = i;
  commvec = move;
  comm_mode = COMM_VEC;
  comm->forward_comm(this, 6);
  std::vector<int> to(nghost);
  for (int g = 0; g < nghost; g++) to[g] = static_cast<int>(move[nlocal + g][0]);
  ghost_copies.plan(to);
  std::vector<double> src;
  ghost_copies.gather(1, [&](int g, double *b) { b[0] = move[nlocal + g][1]; }, src);
  ghost_src.assign(src.begin(), src.end());
}

double FixFiberStokes::compute_scalar() { return cg_iterations; }

double FixFiberStokes::compute_vector(int i) { return cg_stats[i]; }

void FixFiberStokes::particle_stress_sum(double s[6]) const
{
  MPI_Allreduce(stress_local, s, 6, MPI_DOUBLE, MPI_SUM, world);
}

int FixFiberStokes::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const int j = list[i];
    if (comm_mode == COMM_JTYPE) buf[m++] = jtype[j];
    else
      for (int k = 0; k < 6; k++) buf[m++] = commvec[j][k];
  }
  return m;
}

void FixFiberStokes::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    if (comm_mode == COMM_JTYPE) jtype[i] = buf[m++];
    else
      for (int k = 0; k < 6; k++) commvec[i][k] = buf[m++];
  }
}

// the reverse comm carries the joint types only (update_joint_types)
int FixFiberStokes::pack_reverse_comm(int n, int first, double *buf)
{
  for (int i = first; i < first + n; i++) buf[i - first] = jtype[i];
  return n;
}

void FixFiberStokes::unpack_reverse_comm(int n, int *list, double *buf)
{
  for (int i = 0; i < n; i++) jtype[list[i]] = std::max(jtype[list[i]], buf[i]);
}

double FixFiberStokes::memory_usage()
{
  return (13.0 + (contact_implicit ? 54.0 : 0.0)) * nmax * sizeof(double) +
      (gseg.capacity() + gret.capacity() + gin.capacity() + gout.capacity()) * sizeof(double);
}

// the gather's traffic per step of the run (setup included), in the log
void FixFiberStokes::post_run()
{
  const double steps = std::max(gather_steps, 1.0);
  const double mine[4] = {gather.messages / steps, 8.0 * gather.doubles / steps, gather_sent / steps,
                          gather_solved / steps};
  double sum[4], most[4];
  MPI_Allreduce(mine, sum, 4, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(mine, most, 4, MPI_DOUBLE, MPI_MAX, world);
  gather.messages = gather.doubles = gather_steps = gather_sent = gather_solved = 0.0;
  const int np = comm->nprocs;
  if (comm->me == 0 && np > 1)
    utils::logmesg(lmp, "fix fiber/stokes: fiber gather per step and rank: {:.4g} messages, {:.4g} bytes, "
                   "{:.4g} segments sent to the ranks solving their fibers, {:.4g} fibers solved (max {:.4g}, "
                   "{:.4g}, {:.4g}, {:.4g})\n",
                   sum[0] / np, sum[1] / np, sum[2] / np, sum[3] / np, most[0], most[1], most[2], most[3]);
  if (comm->me == 0 && contact_implicit)
    utils::logmesg(lmp, "fix fiber/stokes: implicit contacts: {} of {} steps since the fix was defined fell back "
                   "to the linearly implicit step (frictional contacts stuck)\n", cg_fallbacks, cg_solves);
}
