/* The per-fiber step of fix fiber/stokes, free of LAMMPS (docs/model.md
   section 4): inertialess force and torque balance of a chain of spheroidal
   segments joined by exact ball-and-socket constraints, in a linear flow.

   Force balance of segment k gives v_k = a_k + M_k (lambda_k - lambda_{k-1}),
   a_k = u_k + M_k F_k, with the translational mobility M_k = Z_t^-1 (both zero
   for a frozen segment).  What remains is one banded saddle-point system in
   the angular velocities and the joint forces (torque balances and joint
   velocity constraints), unknowns ordered omega_k, lambda_k per segment so that
   the band is 8.  The joint torques are linearly implicit, T(t+dt) = T(t) -
   dt H omega, with the Gauss-Newton Hessians H of the start of the step.

   A Chain is reused from fiber to fiber and step to step: its buffers grow
   only, so a step allocates nothing once they have reached the longest fiber.
   One factorization per configuration serves every right-hand side
   (apply_linear), which is what the implicit contact iterations need.

   A segment may carry a stiffness K (6x6 symmetric, in (v, omega); implicit
   wall contacts): its loads are then those at the end of the step,
   F - K (v, omega).  The force balance gives v_k = a'_k + M'_k (lambda_k -
   lambda_{k-1}) - C_k omega_k with M' = (Z_t + K_vv)^-1, a' = M' (Z_t u +
   F), C = M' K_vw, and the segment's torque row gains (K_ww - K_wv C) omega
   + C^T (lambda_k - lambda_{k-1}) = ... - K_wv a': all within the band, so
   the step stays one banded solve.

   A segment may be pinned (fix fiber/grip implicit yes): its point r + d
   (d = s p) moves at the prescribed velocity w and the segment turns freely
   about it.  Then v_k = w + [d]x omega_k (M' = 0, a' = w, C = -[d]x), the
   pin force F_g = (Z_t + K_vv) v + K_vw omega - Z_t u - F - (lambda_k -
   lambda_k-1) is eliminated, and its torque d x F_g moves into the torque
   row: (K_ww + K_wv [d]x - [d]x K_vw - [d]x (Z_t + K_vv) [d]x) omega + [d]x
   (lambda_k - lambda_k-1) = ... + [d]x ((Z_t + K_vv) w - Z_t u - F) - K_wv
   w.  The pin is exact and still within the band; F_g of the last solve is
   pin_force.  In the linear response the pinned point stays put (w = 0). */
#ifndef FIBERLMP_FIBER_CHAIN_SOLVE_H
#define FIBERLMP_FIBER_CHAIN_SOLVE_H

#include "banded_solver.h"
#include "fiber_math.h"
#include "fiber_drag.h"

#include <cmath>
#include <vector>

namespace FiberChain {

constexpr int BLOCK = 6, BAND = 8;
// chains of the same length whose solves fix fiber/stokes interleaves (Chain::apply_group)
constexpr int GROUP = 4;

// the linear flow u(x) = G x + c, with E and Omega the parts of G
struct Flow {
  double G[3][3], c[3], E[3][3], Om[3];
  void set(const double g[3][3], const double c_[3])
  {
    for (int a = 0; a < 3; a++) {
      c[a] = c_[a];
      for (int b = 0; b < 3; b++) G[a][b] = g[a][b];
    }
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) E[a][b] = 0.5 * (G[a][b] + G[b][a]);
    Om[0] = 0.5 * (G[2][1] - G[1][2]);
    Om[1] = 0.5 * (G[0][2] - G[2][0]);
    Om[2] = 0.5 * (G[1][0] - G[0][1]);
  }
  void at(const double x[3], double u[3]) const
  {
    FiberMath::matvec(G, x, u);
    for (int k = 0; k < 3; k++) u[k] += c[k];
  }
};

