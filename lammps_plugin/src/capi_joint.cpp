/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* C entry point to the share of a contact near a joint (contact_joint.h), as
   pair fiber/contact weights it, for tests and the driver's contact count. */
#include "contact_joint.h"

extern "C" {

double fibercore_joint_share(double su, double sw, double tol, double ell, int u_lower)
{
  return ContactJoint::share(su, sw, tol, ell, u_lower != 0);
}
}
