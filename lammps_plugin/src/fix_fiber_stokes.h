/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* fix fiber/stokes: inertialess free-draining dynamics of fibers made of
   spheroidal segments joined by exact ball-and-socket constraints, in the
   linear flow of the box deformation.  See doc/fix_fiber_stokes.md. */
#ifndef FIBERLMP_FIX_FIBER_STOKES_H
#define FIBERLMP_FIX_FIBER_STOKES_H

#include "fix.h"

#include "fiber_chain_solve.h"
#include "fiber_drag.h"
#include "fiber_gather.h"
#include "pair_fiber_contact.h"

#include <vector>

namespace LAMMPS_NS {

class FixFiberStokes : public Fix {
 public:
  FixFiberStokes(class LAMMPS *, int, char **);
  ~FixFiberStokes() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_integrate() override;
  void end_of_step() override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void post_run() override;

  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;
  double compute_scalar() override;
  double compute_vector(int) override;

  // particle stress sum (xx yy zz xy xz yz) of the fibers: hydrodynamic
  // stresslets plus the moments of segment forces about fiber centres
  void particle_stress_sum(double s[6]) const;
  double viscosity() const { return eta; }
  double semiaxis() const { return a_over_l; }    // a / l of the segment spheroids
  // weight less buoyancy of local atom i (keyword gravity), which the solve adds to atom->f
  void body_force(int i, double fb[3]) const;
  void velocity_gradient(double g[3][3]) const;

 private:
  void start_without_setup();
  double eta, a_over_l;
  FiberDrag::Model drag_model = FiberDrag::SEGMENT;    // keyword drag
  int implicit, order;
  double uniform_flow[3];
  // uniform flows offered by other fixes (Fix::extract "fiber_flow", e.g. a
  // fiber/wall piston's plug flow), collected at init
  std::vector<const double *> flow_sources;
  // fix fiber/wall with 'implicit yes': their caps' stiffness enters each fiber's step (solve_one)
  std::vector<class FixFiberWall *> stiff_walls;
  // fix fiber/grip with 'implicit yes': its points pinned in each fiber's step (solve_one),
  // its pin forces (finish_one) per slot in gpin, returned to the owners
  class FixFiberGrip *pin_grip = nullptr;
  std::vector<double> gpin;
  int gather_fields() const;
  int gravity_flag;
  double gravity[3], drho;
  int frozen_bit;
  int hl_index;
  int qprop[4];    // d_qw d_qx d_qy d_qz of the data file
  class BondFiber *fiber_bond = nullptr;    // bond_style fiber, alone or a hybrid sub-style
  class PairFiberContact *contact_pair = nullptr;    // pair_style fiber/contact, if any
  // input checks of setup (fiber_checks.h) and the per-step runaway and
  // contact-image checks
  int first_setup = 1;
  // fix deform styles whose box this fix brings forward to the current step
  // (post_integrate); the run (first, last step) of the last setup, which
  // tells a run without setup ('run N pre no')
  std::vector<Fix *> deform_fixes;
  bigint setup_begin = -1, setup_end = -1;
  void check_ghost_properties();
  void check_whole_fibers();
  void check_joints_closed();
  void check_contacts_at_start();
  void check_motion();
  void check_partner_images();

  // fibers: molecule ID -> first atom ID and segment count
  std::vector<tagint> mol_first;
  std::vector<int> mol_count;
  std::vector<double> mol_length;    // sum of 2 hl per fiber

  int nmax;
  double **move;     // per atom: displacement and rotation of the step, v relative to the flow, omega
  double *jtype;     // per atom: bond type of the joint to the next segment
  void body_force(double b, double hl, double fb[3]) const;
  int comm_mode;
  double stress_local[6];