// one segment, in the solving rank's unwrapped frame
struct Segment {
  bool frozen;
  double r[3], q[4], p[3], l, b;
  double f[3], body[3], torque[3];    // pair/fix force, body force (gravity), torque
  double u[3];                        // flow at r
  FiberDrag::Coefficients drag;    // of the hydrodynamic model (fiber_drag.h)
  double zt_par, zt_perp, zr_par, zr_perp, yh;
  // implicit loads F - K (v, omega) (see above); K is read only if stiff
  bool stiff = false;
  double K[6][6];
  // pinned: the point r + pin_s p moves at pin_w (see above); ignored if frozen
  bool pinned = false;
  double pin_s = 0.0, pin_w[3] = {0.0, 0.0, 0.0};

  void set_drag(const FiberDrag::Coefficients &d)
  {
    drag = d;
    zt_par = d.zt_par, zt_perp = d.zt_perp, zr_par = d.zr_par, zr_perp = d.zr_perp, yh = d.yh;
  }
};

class Chain {
 public:
  /* Builds and factors the system of segments s[0..N) with joint Hessians
     hess (9 per joint, row-major; zeros for explicit joint torques).  False
     if singular. */
  bool assemble(const Segment *s, int N, const double *hess, double dt)
  {
    build(s, N, hess, dt);
    return factor();
  }
  // assemble in parts: the system of s (build), then its factors (factor, or
  // factor_group for chains of the same length at once)
  bool factor()
  {
    Chain *self = this;
    bool ok;
    factor_group<1>(&self, &ok);
    return ok;
  }
  void build(const Segment *s, int N, const double *hess, double dt)
  {
    n_seg = N;
    plain = true;
    for (int k = 0; k < N; k++) plain = plain && !s[k].frozen && !s[k].pinned && !s[k].stiff;
    mob.resize(9 * N);
    cpl.assign(9 * N, 0.0);
    turn.assign(9 * N, 0.0);
    const int n = BLOCK * N - 3;
    sys.reset(n, BAND, BAND);
    for (int k = 0; k < N; k++) {
      const Segment &g = s[k];
      double *m = &mob[9 * k];
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
          const double pp = g.p[r] * g.p[c];
          m[3 * r + c] = g.frozen ? 0.0 : pp / g.zt_par + ((r == c) - pp) / g.zt_perp;
        }
      if (g.pinned && !g.frozen) pin_mobility(g, m, &cpl[9 * k], &turn[9 * k]);
      else if (g.stiff && !g.frozen) stiff_mobility(g, m, &cpl[9 * k], &turn[9 * k]);
    }
    for (int k = 0; k < N; k++) {
      const Segment &g = s[k];
      const int o = BLOCK * k;    // omega_k at o, lambda_k at o + 3
      if (g.frozen) {
        for (int c = 0; c < 3; c++) sys.at(o + c, o + c) = 1.0;
      } else {
        for (int r = 0; r < 3; r++)
          for (int c = 0; c < 3; c++)
            // the previous joint's implicit term is already there
            sys.at(o + r, o + c) += g.zr_perp * (r == c) + (g.zr_par - g.zr_perp) * g.p[r] * g.p[c];
        // joint torques: lambda_k at the head (+l p), -lambda_{k-1} at the tail (-l p)
        double lp[3] = {g.l * g.p[0], g.l * g.p[1], g.l * g.p[2]}, sk[3][3];
        FiberMath::skew(lp, sk);
        for (int r = 0; r < 3; r++)
          for (int c = 0; c < 3; c++) {
            if (k < N - 1) sys.at(o + r, o + 3 + c) = -sk[r][c];
            if (k > 0) sys.at(o + r, o - 3 + c) = -sk[r][c];
          }
        if (g.stiff || g.pinned) {
          // (K_ww - K_wv C) omega + C^T (lambda_k - lambda_k-1), or the pin's terms
          const double *C = &cpl[9 * k], *W = &turn[9 * k];
          for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) {
              sys.at(o + r, o + c) += W[3 * r + c];
              if (k < N - 1) sys.at(o + r, o + 3 + c) += C[3 * c + r];
              if (k > 0) sys.at(o + r, o - 3 + c) -= C[3 * c + r];
            }
        }
      }
      if (k == N - 1) continue;
      const Segment &h = s[k + 1];
      const int oj = o + 3;
      if (g.frozen && h.frozen) {
        // nothing moves either side: the joint force is undetermined, take it 0
        for (int r = 0; r < 3; r++) sys.at(oj + r, oj + r) = 1.0;
        continue;
      }
      // joint k: (velocity of k+1's tail) - (velocity of k's head) = 0, i.e.
      // [l p_k]x w_k + [l p_k+1]x w_k+1 + M_k l_k-1 - (M_k + M_k+1) l_k + M_k+1 l_k+1 = a_k - a_k+1
      double lpk[3] = {g.l * g.p[0], g.l * g.p[1], g.l * g.p[2]};
      double lph[3] = {h.l * h.p[0], h.l * h.p[1], h.l * h.p[2]};
      double sk[3][3], sh[3][3];
      FiberMath::skew(lpk, sk);
      FiberMath::skew(lph, sh);
      const double *mk = &mob[9 * k], *mh = &mob[9 * (k + 1)];
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
          sys.at(oj + r, o + c) = sk[r][c];
          sys.at(oj + r, o + BLOCK + c) = sh[r][c];
          sys.at(oj + r, oj + c) = -(mk[3 * r + c] + mh[3 * r + c]);
          if (k > 0) sys.at(oj + r, oj - BLOCK + c) = mk[3 * r + c];
          if (k + 2 < N) sys.at(oj + r, oj + BLOCK + c) = mh[3 * r + c];
          // v_k carries -C_k omega_k
          sys.at(oj + r, o + c) += cpl[9 * k + 3 * r + c];
          sys.at(oj + r, o + BLOCK + c) -= cpl[9 * (k + 1) + 3 * r + c];
        }
      const double *H = hess + 9 * k;
      for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
          const double d = dt * H[3 * r + c];
          if (!g.frozen) sys.at(o + r, o + c) += d, sys.at(o + r, o + BLOCK + c) -= d;
          if (!h.frozen) sys.at(o + BLOCK + r, o + BLOCK + c) += d, sys.at(o + BLOCK + r, o + c) -= d;
        }
    }
  }
  // ok[g]: chain c[g] is regular
  template <int G> static void factor_group(Chain *const *c, bool *ok)
  {
    BandedSystem *sys[G];
    for (int g = 0; g < G; g++) sys[g] = &c[g]->sys;
    BandedSystem::factor_group<BAND, BAND, G>(sys, ok);
  }

  /* Velocities (v, omega: 6 per segment) of the assembled configuration
     under forces F_k = f_k + body_k and torques T_k of s, in the flow (with
     flow = false: the linear response to the loads alone, u = 0, E = Omega =
     0, and f, body, torque replaced by the arrays df, dt_ (3 per segment)).
     False if the result is not finite. */
  bool velocities(const Segment *s, const Flow *flow, double *out)
  {
    return apply(s, flow, nullptr, nullptr, out);
  }
  bool apply_linear(const Segment *s, const double *df, const double *dtq, double *out)
  {
    return apply(s, nullptr, df, dtq, out);
  }
  /* velocities (flow given) or apply_linear (flow null) of G chains of the
     same length at once: c[g] with s[g], df[g], dtq[g] into out[g], ok[g]
     its result.  Their banded solves are interleaved, which makes a group
     faster than G calls; the results are those of the G calls. */
  template <int G>
  static void apply_group(Chain *const *c, const Segment *const *s, const Flow *flow, const double *const *df,
                          const double *const *dtq, double *const *out, bool *ok)
  {
    BandedSystem *sys[G];
    for (int g = 0; g < G; g++) c[g]->load(s[g], flow, df[g], dtq[g]), sys[g] = &c[g]->sys;
    BandedSystem::solve_factored_group<BAND, BAND, G>(sys);
    for (int g = 0; g < G; g++) ok[g] = c[g]->unload(s[g], flow, out[g]);
  }
  // the pin force F_g on segment k (zero unless pinned) of the last velocities()
  const double *pin_force(int k) const { return &pinf[3 * k]; }

 private:
  int n_seg = 0;
  bool plain = true;    // no segment frozen, pinned or stiff: load's linear loads skip s
  BandedSystem sys;
  std::vector<double> mob, acc;    // M_k (9 per segment), a_k (3 per segment)
  std::vector<double> cpl;         // C_k = M'_k K_vw,k (9 per segment; 0 without K)
  std::vector<double> turn;        // the torque row's omega terms of K or a pin (9 per segment)
  std::vector<double> pinf;        // F_g of pinned segments (3 per segment), of the last velocities()

  // Z_t + K_vv (K if stiff)
  static void resistance(const Segment &g, double z[3][3])
  {
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++)
        z[r][c] = g.zt_perp * (r == c) + (g.zt_par - g.zt_perp) * g.p[r] * g.p[c] + (g.stiff ? g.K[r][c] : 0.0);
  }

  // M' = (Z_t + K_vv)^-1 into m, C = M' K_vw into cp, K_ww - K_wv C into tw
  static void stiff_mobility(const Segment &g, double *m, double *cp, double *tw)
  {
    double z[3][3], zi[3][3];
    resistance(g, z);
    // adjugate over determinant: z is symmetric positive definite
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) {
        const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
        zi[r][c] = z[r1][c1] * z[r2][c2] - z[r1][c2] * z[r2][c1];
      }
    const double det = z[0][0] * zi[0][0] + z[0][1] * zi[1][0] + z[0][2] * zi[2][0];
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) zi[r][c] /= det;
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) {
        m[3 * r + c] = zi[r][c];
        cp[3 * r + c] = zi[r][0] * g.K[0][3 + c] + zi[r][1] * g.K[1][3 + c] + zi[r][2] * g.K[2][3 + c];
      }
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) {
        double kc = 0.0;
        for (int m = 0; m < 3; m++) kc += g.K[m][3 + r] * cp[3 * m + c];
        tw[3 * r + c] = g.K[3 + r][3 + c] - kc;
      }
  }

  // a pin at d = s p: M' = 0, C = -[d]x, and K_ww + K_wv [d]x - [d]x K_vw - [d]x Z' [d]x into tw
  static void pin_mobility(const Segment &g, double *m, double *cp, double *tw)
  {
    const double d[3] = {g.pin_s * g.p[0], g.pin_s * g.p[1], g.pin_s * g.p[2]};
    double D[3][3], z[3][3], zd[3][3];
    FiberMath::skew(d, D);
    resistance(g, z);
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) {
        zd[r][c] = z[r][0] * D[0][c] + z[r][1] * D[1][c] + z[r][2] * D[2][c];
        m[3 * r + c] = 0.0;
        cp[3 * r + c] = -D[r][c];
      }
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) {
        double t = -(D[r][0] * zd[0][c] + D[r][1] * zd[1][c] + D[r][2] * zd[2][c]);
        if (g.stiff) {
          t += g.K[3 + r][3 + c];
          for (int i = 0; i < 3; i++) t += g.K[3 + r][i] * D[i][c] - D[r][i] * g.K[i][3 + c];
        }
        tw[3 * r + c] = t;
      }
  }

  bool apply(const Segment *s, const Flow *flow, const double *df, const double *dtq, double *out)
  {
    Chain *self = this;
    bool ok;
    apply_group<1>(&self, &s, flow, &df, &dtq, &out, &ok);
    return ok;
  }

  // the right-hand side of apply (its arguments) into the system, and a_k into acc
  void load(const Segment *s, const Flow *flow, const double *df, const double *dtq)
  {
    const int N = n_seg;
    acc.resize(3 * N);
    double *x = sys.rhs_data();
    if (!flow && plain) {
      // free segments under loads alone: what the general loop does for them, without reading s
      for (int k = 0; k < N; k++) {
        const double *m = &mob[9 * k], *F = &df[3 * k];
        for (int r = 0; r < 3; r++) {
          acc[3 * k + r] = 0.0 + m[3 * r] * F[0] + m[3 * r + 1] * F[1] + m[3 * r + 2] * F[2];
          x[BLOCK * k + r] = dtq[3 * k + r];
        }
      }
    } else {
      for (int k = 0; k < N; k++) {
        const Segment &g = s[k];
        const double *m = &mob[9 * k];
        double F[3], T[3];
        for (int c = 0; c < 3; c++) {
          F[c] = flow ? g.f[c] + g.body[c] : df[3 * k + c];
          T[c] = flow ? g.torque[c] : dtq[3 * k + c];
        }
        const bool pin = g.pinned && !g.frozen;
        if (g.stiff && flow && !g.frozen && !pin) {
          // a' = M' (Z_t u + F): M' is not Z_t^-1
          const double pu = g.p[0] * g.u[0] + g.p[1] * g.u[1] + g.p[2] * g.u[2];
          for (int c = 0; c < 3; c++) F[c] += g.zt_perp * g.u[c] + (g.zt_par - g.zt_perp) * pu * g.p[c];
        }
        const bool add_u = flow && !g.stiff;
        for (int r = 0; r < 3; r++)
          acc[3 * k + r] = g.frozen ? 0.0 : pin ? (flow ? g.pin_w[r] : 0.0)
              : (add_u ? g.u[r] : 0.0) + m[3 * r] * F[0] + m[3 * r + 1] * F[1] + m[3 * r + 2] * F[2];
        const int o = BLOCK * k;
        if (g.frozen) {
          for (int r = 0; r < 3; r++) x[o + r] = 0.0;
        } else if (flow) {
          double ep[3], y[3];
          FiberMath::matvec(flow->E, g.p, ep);
          FiberMath::cross(g.p, ep, y);
          for (int r = 0; r < 3; r++) {
            double zo = 0.0;
            for (int c = 0; c < 3; c++)
              zo += (g.zr_perp * (r == c) + (g.zr_par - g.zr_perp) * g.p[r] * g.p[c]) * flow->Om[c];
            x[o + r] = zo + g.yh * y[r] + T[r];
          }
        } else {
          for (int r = 0; r < 3; r++) x[o + r] = T[r];
        }
        if (pin) {
          // d x ((Z_t + K_vv) w - Z_t u - F)
          double e[3], tq[3];
          pin_load(g, flow != nullptr, F, e);
          const double d[3] = {g.pin_s * g.p[0], g.pin_s * g.p[1], g.pin_s * g.p[2]};
          FiberMath::cross(d, e, tq);
          for (int r = 0; r < 3; r++) x[o + r] += tq[r];
        }
        if (g.stiff && !g.frozen)
          for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) x[o + r] -= g.K[c][3 + r] * acc[3 * k + c];
      }
    }
    for (int k = 0; k + 1 < N; k++) {
      const int oj = BLOCK * k + 3;
      const bool both = !plain && s[k].frozen && s[k + 1].frozen;
      for (int r = 0; r < 3; r++) x[oj + r] = both ? 0.0 : acc[3 * k + r] - acc[3 * (k + 1) + r];
    }
  }

  // the velocities out of the solved system (apply's); false if not finite
  bool unload(const Segment *s, const Flow *flow, double *out)
  {
    const int N = n_seg;
    const double *x = sys.rhs_data();
    if (flow) pinf.assign(3 * N, 0.0);
    bool finite = true;
    for (int i = 0; i < sys.size(); i++) finite &= std::isfinite(x[i]);
    for (int k = 0; k < N; k++) {
      double dl[3];
      for (int c = 0; c < 3; c++)
        dl[c] = (k < N - 1 ? x[BLOCK * k + 3 + c] : 0.0) - (k > 0 ? x[BLOCK * (k - 1) + 3 + c] : 0.0);
      const double *m = &mob[9 * k], *C = &cpl[9 * k], *w = &x[BLOCK * k];
      for (int r = 0; r < 3; r++) {
        out[6 * k + r] = acc[3 * k + r] + m[3 * r] * dl[0] + m[3 * r + 1] * dl[1] + m[3 * r + 2] * dl[2] -
            (C[3 * r] * w[0] + C[3 * r + 1] * w[1] + C[3 * r + 2] * w[2]);
        out[6 * k + 3 + r] = w[r];
      }
      const Segment &g = s[k];
      if (flow && g.pinned && !g.frozen) {
        // F_g = (Z_t + K_vv) v + K_vw omega - Z_t u - F - (lambda_k - lambda_k-1)
        double F[3], e[3], z[3][3];
        for (int c = 0; c < 3; c++) F[c] = g.f[c] + g.body[c];
        pin_load(g, false, F, e);
        resistance(g, z);
        const double *v = &out[6 * k];
        for (int r = 0; r < 3; r++) {
          double a = e[r] - dl[r];
          for (int c = 0; c < 3; c++) {
            const double zt = g.zt_perp * (r == c) + (g.zt_par - g.zt_perp) * g.p[r] * g.p[c];
            a += z[r][c] * v[c] - zt * g.u[c] + (g.stiff ? g.K[r][3 + c] * w[c] : 0.0);
          }
          pinf[3 * k + r] = a;
        }
      }
    }
    return finite;
  }

  // (Z_t + K_vv) w - Z_t u - F with the flow (moving), -F without
  static void pin_load(const Segment &g, bool moving, const double F[3], double e[3])
  {
    double z[3][3];
    resistance(g, z);
    for (int r = 0; r < 3; r++) {
      e[r] = -F[r];
      if (!moving) continue;
      for (int c = 0; c < 3; c++) {
        const double zt = g.zt_perp * (r == c) + (g.zt_par - g.zt_perp) * g.p[r] * g.p[c];
        e[r] += z[r][c] * g.pin_w[c] - zt * g.u[c];
      }
    }
  }
};

