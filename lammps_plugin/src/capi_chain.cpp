/* C entry points to the per-fiber chain step of fix fiber/stokes
   (fiber_chain_solve.h, libfibercore), so that tests exercise exactly the
   code the fix runs, without LAMMPS. */
#include "fiber_chain_solve.h"

#include <vector>

namespace {

/* N segments: centres r (3N), quaternions q (4N), half-lengths l, semi-axes a,
   radii b, frozen flags; forces f (3N) and torques t (3N); flow u = G x + c
   (G row-major 9, c 3) in viscosity eta. */
std::vector<FiberChain::Segment> segments(int N, const double *r, const double *q, const double *l,
                                          const double *a, const double *b, const int *frozen,
                                          const double *f, const double *t, double eta,
                                          const FiberChain::Flow &flow)
{
  std::vector<FiberChain::Segment> s(N);
  for (int k = 0; k < N; k++) {
    FiberChain::Segment &g = s[k];
    g.frozen = frozen[k] != 0;
    for (int c = 0; c < 3; c++) g.r[c] = r[3 * k + c];
    for (int c = 0; c < 4; c++) g.q[c] = q[4 * k + c];
    FiberMath::quat_normalize(g.q);
    FiberMath::quat_axis(g.q, g.p);
    g.l = l[k];
    g.b = b[k];
    g.set_drag(FiberDrag::spheroid(eta, a[k], g.b));
    flow.at(g.r, g.u);
    for (int c = 0; c < 3; c++) {
      g.f[c] = f[3 * k + c];
      g.body[c] = 0.0;
      g.torque[c] = t[3 * k + c];
    }
  }
  return s;
}

FiberChain::Flow make_flow(const double G[9], const double c[3])
{
  double g[3][3];
  for (int k = 0; k < 9; k++) g[k / 3][k % 3] = G[k];
  FiberChain::Flow flow;
  flow.set(g, c);
  return flow;
}

}    // namespace