  // the fibers this rank solves, each with its step (factors kept for the
  // implicit contact iterations); buffers reused from step to step
  struct FiberWork {
    tagint mol;
    FiberChain::Step step;
    std::vector<FiberChain::Segment> seg;
    std::vector<int> idx;    // slot of each segment in the gather (fiber_gather.h)
    std::vector<double> load, resp;    // apply_mobility's loads (forces, then torques) and response
  };
  // each fiber is solved by the owner of its first segment, which the owners of its
  // other segments send their data (fiber_gather.h): no fiber-length ghost shell
  FiberGather gather;
  // steps solved, segments sent and fibers solved since the gather's statistics were
  // reported (post_run)
  double gather_steps = 0.0, gather_sent = 0.0, gather_solved = 0.0;
  // the fibers solved here: IDs, and the slots of fiber w at fiber_first[w] ... [w + 1]
  std::vector<tagint> fiber_mol;
  std::vector<int> fiber_slots, fiber_first;
  // the fibers solved here, all, and in the parts apply_mobility answers around the
  // gather's messages: [1] with segments of other ranks, [0] and [2] the others' halves
  std::vector<int> fiber_all, fiber_part[3];
  std::vector<double> gseg, gret, gin, gout;       // per slot: solve input, moves, vectors
  struct SlotRows {    // a per-atom 6-vector gathered to the slots, indexed like atom arrays
    std::vector<double> buf;
    std::vector<double *> rows;
  } slot_x, slot_load;
  // comm_vec's forward exchange: ghosts' owners (rank), the owned source of each copy sent
  FiberGather ghost_copies;
  std::vector<int> ghost_src;
  std::vector<double> gvec;
  void plan_gather();
  void plan_ghosts();
  double **at_slots(double **a, SlotRows &s);
  void to_owned(double **a, bool started = false);
  FiberChain::Flow flow;
  std::vector<FiberWork> work;
  int nwork;
  std::vector<double> hess;    // joint Hessians of the fiber being set up, 9 per joint

  // implicit contacts: the contact forces at the end of the step, linearized
  // (pair fiber/contact's links), solved for with the fibers' velocities by
  // BiCGStab preconditioned by each fiber's own solve
  int contact_implicit, cg_maxiter, cg_maxpass, cg_iterations;
  // f_ID[1..NSTAT] of the last step (all ranks): Krylov iterations, passes, sliding
  // links, sticking links beyond mu_s F_N, links held sticking beyond mu_k F_N after
  // sliding at the start of the step, linearly implicit (1) or not (0); the linearly
  // implicit steps since the fix was defined
  static constexpr int NSTAT = 7;
  double cg_stats[NSTAT] = {};
  // steps since the fix was defined: linearly implicit (Newton or a pass's linear solve
  // failed), all
  bigint cg_fallbacks = 0, cg_solves = 0;
  std::vector<PairFiberContact::Link> start_links;      // the links as the pair made them this step
  std::vector<double> slip_ratio;                       // per link: r of link_force (kt's share across a slip)
  std::vector<double> link_df;                          // per link: its force in contact_stiffness (3)
  double cg_tol;
  double **kry[9];              // per atom, 6 each: the Krylov vectors, V0
  double **commvec;                                    // the array COMM_VEC sends

  void build_fiber_table();
  void check_ghost_cutoff();
  void update_joint_types();
  void solve_fibers();
  void unwrap_next(const double xprev[3], const double rprev[3], const double xj[3], double r[3]) const;
  bool solve_one(FiberWork &, tagint mol, const int *slots);
  void blew_up(tagint mol);
  template <class Take, class Answer> void in_groups(const std::vector<int> &fibers, Take take, Answer answer);
  void finish_one(FiberWork &);
  void link_contacts();
  void solve_contacts_implicit();
  void relinearize(double **x, bool jam, double ftol);
  void settle_links(double **x, double fscale, int passes, bool linear);
  void tally_increment_virial(double **x);
  enum { KRYLOV_CONVERGED, KRYLOV_MAXITER, KRYLOV_BREAKDOWN };
  int bicgstab(double &rr, double inner);
  void apply_A(double **in, double **out, double **const *with, int nd, double *d);
  void contact_stiffness(double **p, double **out, bool with_flow, double scale, bool send = false);
  void apply_mobility(double **r, double **out);
  void respond(const int *group, int ng, bool moving);
  void comm_vec(double **a);
  void comm_vec_start(double **a);
  void comm_vec_finish(double **a);
  void grow_move();
};

}    // namespace LAMMPS_NS

#endif
