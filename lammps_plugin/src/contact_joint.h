/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* The share of a contact near a joint (docs/model.md section 5.1).  Segments
   u and w meet at a joint J and both are near a partner v.  su (sw) is the
   position, measured from J into u (into w), of the point of u's axis line,
   continued through J, closest to v's axis: negative when that point lies
   beyond J (u's own closest point is then clamped at J).  D = su + sw tells
   the shape: D = 0 on a straight joint (one line, one foot), D < 0 at a
   convex corner (one contact at J), D > 0 on the concave side (a foot on each
   leg, D apart).  u keeps the share
       D <= tol:  1 if su > sw, 0 if su < sw (the other pair is the same
                  contact, nearer its own segment), a tie (both at J) to the
                  lower ID;
       D > tol:   rho + (1 - rho) clamp(su / D, 0, 1),  rho = ramp((D - tol) / ell),
   ramp(x) = 3x^2 - 2x^3 on [0, 1].  Feet further apart than ell (the fiber
   radius) are two contacts (rho = 1); closer feet merge into one contact
   passed from leg to leg in proportion to their positions (the shares add up
   to 1 + rho).  The share is continuous in su and sw except at the tie and at
   D = tol, where both pairs are the same contact at J (to tol). */
#ifndef FIBERLMP_CONTACT_JOINT_H
#define FIBERLMP_CONTACT_JOINT_H

namespace ContactJoint {

inline double share(double su, double sw, double tol, double ell, bool u_lower)
{
  const double d = su + sw;
  if (d <= tol) {
    if (su > sw + tol) return 1.0;
    if (su < sw - tol) return 0.0;
    return u_lower ? 1.0 : 0.0;
  }
  const double x = (d - tol) / ell;
  const double rho = x >= 1.0 ? 1.0 : x * x * (3.0 - 2.0 * x);
  const double chi = su <= 0.0 ? 0.0 : (su >= d ? 1.0 : su / d);
  return rho + (1.0 - rho) * chi;
}

}    // namespace ContactJoint

#endif