extern "C" {

/* One step of a fiber: the velocities vel (v, omega: 6N) that move it
   (order 1: of the start configuration; 2: of the midpoint), the
   displacement disp (3N) of each segment after the joints are restored, and
   the new quaternions qn (4N).  hess: joint Hessians (9 per joint).
   Returns 1, or 0 if the system is singular or the result not finite. */
int fibercore_chain_step(int N, const double *r, const double *q, const double *l, const double *a,
                         const double *b, const int *frozen, const double *f, const double *t,
                         const double *hess, double eta, const double G[9], const double c[3],
                         double dt, int order, double *vel, double *disp, double *qn)
{
  const auto flow = make_flow(G, c);
  const auto s = segments(N, r, q, l, a, b, frozen, f, t, eta, flow);
  FiberChain::Step step;
  if (!step.solve(s.data(), N, hess, dt, flow, order)) return 0;
  step.advance(s.data(), N, dt);
  for (int k = 0; k < N; k++) {
    for (int m = 0; m < 6; m++) vel[6 * k + m] = step.vel[6 * k + m];
    for (int m = 0; m < 3; m++) disp[3 * k + m] = step.disp[3 * k + m];
    double qk[4] = {s[k].q[0], s[k].q[1], s[k].q[2], s[k].q[3]};
    const double rot[3] = {dt * step.vel[6 * k + 3], dt * step.vel[6 * k + 4], dt * step.vel[6 * k + 5]};
    FiberMath::quat_rotate_by(qk, rot);
    for (int m = 0; m < 4; m++) qn[4 * k + m] = qk[m];
  }
  return 1;
}

/* The step of fibercore_chain_step with pins (fix fiber/grip implicit yes):
   segment k with pinned[k] != 0 has its point r + pin_s[k] p moving at
   pin_w (3 per segment); K (36 per segment, row-major, or null): the
   implicit loads F - K (v, omega) of a wall, on segments with a nonzero
   block.  The velocities vel (6N), displacements disp (3N) and the pin
   forces pin_force (3N, zero on unpinned segments) of the velocities.
   Returns 1, or 0 if singular or not finite. */
int fibercore_chain_pinned_step(int N, const double *r, const double *q, const double *l, const double *a,
                                const double *b, const int *frozen, const double *f, const double *t,
                                const double *hess, double eta, const double G[9], const double c[3],
                                double dt, int order, const int *pinned, const double *pin_s,
                                const double *pin_w, const double *K, double *vel, double *disp,
                                double *pin_force)
{
  const auto flow = make_flow(G, c);
  auto s = segments(N, r, q, l, a, b, frozen, f, t, eta, flow);
  for (int k = 0; k < N; k++) {
    for (int m = 0; m < 36 && K; m++) {
      s[k].K[m / 6][m % 6] = K[36 * k + m];
      s[k].stiff = s[k].stiff || K[36 * k + m] != 0.0;
    }
    s[k].pinned = pinned[k] != 0;
    s[k].pin_s = pin_s[k];
    for (int m = 0; m < 3; m++) s[k].pin_w[m] = pin_w[3 * k + m];
  }
  FiberChain::Step step;
  if (!step.solve(s.data(), N, hess, dt, flow, order)) return 0;
  step.advance(s.data(), N, dt);
  for (int k = 0; k < N; k++) {
    for (int m = 0; m < 6; m++) vel[6 * k + m] = step.vel[6 * k + m];
    for (int m = 0; m < 3; m++) disp[3 * k + m] = step.disp[3 * k + m], pin_force[3 * k + m] = step.chain.pin_force(k)[m];
  }
  return 1;
}

/* The linear response (v, omega: 6N) of a fiber, assembled once, to several
   load sets: nrhs sets of forces df (3N each) and torques dtq (3N each), no
   flow; the first load set f, t is the one the chain is assembled with
   (irrelevant to the matrix).  Returns 1, or 0 on failure. */
int fibercore_chain_response(int N, const double *r, const double *q, const double *l, const double *a,
                             const double *b, const int *frozen, const double *hess, double eta,
                             double dt, int nrhs, const double *df, const double *dtq, double *out)
{
  const double zero9[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0}, zero3[3] = {0, 0, 0};
  const std::vector<double> none(3 * N, 0.0);
  const auto flow = make_flow(zero9, zero3);
  const auto s = segments(N, r, q, l, a, b, frozen, none.data(), none.data(), eta, flow);
  FiberChain::Chain chain;
  if (!chain.assemble(s.data(), N, hess, dt)) return 0;
  for (int m = 0; m < nrhs; m++)
    if (!chain.apply_linear(s.data(), df + 3 * N * m, dtq + 3 * N * m, out + 6 * N * m)) return 0;
  return 1;
}

/* FiberChain::GROUP fibers of N segments each solved as fix fiber/stokes solves them
   together (Chain::apply_group): fiber m's geometry, loads and Hessians at offsets
   m 3N (r, f, t), m 4N (q), m N (l, a, b, frozen), m 9(N - 1) (hess).  With moving,
   the velocities in the flow G, c under the loads f, t; else the linear responses to
   them (no flow).  out: 6N per fiber.  Returns 1, or 0 on failure. */
int fibercore_chain_group(int N, const double *r, const double *q, const double *l, const double *a,
                          const double *b, const int *frozen, const double *f, const double *t,
                          const double *hess, double eta, const double G[9], const double c[3], double dt,
                          int moving, double *out)
{
  constexpr int NG = FiberChain::GROUP;
  const auto flow = make_flow(G, c);
  std::vector<std::vector<FiberChain::Segment>> s(NG);
  FiberChain::Chain chain[NG], *cp[NG];
  const FiberChain::Segment *sp[NG];
  const double *df[NG], *dtq[NG];
  double *res[NG];
  bool ok[NG];
  for (int m = 0; m < NG; m++) {
    s[m] = segments(N, r + 3 * N * m, q + 4 * N * m, l + N * m, a + N * m, b + N * m, frozen + N * m,
                    f + 3 * N * m, t + 3 * N * m, eta, flow);
    chain[m].build(s[m].data(), N, hess + 9 * (N - 1) * m, dt);
    cp[m] = &chain[m], sp[m] = s[m].data(), df[m] = f + 3 * N * m, dtq[m] = t + 3 * N * m, res[m] = out + 6 * N * m;
  }
  FiberChain::Chain::factor_group<NG>(cp, ok);
  for (int m = 0; m < NG; m++)
    if (!ok[m]) return 0;
  FiberChain::Chain::apply_group<NG>(cp, sp, moving ? &flow : nullptr, df, dtq, res, ok);
  for (int m = 0; m < NG; m++)
    if (!ok[m]) return 0;
  return 1;
}

int fibercore_chain_group_size() { return FiberChain::GROUP; }
}
