#include "fix_peratom_state.h"

#include "atom.h"
#include "error.h"
#include "memory.h"

using namespace LAMMPS_NS;

FixPerAtomState::FixPerAtomState(LAMMPS *lmp, int narg, char **arg, int n) :
    Fix(lmp, narg, arg), nvalues(n), state(nullptr), registered(false)
{
  restart_peratom = 1;
  create_attribute = 1;
  maxexchange = nvalues;
}

FixPerAtomState::~FixPerAtomState()
{
  if (registered) {
    atom->delete_callback(id, Atom::GROW);
    atom->delete_callback(id, Atom::RESTART);
  }
  memory->destroy(state);
}

void FixPerAtomState::start_state()
{
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  registered = true;
  for (int i = 0; i < atom->nmax; i++) set_arrays(i);
}

void FixPerAtomState::grow_arrays(int nmax) { memory->grow(state, nmax, nvalues, "fiber:state"); }

void FixPerAtomState::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < nvalues; k++) state[j][k] = state[i][k];
}

int FixPerAtomState::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < nvalues; k++) buf[k] = state[i][k];
  return nvalues;
}

int FixPerAtomState::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < nvalues; k++) state[nlocal][k] = buf[k];
  return nvalues;
}

// restart records start with their own length, as LAMMPS expects
int FixPerAtomState::pack_restart(int i, double *buf)
{
  buf[0] = nvalues + 1;
  for (int k = 0; k < nvalues; k++) buf[k + 1] = state[i][k];
  return nvalues + 1;
}

void FixPerAtomState::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int k = 0; k < nth; k++) m += static_cast<int>(extra[nlocal][m]);
  // a record of another layout (a restart of another version) would be read as garbage
  const int length = static_cast<int>(extra[nlocal][m]);
  if (length != nvalues + 1)
    error->one(FLERR, "fix {} {}: the restart file holds {} values of atom {} for this fix, this build keeps {}: "
               "the file was written by another version of the plugin", style, id, length - 1, atom->tag[nlocal],
               nvalues);
  for (int k = 0; k < nvalues; k++) state[nlocal][k] = extra[nlocal][m + 1 + k];
}

int FixPerAtomState::size_restart(int) { return nvalues + 1; }

int FixPerAtomState::maxsize_restart() { return nvalues + 1; }

double FixPerAtomState::memory_usage() { return static_cast<double>(atom->nmax) * nvalues * sizeof(double); }
