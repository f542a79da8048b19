/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* pair_style fiber/contact: contacts between spherocylinder fiber segments,
   exponential normal repulsion of the surface gap and Coulomb friction with
   static and kinetic coefficients.  See doc/pair_fiber_contact.md. */
#ifndef FIBERLMP_PAIR_FIBER_CONTACT_H
#define FIBERLMP_PAIR_FIBER_CONTACT_H

#include "pair.h"

#include "contact_normal.h"
#include "contact_tangential.h"
#include "fix_fiber_contact_history.h"

#include <set>
#include <utility>
#include <vector>

namespace LAMMPS_NS {

class PairFiberContact : public Pair {
 public:
  PairFiberContact(class LAMMPS *);
  ~PairFiberContact() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  double memory_usage() override;

  // largest tangential stiffness of the type pairs with friction, 0 if none
  double max_friction_kt() const;
  // deepest overlap among this rank's neighbor pairs, in units of the smaller
  // radius (0 if none), and its two atoms
  double deepest_overlap(tagint &i, tagint &j) const;
  // the cutoff is over half a periodic width of the current box: a segment
  // can then touch two images of one partner, or its own image, which the
  // contact history (keyed by atom ID) cannot tell apart
  bool images_in_reach(double *width = nullptr) const;
  // refuses the run (error->all) when images_in_reach(): a LAMMPS error
  // naming the cutoff, the box width and the remedy
  void check_box() const;
  // a segment touching two images of one partner (or its own): its ID, else 0
  tagint contact_with_two_images(tagint &other) const;

  // the contacts of the last force evaluation, each pair once (on the rank
  // owning its lower atom ID), filled only while a compute asks for them
  struct Record {
    tagint i, j;
    double gap, fn, ft, stick;
  };
  std::vector<Record> records;
  int record_flag;
  // contacts of each local atom at the last force evaluation
  std::vector<int> ncontact;
  // pairs of one fiber excluded by its rest shape (fiber_selfcontact.h)
  bool self_excluded(int i, int j) const;

  /* Linearization of the contact forces for fix fiber/stokes' implicit
     contacts, filled while link_flag is set: the contacts of local atom i are
     links[link_first[i] .. link_first[i] + ncontact[i]).  From i's side, the
     relative velocity of the contact points w = v_i + w_i x arm_i - v_j - w_j x
     arm_j changes the force on i by -dt K w, with kn = -dF_N/dh:
       sticking: K w = kn (n.w) n + kt (w - (n.w) n)
       sliding:  K w = kn (n.w) n + mu_k kn (n.w) t + kt (w - (n.w) n - (t.w) t)
     (t: direction of the friction force on i; its magnitude mu_k F_N follows
     F_N, its direction turns with the slip; mu = mu_k when sliding, else 0);
     n: the normal along which F_N pushes i; fn, ft: normal force and tangential force on i (ft = -kt xi in both
     states); decay: a of the law; rij = x_i - x_j for the virial.  The fix
     re-linearizes kn, mu, t and fnl (the normal force of the linear law at
     w = 0, first fn) as it iterates, and switched once it changed the state. */
  struct Link {
    int j, switched;
    double arm_i[3], arm_j[3], n[3], t[3], rij[3], ft[3], fn, fnl, decay, kn, kt, mu, mu_s, mu_k;
  };
  std::vector<Link> links;
  std::vector<int> link_first;
  int link_flag;
  // the spring of owned atom i's link lk set to hold the tangential force f_i on i
  // (fix fiber/stokes' end-of-step force; with links the pair adds no slip itself)
  void set_spring(int i, const Link &lk, const double f_i[3]);

 protected:
  struct Law {
    ContactNormal::Exponential normal;
    ContactTangential::Coulomb tangential;
  };
  std::vector<Law> laws;    // (ntypes+1)^2, row-major by type pair
  int nrow;                 // ntypes + 1
  double cut_user;          // 0: cutoff from the segment sizes
  double cut_auto;
  double hl_max;            // largest segment half-length (at init)
  double b_max;             // largest segment radius (at init)
  int hl_index;
  class FixFiberContactHistory *history;

  Law &law(int i, int j) { return laws[i * nrow + j]; }
  const Law &law(int i, int j) const { return laws[i * nrow + j]; }
  void allocate();
  std::set<std::pair<tagint, tagint>> self_pairs;    // (lower, higher) atom IDs
  void build_self_exclusions();

  /* A contact near a joint is shared with the neighbouring segment
     (docs/model.md section 5.1, contact_joint.h): the weight of the pair
     (u, v) on u's side, the product of u's shares at its two joints; u's
     closest point to v is at s. */
  double joint_weight(int u, double s, int v) const;
  double joint_share(int u, double s, int side, int v) const;
  // position from u's joint on sign side (positive into u) of the point of u's
  // axis line, continued through the joint by 2 ext, closest to v's axis
  double foot_from_joint(int u, int side, int v, double ext) const;
  // u's chain neighbour at the end of sign side (the joint with ID +-1 of the
  // fiber), as its image nearest u; -1 at a free end
  int joint_neighbor(int u, int side) const;
  // the gap of w and v (INFINITY if they are no contact pair); sw: the closest point on w
  double pair_gap(int w, int v, double &sw) const;
  // a new contact that has just crossed a joint continues with the history of
  // the pair it comes from (its values into e); false if there is none
  using Entry = FixFiberContactHistory::Entry;
  bool handed_over(int i, int j, Entry &e) const;
  const Entry *find_entry(int x, tagint partner) const;
  std::vector<std::vector<Entry>> next;    // the history being written this step
  // links as met (owned atom, link), the half list meeting a pair of owned atoms
  // once for both: sorted into links by atom, cursor[i] the next slot of i's
  std::vector<std::pair<int, Link>> pending;
  std::vector<int> cursor;
  template <class Visit> void for_each_neighbor_gap(Visit visit) const;
};

}    // namespace LAMMPS_NS

#endif
