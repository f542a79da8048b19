/* C entry point to the segment-plane contact (libfibercore), exactly as fix
   fiber/wall evaluates it (without friction), for tests. */
#include "wall_contact.h"

#include <initializer_list>

extern "C" {

/* Segment (centre x, unit axis p, half-length l, radius b) against the plane
   n.y = c (fibers on the side of n) with the law F0 exp(-a h), h < h_cut, on
   both caps: returns the energy; writes the segment-plane gap, the force on
   the segment and its torque about the centre. */
double fibercore_wall_contact(const double x[3], const double p[3], double l, double b, const double n[3],
                              double c, double F0, double a, double hcut, double *gap, double f[3], double t[3])
{
  const ContactNormal::Exponential law{F0, a, hcut};
  for (int k = 0; k < 3; k++) f[k] = t[k] = 0.0;
  double energy = 0.0;
  for (const double s : {-l, l}) {
    const double h = WallContact::cap_gap(x, p, s, b, n, c);
    if (WallContact::add_cap_force(law, h, s, p, n, f, t) > 0.0) energy += law.energy(h);
  }
  *gap = WallContact::plane_gap(x, p, l, b, n, c);
  return energy;
}

/* The implicit form of the same contact over a step dt: writes the 6x6
   stiffness K (row-major, in (v, omega)) of both caps; returns the sum of
   their k = dt a F. */
double fibercore_wall_stiffness(const double x[3], const double p[3], double l, double b, const double n[3],
                                double c, double F0, double a, double hcut, double dt, double *K)
{
  const ContactNormal::Exponential law{F0, a, hcut};
  double k6[6][6] = {};
  double k = 0.0;
  for (const double s : {-l, l})
    k += WallContact::add_cap_stiffness(law, WallContact::cap_gap(x, p, s, b, n, c), s, p, n, dt, k6);
  for (int r = 0; r < 36; r++) K[r] = k6[r / 6][r % 6];
  return k;
}
}