/* The step of one fiber: the velocities 'now' of the configuration s, and
   with order 2 those 'vel' of the configuration half a step on (explicit
   midpoint for the motion in the flow, same loads); with order 1 vel = now.
   The chain is left assembled for the configuration of vel. */
class Step {
 public:
  Chain chain;
  std::vector<double> now, vel;    // 6 per segment: v, omega
  std::vector<double> disp;        // 3 per segment: displacement of the step
  int worst_joint = -1;            // joint opened most by the step (tail index k+1)
  double worst_gap = 0.0;          // that opening, in radii of segment k+1

  bool solve(const Segment *s, int N, const double *hess, double dt, const Flow &flow, int order)
  {
    build(s, N, hess, dt);
    if (!chain.factor() || !chain.velocities(s, &flow, now.data())) return false;
    if (order == 1) {
      first_order();
      return true;
    }
    mid.assign(s, s + N);
    for (int k = 0; k < N; k++) {
      Segment &g = mid[k];
      const double *v = &now[6 * k], *w = &now[6 * k + 3];
      const double rot[3] = {0.5 * dt * w[0], 0.5 * dt * w[1], 0.5 * dt * w[2]};
      FiberMath::quat_rotate_by(g.q, rot);
      FiberMath::quat_axis(g.q, g.p);
      for (int c = 0; c < 3; c++) g.r[c] += 0.5 * dt * v[c];
      flow.at(g.r, g.u);
    }
    return chain.assemble(mid.data(), N, hess, dt) && chain.velocities(mid.data(), &flow, vel.data());
  }

