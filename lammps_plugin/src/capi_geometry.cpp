/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* C entry point to the contact geometry (libfibercore): the closest points
   of two segment axes and the surface gap, exactly as pair fiber/contact
   computes them, for tests and for the driver's overlap checks. */
#include "fiber_geometry.h"

extern "C" {

/* Gap |D| - (bi + bj) of segments (centre x, unit axis p, half-length l,
   radius b); writes the closest points of the axes into ci and cj.  The
   centres are taken as given: pass the minimum image of xj. */
double fibercore_segment_gap(const double xi[3], const double pi[3], double li, double bi,
                             const double xj[3], const double pj[3], double lj, double bj,
                             double ci[3], double cj[3])
{
  const double r[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
  const auto c = FiberGeometry::closest_points(r, pi, li, pj, lj);
  for (int k = 0; k < 3; k++) {
    ci[k] = xi[k] + c.s * pi[k];
    cj[k] = xj[k] + c.t * pj[k];
  }
  return c.dist - (bi + bj);
}

/* 1 if the pair's early rejection (FiberGeometry::farther_than) finds the
   axes farther apart than d, else 0. */
int fibercore_segments_farther_than(const double xi[3], const double pi[3], double li, const double xj[3],
                                    const double pj[3], double lj, double d)
{
  const double r[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
  return FiberGeometry::farther_than(r, pi, li, pj, lj, d) ? 1 : 0;
}
}
