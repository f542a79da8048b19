/* pyfiberlmp, LAMMPS plugin for flexible fiber suspensions.
   Copyright (C) the pyfiberlmp developers; SPDX-License-Identifier: GPL-2.0-only
   (GNU General Public License version 2).  Authors: the pyfiberlmp developers. */

/* Gaussian elimination with partial pivoting for a banded n x n system with
   kl sub- and ku super-diagonals (LAPACK dgbtrf/dgbtrs's algorithm, own code).
   Row i is stored in a window of width 2 kl + ku + 1 starting at column
   i - kl, so the fill that row exchanges create fits.  The factors stay in
   place (multipliers where the eliminated entries were, plus the pivot rows),
   so one factorization serves many right-hand sides: the per-fiber
   saddle-point system of fix fiber/stokes (kl = ku = 8) is factored once a
   step and reused by the implicit contact iterations, about 25 solves a
   factorization.  For them the factors are also copied by columns (pack),
   which makes both sweeps of a solve runs of contiguous multiply-subtracts,
   done two at a time (axpy_minus), where the rows' dot products were a
   serial chain; and systems of the same shape factor and solve side by
   side (factor_group, solve_factored_group), which hides each one's chain
   of dependent steps behind the others'.  Storage grows only. */
#ifndef FIBERLMP_BANDED_SOLVER_H
#define FIBERLMP_BANDED_SOLVER_H

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

class BandedSystem {
 public:
  void reset(int n_, int kl_, int ku_)
  {
    const bool same = n_ == n && kl_ == kl && ku_ == ku && !a.empty();
    n = n_;
    kl = kl_;
    ku = ku_;
    w = 2 * kl + ku + 1;
    // kl + ku zero rows before the matrix and kl after it: the copy by
    // columns (pack) reads past its corners without bounds.  Nothing writes
    // them, so a system of the same shape clears the matrix rows only.
    if (same)
      std::fill(a.begin() + static_cast<size_t>(kl + ku) * w, a.begin() + static_cast<size_t>(n + kl + ku) * w, 0.0);
    else
      a.assign(static_cast<size_t>(n + 2 * kl + ku) * w, 0.0);
    packed = false;
    // the right-hand side with kl + ku entries before it and kl after, which
    // the sweeps' fixed-length runs reach past the ends (never read back)
    rhs.assign(static_cast<size_t>(n) + 2 * kl + ku, 0.0);
    piv.resize(n);
  }
  // A(i, j) for |i - j| within the band
  double &at(int i, int j) { return *row(i, j); }
  double &b(int i) { return rhs[kl + ku + i]; }
  double *rhs_data() { return rhs.data() + kl + ku; }
  int size() const { return n; }

  // LU factorization in place; false if a pivot vanishes (singular system)
  bool factor()
  {
    BandedSystem *self = this;
    bool ok;
    factor_group<0, 0, 1>(&self, &ok);
    return ok;
  }

  /* factor of G systems of the same size and band at once (ok[g]: its result),
     as solve_factored_group interleaves their sweeps: each system gets the
     operations of its own factorization in the same order.  KL, KU as there. */
  template <int KL, int KU, int G> static void factor_group(BandedSystem *const *sys, bool *ok)
  {
#if defined(__x86_64__) && defined(__GNUC__)
    static const bool avx = __builtin_cpu_supports("avx");
    if (avx) return eliminate_avx<KL, KU, G>(sys, ok);
#endif
    eliminate<KL, KU, G, 2>(sys, ok);
  }

  /* solves the stored right-hand side (rhs_data) with the factors, in place:
     L column by column, then U column by column from the last (each unknown,
     once final, taken out of the kl + ku rows above it).  KL, KU: the band
     given to reset as compile-time constants, which unrolls the runs (the
     fibers' systems, KL > 0); KL = 0, the band read at run time */
  template <int KL = 0, int KU = 0> void solve_factored()
  {
    BandedSystem *self = this;
    solve_factored_group<KL, KU, 1>(&self);
  }

