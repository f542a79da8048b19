/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* Tangential contact law: Coulomb friction with static and kinetic
   coefficients mu_s >= mu_k, regularised by a tangential spring of
   stiffness kt.  History per contact: the spring elongation xi (3) and the
   state (1 = stick, 0 = slip).  Each step xi is first rotated into the
   current contact plane (length kept), then advanced by the tangential slip
   dt * v_t.  The trial force -kt xi is kept while it stays below the
   threshold of the state (mu_s F_N when sticking, mu_k F_N when sliding);
   beyond it the contact slides with |F_t| = mu_k F_N along the trial force
   and xi is shortened to match.  A sliding contact whose trial force falls
   to mu_k F_N or below has stopped slipping and sticks again. */
#ifndef FIBERLMP_CONTACT_TANGENTIAL_H
#define FIBERLMP_CONTACT_TANGENTIAL_H

#include <cmath>

namespace ContactTangential {

struct Coulomb {
  double kt, mu_s, mu_k;

  bool active() const { return mu_s > 0.0; }
  // the spring follows the slip over dt: the in-plane part of vrel
  static void add_slip(double xi[3], const double n[3], const double vrel[3], double dt)
  {
    const double vn = vrel[0] * n[0] + vrel[1] * n[1] + vrel[2] * n[2];
    for (int k = 0; k < 3; k++) xi[k] += dt * (vrel[k] - vn * n[k]);
  }

  /* xi, stick: history (in/out); n: unit contact normal; vrel: relative
     velocity of the contact points; advance = 0 only re-evaluates the force
     of the stored state (setup steps must not add slip twice, and a
     sliding contact stays sliding); fn: normal
     force; ft: the tangential force on the side whose slip vrel is. */
  void apply(double xi[3], double &stick, const double n[3], const double vrel[3], double dt,
             bool advance, double fn, double ft[3]) const
  {
    const double len2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
    const double xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
    for (int k = 0; k < 3; k++) xi[k] -= xn * n[k];
    const double plane2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
    if (plane2 > 0.0) {
      const double scale = std::sqrt(len2 / plane2);
      for (int k = 0; k < 3; k++) xi[k] *= scale;
    }
    if (advance) add_slip(xi, n, vrel, dt);
    for (int k = 0; k < 3; k++) ft[k] = -kt * xi[k];
    const double f = std::sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]);
    const double limit = (stick != 0.0 ? mu_s : mu_k) * fn;
    if (f <= limit) {
      // a re-evaluation keeps the state: a sliding contact's stored force is
      // mu_k F_N to round-off, and turning it to stick here would give it the
      // threshold mu_s at the next step (where a run is split would matter)
      if (advance) stick = 1.0;
      return;
    }
    stick = 0.0;
    const double slide = mu_k * fn / f;
    for (int k = 0; k < 3; k++) {
      ft[k] *= slide;
      xi[k] = -ft[k] / kt;
    }
  }
};

}    // namespace ContactTangential

#endif
