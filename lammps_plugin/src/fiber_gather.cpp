/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

#include "fiber_gather.h"

#include <unordered_map>

using namespace LAMMPS_NS;

static constexpr int GATHER_TAG = 7411;

FiberGather::FiberGather(MPI_Comm w) : world(w)
{
  MPI_Comm_rank(world, &me);
  MPI_Comm_size(world, &nprocs);
}

// records of tagint pairs to the ranks of dest (one per record); returns the records received
static std::vector<tagint> alltoall_pairs(MPI_Comm world, int nprocs, const std::vector<int> &to,
                                          const std::vector<tagint> &rec)
{
  std::vector<int> scount(nprocs, 0), rcount(nprocs), sdisp(nprocs), rdisp(nprocs);
  for (int p : to) scount[p] += 2;
  MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, world);
  int ns = 0, nr = 0;
  for (int p = 0; p < nprocs; p++) sdisp[p] = ns, ns += scount[p], rdisp[p] = nr, nr += rcount[p];
  std::vector<tagint> sbuf(ns), rbuf(nr);
  std::vector<int> fill(sdisp);
  for (size_t r = 0; r < to.size(); r++) {
    sbuf[fill[to[r]]++] = rec[2 * r];
    sbuf[fill[to[r]]++] = rec[2 * r + 1];
  }
  MPI_Alltoallv(sbuf.data(), scount.data(), sdisp.data(), MPI_LMP_TAGINT, rbuf.data(), rcount.data(),
                rdisp.data(), MPI_LMP_TAGINT, world);
  return rbuf;
}

void FiberGather::plan(int n, const tagint *mol, const char *head, const char *active)
{
  dest.assign(n, -1);
  if (nprocs == 1) {
    for (int i = 0; i < n; i++)
      if (active[i]) dest[i] = 0;
  } else {
    // which rank owns each fiber's head: a rendezvous at rank mol % nprocs, one
    // request per fiber held here, answered for the fibers whose head is elsewhere
    std::unordered_map<tagint, int> held;    // fiber -> solving rank (-1: not known yet)
    for (int i = 0; i < n; i++) {
      if (!active[i]) continue;
      auto it = held.emplace(mol[i], -1).first;
      if (head[i]) it->second = me;
    }
    std::vector<int> to;
    std::vector<tagint> rec;
    for (const auto &h : held) {
      to.push_back(static_cast<int>(h.first % nprocs));
      rec.push_back(h.first);
      rec.push_back(2 * static_cast<tagint>(me) + (h.second == me));
    }
    const std::vector<tagint> req = alltoall_pairs(world, nprocs, to, rec);
    std::unordered_map<tagint, tagint> owner;
    for (size_t r = 0; r < req.size(); r += 2)
      if (req[r + 1] & 1) owner[req[r]] = req[r + 1] / 2;
    to.clear();
    rec.clear();
    for (size_t r = 0; r < req.size(); r += 2) {
      if (req[r + 1] & 1) continue;
      const auto it = owner.find(req[r]);
      to.push_back(static_cast<int>(req[r + 1] / 2));
      rec.push_back(req[r]);
      rec.push_back(it == owner.end() ? -1 : it->second);
    }
    const std::vector<tagint> ans = alltoall_pairs(world, nprocs, to, rec);
    for (size_t r = 0; r < ans.size(); r += 2) held[ans[r]] = static_cast<int>(ans[r + 1]);
    for (int i = 0; i < n; i++)
      if (active[i]) dest[i] = held[mol[i]];
  }
  plan(dest);
}

void FiberGather::plan(const std::vector<int> &to)
{
  if (&to != &dest) dest = to;
  const int n = static_cast<int>(dest.size());
  // own atoms first, then the others by solving rank, each in index order
  order.clear();
  for (int i = 0; i < n; i++)
    if (dest[i] == me) order.push_back(i);
  nself = static_cast<int>(order.size());
  std::vector<int> count(nprocs, 0), rcount(nprocs, 0);
  for (int i = 0; i < n; i++)
    if (dest[i] >= 0 && dest[i] != me) count[dest[i]]++;
  std::vector<int> start(nprocs);
  int pos = nself;
  for (int p = 0; p < nprocs; p++) start[p] = pos, pos += count[p];
  order.resize(pos);
  std::vector<int> fill(start);
  for (int i = 0; i < n; i++)
    if (dest[i] >= 0 && dest[i] != me) order[fill[dest[i]]++] = i;
  sendproc.clear(), sendfirst.clear(), sendcount.clear();
  recvproc.clear(), recvfirst.clear(), recvcount.clear();
  for (int p = 0; p < nprocs; p++)
    if (count[p]) sendproc.push_back(p), sendfirst.push_back(start[p]), sendcount.push_back(count[p]);
  if (nprocs > 1) MPI_Alltoall(count.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, world);
  nslot_ = nself;
  for (int p = 0; p < nprocs; p++)
    if (rcount[p]) recvproc.push_back(p), recvfirst.push_back(nslot_), recvcount.push_back(rcount[p]), nslot_ += rcount[p];
  req.resize(sendproc.size() + recvproc.size());
}

void FiberGather::post(int width, double *other, double *slots, bool reverse)
{
  const size_t w = width;
  nreq = 0;
  // forward: own order -> slots; reverse: slots -> own order
  for (size_t q = 0; q < recvproc.size(); q++) {
    double *b = slots + w * recvfirst[q];
    const int c = width * recvcount[q];
    if (reverse) {
      MPI_Isend(b, c, MPI_DOUBLE, recvproc[q], GATHER_TAG, world, &req[nreq++]);
      messages += 1.0, doubles += c;
    } else MPI_Irecv(b, c, MPI_DOUBLE, recvproc[q], GATHER_TAG, world, &req[nreq++]);
  }
  for (size_t p = 0; p < sendproc.size(); p++) {
    double *b = other + w * (sendfirst[p] - nself);
    const int c = width * sendcount[p];
    if (reverse) MPI_Irecv(b, c, MPI_DOUBLE, sendproc[p], GATHER_TAG, world, &req[nreq++]);
    else {
      MPI_Isend(b, c, MPI_DOUBLE, sendproc[p], GATHER_TAG, world, &req[nreq++]);
      messages += 1.0, doubles += c;
    }
  }
}

void FiberGather::finish()
{
  if (nreq) MPI_Waitall(nreq, req.data(), MPI_STATUSES_IGNORE);
  nreq = 0;
}
