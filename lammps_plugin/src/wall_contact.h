/* Contact of a spherocylinder segment with a plane wall (screen, piston,
   fixed plane), with the normal law of the segment contacts on the
   segment-plane gap.  Segment: centre x, unit axis p, cylinder half-length
   l, radius b.  Plane {y : n.y = c}, unit normal n pointing to the side the
   fibers are on.  The axis point nearest the plane is one of the ends
   s = +-l, so the segment-plane gap is the smaller of the two end gaps
       h(s) = n.x - c + s n.p - b,
   the gaps of the two hemispherical caps.  Each cap is a contact of its own
   (force F(h) n at x + s p, energy U(h)): for a tilted segment the far cap
   is out of reach or exponentially weaker, while a segment lying flat
   touches with both caps, as a line contact does, and its torque turns
   smoothly through the flat state instead of flipping between the ends.
   Force and torque are -dU/dx and -dU/dtheta of U(h(-l)) + U(h(+l)). */
#ifndef FIBERLMP_WALL_CONTACT_H
#define FIBERLMP_WALL_CONTACT_H

#include "contact_normal.h"

namespace WallContact {

inline double cap_gap(const double x[3], const double p[3], double s, double b, const double n[3], double c)
{
  return n[0] * (x[0] + s * p[0]) + n[1] * (x[1] + s * p[1]) + n[2] * (x[2] + s * p[2]) - c - b;
}

// the segment-plane gap: the nearer cap's
inline double plane_gap(const double x[3], const double p[3], double l, double b, const double n[3], double c)
{
  const double lo = cap_gap(x, p, -l, b, n, c), hi = cap_gap(x, p, l, b, n, c);
  return lo < hi ? lo : hi;
}

/* Normal force of the cap at s (arm s p) for gap h: adds the force to f and
   its torque about the centre to t; returns the force magnitude (0 beyond
   the cutoff). */
inline double add_cap_force(const ContactNormal::Exponential &law, double h, double s, const double p[3],
                            const double n[3], double f[3], double t[3])
{
  if (!law.active(h)) return 0.0;
  const double fn = law.force(h);
  const double arm[3] = {s * p[0], s * p[1], s * p[2]};
  f[0] += fn * n[0], f[1] += fn * n[1], f[2] += fn * n[2];
  t[0] += fn * (arm[1] * n[2] - arm[2] * n[1]);
  t[1] += fn * (arm[2] * n[0] - arm[0] * n[2]);
  t[2] += fn * (arm[0] * n[1] - arm[1] * n[0]);
  return fn;
}

/* Implicit form of the cap at s (gap h): over a step dt the gap grows by dt
   (J.(v, omega) - w), J = (n, s p x n) and w the wall's velocity along n, so
   the end-of-step force F(h) - k (J.(v, omega) - w) J with k = dt a F(h)
   (-dF/dh = a F).  Adds k J J^T to the 6x6 stiffness K; returns k (0 beyond
   the cutoff). */
inline double add_cap_stiffness(const ContactNormal::Exponential &law, double h, double s, const double p[3],
                                const double n[3], double dt, double K[6][6])
{
  if (!law.active(h)) return 0.0;
  const double k = dt * law.a * law.force(h);
  const double J[6] = {n[0], n[1], n[2], s * (p[1] * n[2] - p[2] * n[1]), s * (p[2] * n[0] - p[0] * n[2]),
                       s * (p[0] * n[1] - p[1] * n[0])};
  for (int r = 0; r < 6; r++)
    for (int c = 0; c < 6; c++) K[r][c] += k * J[r] * J[c];
  return k;
}

/* Implicit form of a sticking friction spring kt at the cap s: its force
   grows over the step by -dt kt P (v + omega x s p), P = I - n n the
   tangential projection, i.e. by -dt kt J_t V with J_t = P (I, -[s p]x).
   Adds dt kt J_t^T J_t to K. */
inline void add_cap_spring_stiffness(double kt, double s, const double p[3], const double n[3], double dt,
                                     double K[6][6])
{
  const double arm[3] = {s * p[0], s * p[1], s * p[2]};
  for (int r = 0; r < 3; r++) {
    double P[3], J[6];
    for (int c = 0; c < 3; c++) P[c] = (r == c) - n[r] * n[c];
    // row r of J_t: (P_r, -(P [arm]x)_r) = (P_r, arm x P_r)
    J[0] = P[0], J[1] = P[1], J[2] = P[2];
    J[3] = arm[1] * P[2] - arm[2] * P[1];
    J[4] = arm[2] * P[0] - arm[0] * P[2];
    J[5] = arm[0] * P[1] - arm[1] * P[0];
    for (int a = 0; a < 6; a++)
      for (int b = 0; b < 6; b++) K[a][b] += dt * kt * J[a] * J[b];
  }
}

}    // namespace WallContact

#endif
