/* fix fiber/grip: grips for a tensile test.  The segments whose axes cross
   the planes x = X1 and x = X2 when the fix first runs are gripped at their
   crossing points, which are then driven at -u_p and +u_p along x (by a
   force, or pinned in fix fiber/stokes's step with implicit yes); the fix
   reports the force needed.  See doc/fix_fiber_grip.md. */
#ifndef FIBERLMP_FIX_FIBER_GRIP_H
#define FIBERLMP_FIX_FIBER_GRIP_H

#include "fix_peratom_state.h"

#include "fiber_chain_solve.h"

namespace LAMMPS_NS {

class FixFiberGrip : public FixPerAtomState {
 public:
  FixFiberGrip(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void initial_integrate(int) override;
  void post_force(int) override;
  double compute_vector(int) override;

  void write_restart(FILE *) override;
  void restart(char *) override;
  void set_arrays(int) override;

  // implicit yes: fix fiber/stokes gathers each segment's pin from its owner
  // (owned atom i: NPIN values) to the rank solving its fiber, pins the point
  // in the fiber's banded step (FiberChain::Segment::pinned) and hands each
  // owner its pin force back (the forces of one solve: clear, then add)
  static constexpr int NPIN = 5;
  bool implicit_pins() const { return implicit; }
  void pin_fields(int i, double *b) const;
  static void set_pin(const double *b, FiberChain::Segment &g);
  void clear_pin_forces();
  void add_pin_force(int i, const double F[3]);

 private:
  // per atom: grip side (-1, 0, +1), axial coordinate of the gripped point,
  // the point's position when gripped (3)
  static constexpr int NGRIP = 5;
  int dim;
  double plane[2];    // the planes' positions along dim when gripped
  double speed;       // u_p
  double disp;        // distance each grip has moved
  int gripped;        // 1 once the crossing segments are known
  int implicit;       // the points pinned in fix fiber/stokes's step, not driven by a force
  double eta, a_over_l;
  int hl_index;
  // force of the + grips along dim, of the - grips, their segment counts: this rank's,
  // and over all ranks once asked for (compute_vector)
  double local[4], sums[4];
  bool summed;

  void find_crossing();
  void refuse_fibers_at_both_planes();
  void point_velocity(int i, double p[3], double d[3], double w[3]) const;
};

}    // namespace LAMMPS_NS

#endif