  /* solve_factored of G systems of the same size and band at once.  Each
     system's sweeps are a chain of dependent steps (an unknown is final only
     after the one before it), which leaves the core mostly waiting; the G
     chains side by side fill it.  Every system gets the operations of its
     own solve in the same order, so the results are those of G solves. */
  template <int KL, int KU, int G> static void solve_factored_group(BandedSystem *const *sys)
  {
#if defined(__x86_64__) && defined(__GNUC__)
    // AVX's four-wide products and differences where the processor has them
    static const bool avx = __builtin_cpu_supports("avx");
    if (avx) return sweeps_avx<KL, KU, G>(sys);
#endif
    sweeps<KL, KU, G, 2>(sys);
  }

  // factor and solve for the stored right-hand side, which the solution
  // replaces; false if singular
  bool solve()
  {
    if (!factor()) return false;
    solve_factored();
    return true;
  }

 private:
#if defined(__x86_64__) && defined(__GNUC__)
  template <int KL, int KU, int G> __attribute__((target("avx"))) static void sweeps_avx(BandedSystem *const *sys)
  {
    sweeps<KL, KU, G, 4>(sys);
  }
  template <int KL, int KU, int G>
  __attribute__((target("avx"))) static void eliminate_avx(BandedSystem *const *sys, bool *ok)
  {
    eliminate<KL, KU, G, 4>(sys, ok);
  }
#endif

  // factor_group's elimination with partial pivoting, its row updates W entries at a time
  template <int KL, int KU, int G, int W>
  __attribute__((always_inline)) static inline void eliminate(BandedSystem *const *sys, bool *ok)
  {
    const int n = sys[0]->n, kl = KL ? KL : sys[0]->kl, ku = KL ? KU : sys[0]->ku;
    for (int g = 0; g < G; g++) sys[g]->packed = false, ok[g] = true;
    for (int i = 0; i < n; i++) {
      const int rlast = std::min(n - 1, i + kl), width = std::min(n - 1, i + kl + ku) - i;
      double *ri[G], inv[G];
      for (int g = 0; g < G; g++) {
        if (!ok[g]) continue;
        BandedSystem &a = *sys[g];
        int p = i;
        double best = std::fabs(*a.row(i, i));
        for (int r = i + 1; r <= rlast; r++)
          if (std::fabs(*a.row(r, i)) > best) best = std::fabs(*a.row(r, i)), p = r;
        if (!(best > 0.0)) {
          ok[g] = false;
          continue;
        }
        a.piv[i] = p;
        ri[g] = a.row(i, i);
        if (p != i) {
          double *rp = a.row(p, i);
          for (int t = 0; t <= width; t++) std::swap(ri[g][t], rp[t]);
        }
        inv[g] = 1.0 / ri[g][0];
      }
      for (int r = i + 1; r <= rlast; r++)
        for (int g = 0; g < G; g++) {
          if (!ok[g]) continue;
          double *rr = sys[g]->row(r, i);
          const double m = rr[0] * inv[g];
          rr[0] = m;    // the multiplier, kept for later right-hand sides
          if (m == 0.0) continue;
          axpy_minus<W>(rr + 1, ri[g] + 1, m, width);
        }
    }
  }

