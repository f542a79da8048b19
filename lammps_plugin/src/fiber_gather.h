/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* The fiber gather of fix fiber/stokes: each fiber is solved by one rank (the
   owner of its first segment); the owners of its other segments send their
   per-segment data there and get the results back.  The exchange plan (who
   sends which owned atom to whom, and where it lands on the solving rank, its
   "slot") holds from one reneighboring to the next, so each exchange is a
   point-to-point message to and from each partner rank only, no collective:
   the partners are the ranks whose fibers cross into this one, the
   neighbours of a domain decomposition.  A rank's own fibers' segments are
   copied, not sent.  One rank sends nothing.  The same plan, with ghost atoms as the
   items and their owners as destinations, sends owned values to every ghost copy in
   one round. */
#ifndef FIBERLMP_FIBER_GATHER_H
#define FIBERLMP_FIBER_GATHER_H

#include "lmptype.h"

#include <mpi.h>
#include <vector>

namespace LAMMPS_NS {

class FiberGather {
 public:
  explicit FiberGather(MPI_Comm world);

  /* The solving rank of each of the n owned atoms: the rank that owns the
     first segment of its fiber (head[i] set on that atom); -1 for atoms that
     are not sent.  One rendezvous exchange by fiber ID (a rank per fiber ID
     hashes the requests), then the plan: slots are the own atoms in order,
     then those of each source rank in rank order. */
  void plan(int n, const tagint *mol, const char *head, const char *active);
  // the plan for given destinations of the n items (-1: not sent)
  void plan(const std::vector<int> &dest);

  int nslot() const { return nslot_; }
  // owned atoms sent to other ranks (solved there)
  int nsent() const { return static_cast<int>(order.size()) - nself; }
  int solver(int i) const { return dest[i]; }
  // messages and doubles this rank sent since the last reset (the run's statistics)
  double messages = 0.0, doubles = 0.0;

  // owned atoms -> slots: pack(i, buf) writes width doubles of owned atom i
  // (own atoms straight into their slots, the others through the send buffer)
  template <class Pack> void gather(int width, Pack pack, std::vector<double> &slots)
  {
    gather_start(width, pack, slots);
    finish();
  }
  // gather in two parts: the own atoms' slots are filled on return, the others' after finish
  template <class Pack> void gather_start(int width, Pack pack, std::vector<double> &slots)
  {
    slots.resize(static_cast<size_t>(width) * nslot_);
    sbuf.resize(static_cast<size_t>(width) * (order.size() - nself));
    for (int p = 0; p < nself; p++) pack(order[p], &slots[width * p]);
    for (size_t p = nself; p < order.size(); p++) pack(order[p], &sbuf[width * (p - nself)]);
    post(width, sbuf.data(), slots.data(), false);
  }
  // slots -> owned atoms: unpack(i, buf) reads width doubles for owned atom i
  template <class Unpack> void scatter(int width, const std::vector<double> &slots, Unpack unpack)
  {
    scatter_start(width, slots);
    scatter_finish(width, slots, unpack);
  }
  // scatter in two parts: the other ranks' slots are sent on start (and must not change
  // until finish), the own ones read on finish
  void scatter_start(int width, const std::vector<double> &slots)
  {
    sbuf.resize(static_cast<size_t>(width) * (order.size() - nself));
    post(width, sbuf.data(), const_cast<double *>(slots.data()), true);
  }
  template <class Unpack> void scatter_finish(int width, const std::vector<double> &slots, Unpack unpack)
  {
    for (int p = 0; p < nself; p++) unpack(order[p], &slots[width * p]);
    finish();
    for (size_t p = nself; p < order.size(); p++) unpack(order[p], &sbuf[width * (p - nself)]);
  }
  // waits for the messages of gather_start (or scatter_start)
  void finish();
  // slots of own atoms: 0 ... nown() - 1 (the other ranks' follow)
  int nown() const { return nself; }

 private:
  MPI_Comm world;
  int me, nprocs;
  std::vector<int> dest;     // per owned atom: solving rank or -1
  std::vector<int> order;    // owned atoms grouped by solving rank: self first, then by rank
  int nself = 0, nslot_ = 0;
  // partners (not this rank): rank, first position and count, in order and in slots
  std::vector<int> sendproc, sendfirst, sendcount, recvproc, recvfirst, recvcount;
  std::vector<double> sbuf;
  std::vector<MPI_Request> req;
  int nreq = 0;
  // the other ranks' part: send buffer (owned order, own atoms left out) <-> slots
  // (reverse: slots -> send buffer), posted; finish waits for it
  void post(int width, double *other, double *slots, bool reverse);
};

}    // namespace LAMMPS_NS

#endif