  /* solve with order 1 in parts, for fibers factored and solved in groups
     (Chain::factor_group, Chain::apply_group): build, then the factors and the
     velocities into now, then first_order */
  void build(const Segment *s, int N, const double *hess, double dt)
  {
    now.resize(6 * N);
    vel.resize(6 * N);
    chain.build(s, N, hess, dt);
  }
  void first_order() { vel = now; }

  // the configuration the chain is assembled for (the midpoint with order 2)
  const Segment *assembled(const Segment *s, int order) const { return order == 2 ? mid.data() : s; }

  /* Advances by vel over dt and restores the joints exactly (rotations cannot
     keep them at finite dt); the correction keeps the mean position, or that
     of the first frozen segment, or else puts the point of the first pinned
     one where its pin velocity takes it.  disp gets each segment's displacement;
     worst_joint / worst_gap how far the step itself opened a joint. */
  void advance(const Segment *s, int N, double dt)
  {
    rn.resize(3 * N);
    pn.resize(3 * N);
    rp.resize(3 * N);
    disp.resize(3 * N);
    for (int k = 0; k < N; k++) {
      const double *v = &vel[6 * k], *w = &vel[6 * k + 3];
      const double rot[3] = {w[0] * dt, w[1] * dt, w[2] * dt};
      double q[4] = {s[k].q[0], s[k].q[1], s[k].q[2], s[k].q[3]};
      FiberMath::quat_rotate_by(q, rot);
      FiberMath::quat_axis(q, &pn[3 * k]);
      for (int c = 0; c < 3; c++) rn[3 * k + c] = s[k].r[c] + v[c] * dt;
    }
    int anchor = -1;
    for (int k = 0; k < N && anchor < 0; k++)
      if (s[k].frozen) anchor = k;
    for (int k = 0; k < N && anchor < 0; k++)
      if (s[k].pinned) anchor = k;
    worst_joint = -1;
    worst_gap = 0.0;
    for (int c = 0; c < 3; c++) rp[c] = 0.0;
    for (int k = 1; k < N; k++) {
      double gap2 = 0.0;
      for (int c = 0; c < 3; c++) {
        rp[3 * k + c] = rp[3 * (k - 1) + c] + s[k - 1].l * pn[3 * (k - 1) + c] + s[k].l * pn[3 * k + c];
        const double before = s[k - 1].r[c] + s[k - 1].l * s[k - 1].p[c] - (s[k].r[c] - s[k].l * s[k].p[c]);
        const double after = rn[3 * (k - 1) + c] + s[k - 1].l * pn[3 * (k - 1) + c] -
            (rn[3 * k + c] - s[k].l * pn[3 * k + c]);
        gap2 += (after - before) * (after - before);
      }
      const double g = std::sqrt(gap2) / s[k].b;
      if (g > worst_gap) worst_gap = g, worst_joint = k;
    }
    double shift[3] = {0.0, 0.0, 0.0};
    for (int c = 0; c < 3; c++) {
      if (anchor >= 0 && s[anchor].frozen)
        shift[c] = rn[3 * anchor + c] - rp[3 * anchor + c];
      else if (anchor >= 0)
        // the pinned point lands where its velocity takes it, r + s p + w dt (the
        // centre's v dt would miss it by the turn of the arm, s (p' - p) - dt omega x s p)
        shift[c] = s[anchor].r[c] + s[anchor].pin_s * (s[anchor].p[c] - pn[3 * anchor + c]) +
            dt * s[anchor].pin_w[c] - rp[3 * anchor + c];
      else
        for (int k = 0; k < N; k++) shift[c] += (rn[3 * k + c] - rp[3 * k + c]) / N;
    }
    for (int k = 0; k < N; k++)
      for (int c = 0; c < 3; c++) disp[3 * k + c] = rp[3 * k + c] + shift[c] - s[k].r[c];
  }