  // solve_factored_group's sweeps, their runs W entries at a time (axpy_minus)
  template <int KL, int KU, int G, int W>
  __attribute__((always_inline)) static inline void sweeps(BandedSystem *const *sys)
  {
    const int n = sys[0]->n, L = KL ? KL : sys[0]->kl, u = KL ? KL + KU : sys[0]->kl + sys[0]->ku;
    double *x[G];
    const double *lc[G], *uc[G], *dg[G];
    const int *pv[G];
    for (int g = 0; g < G; g++) {
      if (!sys[g]->packed) sys[g]->pack(L, u);
      x[g] = sys[g]->rhs_data();
      lc[g] = sys[g]->lc.data(), uc[g] = sys[g]->uc.data(), dg[g] = sys[g]->diag.data(), pv[g] = sys[g]->piv.data();
    }
    // a diagonal system has no sweeps (the back sweep below reads one row above)
    if (u == 0) {
      for (int g = 0; g < G; g++)
        for (int j = 0; j < n; j++) x[g][j] *= dg[g][j];
      return;
    }
    for (int i = 0; i < n; i++)
      for (int g = 0; g < G; g++) {
        // the row exchange without a branch (p = i leaves x as it is)
        const int p = pv[g][i];
        const double xi = x[g][p], *l = lc[g] + static_cast<size_t>(i) * L;
        x[g][p] = x[g][i];
        x[g][i] = xi;
        axpy_minus<W>(x[g] + i + 1, l, xi, L);
      }
    // the next unknown is carried in a register: read back from the run's
    // paired stores, it would wait for them to reach the cache
    double xn[G];
    for (int g = 0; g < G; g++) xn[g] = x[g][n - 1];
    for (int j = n - 1; j >= 0; j--)
      for (int g = 0; g < G; g++) {
        const double xj = xn[g] * dg[g][j], *uj = uc[g] + static_cast<size_t>(j) * u;
        x[g][j] = xj;
        double *xr = x[g] + j - u;
        xn[g] = xr[u - 1] - uj[u - 1] * xj;
        axpy_minus<W>(xr, uj, xj, u - 1);
      }
  }

  int n = 0, kl = 0, ku = 0, w = 1;
  std::vector<double> a, rhs;
  std::vector<int> piv;
  // the factors by columns: L(i + 1 + t, i) at lc[kl i + t]; U(j - u + t, j)
  // at uc[u j + t] (u = kl + ku; zero outside the matrix); 1 / U(j, j) at
  // diag[j] (a division per unknown was the back sweep's critical path).
  // Made at the first solve after a factorization (packed).
  std::vector<double> lc, uc, diag;
  bool packed = false;

  /* y[t] -= a[t] s for t < m, W (2 or 4) at a time: a product and a difference
     per entry, as the plain loop has them (which the compiler left scalar), so
     that every width gives the same bits (neither SSE2 nor AVX fuses them) */
  template <int W> __attribute__((always_inline)) static inline void axpy_minus(double *y, const double *a, double s, int m)
  {
    typedef double Pair __attribute__((vector_size(16)));
    typedef double Quad __attribute__((vector_size(32)));
    int t = W == 4 ? axpy_runs<Quad>(y, a, s, 0, m) : 0;
    t = axpy_runs<Pair>(y, a, s, t, m);
    if (t < m) y[t] -= a[t] * s;
  }
  // axpy_minus from t on, in whole vectors V; returns where they end
  template <class V> __attribute__((always_inline)) static inline int axpy_runs(double *y, const double *a, double s, int t, int m)
  {
    constexpr int n = sizeof(V) / sizeof(double);
    V ss;
    for (int k = 0; k < n; k++) ss[k] = s;
    for (; t + n <= m; t += n) {
      V yv, av;
      std::memcpy(&yv, y + t, sizeof yv);
      std::memcpy(&av, a + t, sizeof av);
      yv -= av * ss;
      std::memcpy(y + t, &yv, sizeof yv);
    }
    return t;
  }

  // L = kl, u = kl + ku, as solve_factored has them (constants for the fibers)
  void pack(const int L, const int u)
  {
    lc.resize(static_cast<size_t>(n) * L);
    uc.resize(static_cast<size_t>(n) * u);
    diag.resize(n);
    for (int i = 0; i < n; i++) {
      // rows past the end are the zero rows after the matrix
      for (int t = 0; t < L; t++) lc[static_cast<size_t>(i) * L + t] = *row(i + 1 + t, i);
      diag[i] = 1.0 / *row(i, i);
      // rows before the start are the zero rows before it
      for (int t = 0; t < u; t++) uc[static_cast<size_t>(i) * u + t] = *row(i - u + t, i);
    }
    packed = true;
  }

  // rows as pointers to their column-c entries: contiguous in the column index
  double *row(int r, int c) { return &a[static_cast<size_t>(r + kl + ku) * w + (c - r + kl)]; }
  const double *row(int r, int c) const { return &a[static_cast<size_t>(r + kl + ku) * w + (c - r + kl)]; }
};

#endif
