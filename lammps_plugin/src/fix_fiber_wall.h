/* fix fiber/wall: a plane wall (screen, fixed plane or piston) acting on
   fiber segments with the contact law of the segment contacts on the
   segment-plane gap, with optional Coulomb friction.  A piston moves
   inertialessly under its load against the segments' forces and its
   velocity is the plug flow that fix fiber/stokes adds.
   See doc/fix_fiber_wall.md. */
#ifndef FIBERLMP_FIX_FIBER_WALL_H
#define FIBERLMP_FIX_FIBER_WALL_H

#include "fix_peratom_state.h"

#include "contact_normal.h"
#include "contact_tangential.h"
#include "fiber_chain_solve.h"

namespace LAMMPS_NS {

class FixFiberWall : public FixPerAtomState {
 public:
  FixFiberWall(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void initial_integrate(int) override;
  void post_force(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void *extract(const char *, int &) override;

  void write_restart(FILE *) override;
  void restart(char *) override;
  void set_arrays(int) override;

  // implicit yes: fix fiber/stokes gathers each segment's code from its owner
  // (owned atom i) to the rank solving its fiber, and asks there for the
  // stiffness of this wall's caps on the segment g (in that rank's frame),
  // which enters the fiber's banded step (docs/model.md 7.4)
  bool implicit_contacts() const { return implicit; }
  double segment_code(int i) const;
  void couple(double code, FiberChain::Segment &g, double dt);
  // after each solve of fix fiber/stokes: the springs' end-of-step stretch from the solved velocities
  void settle_springs();

 private:
  // per atom and cap (s = -l, +l): tangential spring xi (3), stick flag, 1 while in
  // contact, and (implicit) the stretch the last solve ended its step with (3), which
  // the next step starts from
  static constexpr int NCAP = 8, NHIST = 2 * NCAP;
  int dim, side;       // plane normal to axis dim; side +1: fibers above (lo face), -1: below
  double coord;        // plane position along dim
  ContactNormal::Exponential normal;
  ContactTangential::Coulomb tangential;
  int piston, implicit;
  double load, drag;   // piston: load along the inward normal, drag coefficient
  // implicit piston: its group's drag along n, summed by couple() in the
  // last solve (local) and over ranks, the bound of the fibers' share in the
  // piston's Schur complement
  double drag_local, drag_fibers;
  bool drag_summed;
  double speed;        // plane velocity along the inward normal
  double flow[3];      // plug flow offered to fix fiber/stokes (the piston's velocity)
  double sums[3];      // normal force of the segments, caps in contact, energy
  int hl_index;
  const class FixFiberStokes *stokes;    // for the segments' weight

  void update_speed(bool advance);
  void cap_slip_velocity(int i, const double arm[3], const double n[3], double wall_speed, double vrel[3]) const;
  static void reset_cap(double *);
  void inward_normal(double n[3]) const;
  // f(i, p, s, state of the cap) for both caps (s = -l, +l) of each owned segment of the group
  template <class F> void each_cap(F &&f);
};

}    // namespace LAMMPS_NS

#endif
