/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

#include "fix_fiber_contact_history.h"

#include "atom.h"
#include "comm.h"
#include "error.h"

#include <algorithm>

using namespace LAMMPS_NS;

static constexpr int PER_ENTRY = 1 + FixFiberContactHistory::NVALUES;
// entries per atom and pass of forward_ghosts: the forward buffers are sized
// at init from comm_forward, a list of any length goes in several passes
static constexpr int CHUNK = 4;

FixFiberContactHistory::FixFiberContactHistory(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), pass(0)
{
  if (narg != 3)
    error->all(FLERR, "fix fiber/contact/history takes no arguments; it is created by pair_style "
               "fiber/contact and needs no command of its own");
  restart_peratom = 1;
  create_attribute = 1;
  maxexchange_dynamic = 1;
  maxexchange = 1;
  comm_forward = 1 + PER_ENTRY * CHUNK;
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
}

FixFiberContactHistory::~FixFiberContactHistory()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
}

void FixFiberContactHistory::grow_arrays(int nmax)
{
  if (static_cast<int>(store.size()) < nmax) store.resize(nmax);
}

void FixFiberContactHistory::copy_arrays(int i, int j, int) { store[j] = store[i]; }

void FixFiberContactHistory::set_arrays(int i) { store[i].clear(); }

void FixFiberContactHistory::update_maxexchange()
{
  size_t most = 0;
  for (int i = 0; i < atom->nlocal; i++) most = std::max(most, store[i].size());
  maxexchange = 1 + PER_ENTRY * static_cast<int>(most);
}

void FixFiberContactHistory::forward_ghosts()
{
  int most = 0, all;
  for (int i = 0; i < atom->nlocal; i++) most = std::max(most, static_cast<int>(store[i].size()));
  MPI_Allreduce(&most, &all, 1, MPI_INT, MPI_MAX, world);
  for (pass = 0; pass == 0 || pass * CHUNK < all; pass++) comm->forward_comm(this);
}

// each atom: its number of entries, then those of this pass
int FixFiberContactHistory::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  for (int k = 0; k < n; k++) {
    const auto &entries = store[list[k]];
    buf[m++] = static_cast<double>(entries.size());
    const size_t end = std::min(entries.size(), static_cast<size_t>((pass + 1) * CHUNK));
    for (size_t e = pass * CHUNK; e < end; e++) {
      buf[m++] = ubuf(entries[e].partner).d;
      for (int v = 0; v < NVALUES; v++) buf[m++] = entries[e].value[v];
    }
  }
  return m;
}

void FixFiberContactHistory::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    const int count = static_cast<int>(buf[m++]);
    if (pass == 0) store[i].clear();
    for (int e = pass * CHUNK; e < std::min(count, (pass + 1) * CHUNK); e++) {
      Entry entry;
      entry.partner = static_cast<tagint>(ubuf(buf[m++]).i);
      for (int v = 0; v < NVALUES; v++) entry.value[v] = buf[m++];
      store[i].push_back(entry);
    }
  }
}

int FixFiberContactHistory::pack_entries(int i, double *buf) const
{
  int m = 0;
  buf[m++] = static_cast<double>(store[i].size());
  for (const auto &e : store[i]) {
    buf[m++] = ubuf(e.partner).d;
    for (int k = 0; k < NVALUES; k++) buf[m++] = e.value[k];
  }
  return m;
}

int FixFiberContactHistory::unpack_entries(int i, const double *buf)
{
  int m = 0;
  const int n = static_cast<int>(buf[m++]);
  store[i].resize(n);
  for (auto &e : store[i]) {
    e.partner = static_cast<tagint>(ubuf(buf[m++]).i);
    for (int k = 0; k < NVALUES; k++) e.value[k] = buf[m++];
  }
  return m;
}

int FixFiberContactHistory::pack_exchange(int i, double *buf) { return pack_entries(i, buf); }

int FixFiberContactHistory::unpack_exchange(int nlocal, double *buf)
{
  return unpack_entries(nlocal, buf);
}

// restart records start with their own length, as LAMMPS expects
int FixFiberContactHistory::pack_restart(int i, double *buf)
{
  const int m = pack_entries(i, buf + 1);
  buf[0] = m + 1;
  return m + 1;
}

void FixFiberContactHistory::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  // a record of another layout (a restart of another version) would be read as garbage
  const int length = static_cast<int>(extra[nlocal][m]), n = static_cast<int>(extra[nlocal][m + 1]);
  if (length != 2 + PER_ENTRY * n)
    error->one(FLERR, "fix {} {}: the restart file's contact history of atom {} has {} values for {} contacts, "
               "this build keeps {} per contact: the file was written by another version of the plugin",
               style, id, atom->tag[nlocal], length - 2, n, PER_ENTRY);
  unpack_entries(nlocal, &extra[nlocal][m + 1]);
}

int FixFiberContactHistory::size_restart(int i)
{
  return 2 + PER_ENTRY * static_cast<int>(store[i].size());
}

int FixFiberContactHistory::maxsize_restart()
{
  int most = 2;
  for (int i = 0; i < atom->nlocal; i++) most = std::max(most, size_restart(i));
  return most;
}

double FixFiberContactHistory::memory_usage()
{
  double bytes = store.capacity() * sizeof(std::vector<Entry>);
  for (const auto &v : store) bytes += v.capacity() * sizeof(Entry);
  return bytes;
}
