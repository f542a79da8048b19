/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* Mathematical constants in LAMMPS's MathConst namespace.  The PyPI lammps
   wheel ships no math_const.h, so the plugin defines the few it uses here;
   the LAMMPS-free kernels use them too.  Should the plugin ever be built
   inside a LAMMPS source tree, include math_const.h instead. */
#ifndef FIBERLMP_FIBER_MATH_CONST_H
#define FIBERLMP_FIBER_MATH_CONST_H

namespace LAMMPS_NS {
namespace MathConst {
  static constexpr double MY_PI = 3.14159265358979323846;    // pi
  static constexpr double MY_2PI = 6.28318530717958647692;   // 2pi
  static constexpr double MY_E = 2.71828182845904523536;     // e
}    // namespace MathConst
}    // namespace LAMMPS_NS

#endif