 private:
  std::vector<Segment> mid;
  std::vector<double> rn, pn, rp;
};

/* Particle stress sum of one fiber at velocities vw (6 per segment): moments
   of the hydrodynamic + pair/fix forces about the fiber centre (for free
   segments these sum to the joint virial) plus the segments' own stresslets.
   Adds into st. */
inline void add_stress(const Segment *s, int N, const double *vw, const Flow &flow,
                       double st[3][3])
{
  double rc[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < N; k++)
    for (int c = 0; c < 3; c++) rc[c] += s[k].r[c] / N;
  for (int k = 0; k < N; k++) {
    const Segment &g = s[k];
    const double *v = &vw[6 * k], *w = &vw[6 * k + 3];
    double fh[3];
    for (int r = 0; r < 3; r++) {
      fh[r] = g.f[r];
      if (g.stiff)
        for (int c = 0; c < 3; c++) fh[r] -= g.K[r][c] * v[c] + g.K[r][3 + c] * w[c];
      for (int c = 0; c < 3; c++) {
        const double zt = g.zt_perp * (r == c) + (g.zt_par - g.zt_perp) * g.p[r] * g.p[c];
        fh[r] += zt * (g.u[c] - v[c]);
      }
    }
    const double dw[3] = {flow.Om[0] - w[0], flow.Om[1] - w[1], flow.Om[2] - w[2]};
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) st[r][c] += 0.5 * ((g.r[r] - rc[r]) * fh[c] + (g.r[c] - rc[c]) * fh[r]);
    FiberDrag::add_stresslet(g.drag, g.p, flow.E, dw, st);
  }
}

}    // namespace FiberChain

#endif
