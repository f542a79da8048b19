/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* fix fiber/contact/history: per-atom store of the frictional contact
   history of pair fiber/contact, created by the pair style (ID
   FIBER_CONTACT_HISTORY).  Each owned segment keeps, for every partner it
   touches, the partner's atom ID and the history of the pair in canonical
   orientation (lower atom ID first), so both owners of a pair hold the same
   values.  Keyed by atom IDs, the store survives neighbor rebuilds; it moves
   with its atom between ranks and is written to restart files.  On several
   ranks forward_ghosts() copies it to the ghost atoms, where a contact that
   crosses a joint finds the history it continues (docs/model.md section 5.3).
   See doc/pair_fiber_contact.md. */
#ifndef FIBERLMP_FIX_FIBER_CONTACT_HISTORY_H
#define FIBERLMP_FIX_FIBER_CONTACT_HISTORY_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixFiberContactHistory : public Fix {
 public:
  // spring elongation xi (3), state (1 = stick, 0 = slip), and with implicit contacts
  // the elongation the last solve ended its step with (3) and whether it is set
  static constexpr int NVALUES = 8;
  struct Entry {
    tagint partner;
    double value[NVALUES];
  };

  FixFiberContactHistory(class LAMMPS *, int, char **);
  ~FixFiberContactHistory() override;
  int setmask() override { return 0; }

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

  // contacts of local atom i, rewritten by the pair style every step; of
  // ghost atom i after forward_ghosts()
  std::vector<std::vector<Entry>> store;
  // keep Comm::exchange buffers large enough for the longest list
  void update_maxexchange();
  // copies the owners' stores to the ghost atoms (collective; several ranks only)
  void forward_ghosts();
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;

 private:
  int pass;    // forward_ghosts sends the entries in passes of CHUNK (fixed comm buffers)
  int pack_entries(int, double *) const;
  int unpack_entries(int, const double *);
};

}    // namespace LAMMPS_NS

#endif
