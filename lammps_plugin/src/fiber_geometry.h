/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* Closest approach of two segment axes (the cylinder axes of spherocylinder
   segments).  Segment i: centre xi, unit axis pi, half-length li; the axis is
   xi + s pi, s in [-li, li]; segment j likewise with t.  With r = xi - xj,
   f(s, t) = |r + s pi - t pj|^2 is a convex quadratic on the box
   [-li, li] x [-lj, lj], so its minimum is the interior critical point (if
   inside) or the minimum on one of the four edges, each a clamped 1-D
   vertex.  All five are feasible, so taking the least is exact; only the
   interior point divides by the small |pi x pj|^2 of nearly parallel axes,
   and it is computed from compensated cross products.
   Parallel axes (to rounding) have a line of minimisers: the middle of the
   overlap of the two segments is taken (edge points, equal to rounding,
   do not displace it), so that the contact of parallel overlapping
   segments exerts no spurious torque. */
#ifndef FIBERLMP_FIBER_GEOMETRY_H
#define FIBERLMP_FIBER_GEOMETRY_H

#include <algorithm>
#include <cmath>

namespace FiberGeometry {

inline double clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

// a*b - c*d to about one rounding (Kahan's algorithm with fused multiply-add)
inline double diff_of_products(double a, double b, double c, double d)
{
  const double w = c * d;
  return std::fma(a, b, -w) - std::fma(c, d, -w);
}

inline void cross_accurate(const double a[3], const double b[3], double c[3])
{
  c[0] = diff_of_products(a[1], b[2], a[2], b[1]);
  c[1] = diff_of_products(a[2], b[0], a[0], b[2]);
  c[2] = diff_of_products(a[0], b[1], a[1], b[0]);
}

struct Closest {
  double s, t;    // axial coordinates of the closest points on i and j
  double d[3];    // (xi + s pi) - (xj + t pj)
  double dist;    // |d|
};

// r = xi - xj (the minimum-image separation of the centres)
inline Closest closest_points(const double r[3], const double pi[3], double li,
                              const double pj[3], double lj)
{
  const double c = pi[0] * pj[0] + pi[1] * pj[1] + pi[2] * pj[2];
  const double e = pi[0] * r[0] + pi[1] * r[1] + pi[2] * r[2];
  const double g = pj[0] * r[0] + pj[1] * r[1] + pj[2] * r[2];
  // pi x pj and r x p with fma-compensated products: for nearly parallel
  // axes the plain differences lose all digits of |pi x pj| ~ angle
  double n[3], rxi[3], rxj[3];
  cross_accurate(pi, pj, n);
  cross_accurate(r, pi, rxi);
  cross_accurate(r, pj, rxj);
  const double den = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];    // 1 - c^2
  // candidates compete on squared distance; one square root at the end
  Closest best;
  double best2 = INFINITY;
  double margin2 = 0.0;    // how much an edge point must beat the first candidate by
  auto consider = [&](double s, double t) {
    double d[3], d2 = 0.0;
    for (int k = 0; k < 3; k++) {
      d[k] = r[k] + s * pi[k] - t * pj[k];
      d2 += d[k] * d[k];
    }
    if (d2 < best2 - margin2) {
      best.s = s, best.t = t, best2 = d2;
      for (int k = 0; k < 3; k++) best.d[k] = d[k];
    }
  };
  // parallel to rounding: over the overlap f varies less than rounding of
  // the coordinates, and its middle is the symmetric choice
  const double scale = li + lj + std::fabs(e) + std::fabs(g);
  if (den * scale * scale < 1e-30 * (li + lj) * (li + lj)) {
    // s = -e + c t maps t in [-lj, lj] onto [-e - lj, -e + lj] for c = +-1
    const double lo = std::max(-li, -e - lj), hi = std::min(li, -e + lj);
    if (lo <= hi) {
      const double s = 0.5 * (lo + hi);
      consider(s, clamp(g + c * s, -lj, lj));
      margin2 = 1e-14 * scale * scale;    // edge points tie with it to rounding
    }
  } else {
    // lines' closest points; their separation is the common normal, taken
    // as n (r.n)/|n|^2 rather than from r + s pi - t pj, which cancels
    const double s = -(rxj[0] * n[0] + rxj[1] * n[1] + rxj[2] * n[2]) / den;
    const double t = -(rxi[0] * n[0] + rxi[1] * n[1] + rxi[2] * n[2]) / den;
    if (std::fabs(s) <= li && std::fabs(t) <= lj) {
      const double rn = (r[0] * n[0] + r[1] * n[1] + r[2] * n[2]) / den;
      best.s = s, best.t = t;
      for (int k = 0; k < 3; k++) best.d[k] = rn * n[k];
      best2 = rn * rn * den;
    }
  }
  for (const double s : {-li, li}) consider(s, clamp(g + c * s, -lj, lj));
  for (const double t : {-lj, lj}) consider(clamp(-e + c * t, -li, li), t);
  best.dist = std::sqrt(best2);
  return best;
}

/* True only if the axes are farther apart than d (r, p, l as in closest_points):
   a pair it accepts needs no closest_points, most neighbor pairs of a
   suspension are rejected here for a few flops.  Lower bounds of the axis
   distance: the distance of the two lines |r.(pi x pj)| / |pi x pj|, where
   the axes are not nearly parallel (|pi x pj|^2 > 1e-6: its rounding is then
   below 1e-12 relative), and the distance of one segment's centre from the
   other segment less its half-length.  The bounds must beat d by 1e-9
   relative, far beyond their rounding, so that no pair within d is lost. */
inline bool farther_than(const double r[3], const double pi[3], double li, const double pj[3], double lj,
                         double d)
{
  const double dm = d * (1.0 + 1e-9);
  const double n[3] = {pi[1] * pj[2] - pi[2] * pj[1], pi[2] * pj[0] - pi[0] * pj[2], pi[0] * pj[1] - pi[1] * pj[0]};
  const double nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
  const double rn = r[0] * n[0] + r[1] * n[1] + r[2] * n[2];
  if (nn > 1e-6 && rn * rn > dm * dm * nn) return true;
  // xj from segment i: (xi + s pi) - xj = r + s pi at s = clamp(-pi.r)
  const double s = clamp(-(pi[0] * r[0] + pi[1] * r[1] + pi[2] * r[2]), -li, li);
  const double q[3] = {r[0] + s * pi[0], r[1] + s * pi[1], r[2] + s * pi[2]};
  if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] > (dm + lj) * (dm + lj)) return true;
  const double t = clamp(pj[0] * r[0] + pj[1] * r[1] + pj[2] * r[2], -lj, lj);
  const double u[3] = {r[0] - t * pj[0], r[1] - t * pj[1], r[2] - t * pj[2]};
  return u[0] * u[0] + u[1] * u[1] + u[2] * u[2] > (dm + li) * (dm + li);
}

}    // namespace FiberGeometry

#endif
