// The step: the VL2 predictor-corrector and MUSCL-Hancock integrators, the time step.
// Part of the one translation unit godunov.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/cartesian/godunov_class.hpp"

namespace hb::cartesian {
namespace {

// MUSCL-Hancock predictor in primitive variables (Toro 2009 eqs. 14.41-14.43 in unsplit form):
//   W^{n+1/2} = W - dt/2 sum_d A_d(W) dW_d / dx_d,
// dW_d the limited slope along d; A_d the primitive-variable Jacobian of the Euler equations. Where
// the prediction is not positive the cell keeps W^n (counted as predictor_fallbacks).
template <int Dim>
void Godunov<Dim>::predict_muscl_hancock(double dt) {
  const double t0 = phase_seconds();
  const int nx = blk_.n[0], ny = blk_.n[1], nz = blk_.n[2];
  const int rows = ny * nz;
  const auto W = cptrs(w_);
  const auto H = ptrs(u1_);
  const double gamma = gamma_;
  const Limiter lim = set_.limiter;
  std::array<double, 3> h{};
  std::array<std::ptrdiff_t, 3> st{};
  for (int d = 0; d < Dim; ++d) {
    h[d] = 0.5 * dt / dx_[d];
    st[d] = blk_.stride[d];
  }
  std::int64_t fixes = 0;
#pragma omp parallel for schedule(dynamic, 8) reduction(+ : fixes) if (ntot_ > 8192)
  for (int row = 0; row < rows; ++row) {
    const std::ptrdiff_t c0 = cell_index(0, row % ny, row / ny);
    for (int i = 0; i < nx; ++i) {
      const std::ptrdiff_t c = c0 + i;
      double w[NV], p[NV];
      for (int v = 0; v < NV; ++v) p[v] = w[v] = W[v][c];
      for (int d = 0; d < Dim; ++d) {
        double dw[NV];
        for (int v = 0; v < NV; ++v) dw[v] = limited_slope(lim, W[v][c] - W[v][c - st[d]], W[v][c + st[d]] - W[v][c]);
        const double vd = w[1 + d];
        p[0] -= h[d] * (vd * dw[0] + w[0] * dw[1 + d]);
        for (int e = 0; e < Dim; ++e) p[1 + e] -= h[d] * (vd * dw[1 + e]);
        p[1 + d] -= h[d] * (dw[NV - 1] / w[0]);
        p[NV - 1] -= h[d] * (vd * dw[NV - 1] + gamma * w[NV - 1] * dw[1 + d]);
      }
      const bool ok = p[0] > 0 && p[NV - 1] > 0;
      fixes += ok ? 0 : 1;
      for (int v = 0; v < NV; ++v) H[v][c] = ok ? p[v] : w[v];
    }
  }
  predictor_fallbacks_ += fixes;
  sec_predict_ += phase_seconds() - t0;
}

// After each update, cells left with rho <= 0 or P <= 0 (counted in the last sweep) get the
// first-order flux correction. It needs only the fluxes, from the stage's source states and W^n; for
// VL2's second stage, whose source is W^{n+1/2}, the update goes to u1_ (free once W^{n+1/2} is
// computed) so that U^n stays available for W^n, and the arrays are swapped after.
template <int Dim>
void Godunov<Dim>::step(double dt) {
  fill_ghosts(w_);
  const bool fix = set_.positivity_fix;
  // Gravity enters each stage from that stage's source state (w_, then W^{n+1/2}), after its fluxes.
  if (scalar_) scalar_concentration(sc_, w_, c_);
  if (set_.order == 1) {
    if (scalar_) scalar_sweeps(w_, w_, c_, c_, Limiter::none, sc_, sc_, dt);
    if (sweeps(w_, w_, Limiter::none, u_, u_, dt) > 0 && fix) first_order_fix(Limiter::none, true, w_, w_, w_, u_, dt);
    if (gravity_) add_gravity(w_, u_, dt);
  } else if (set_.integrator == Integrator::vl2) {
    // Stone & Gardiner (2009) §4.2: donor-cell fluxes to the half step, then PLM fluxes of the
    // half-step state for the full step from U^n.
    if (scalar_) scalar_sweeps(w_, w_, c_, c_, Limiter::none, sc_, sc1_, 0.5 * dt);
    if (sweeps(w_, w_, Limiter::none, u_, u1_, 0.5 * dt) > 0 && fix)
      first_order_fix(Limiter::none, true, w_, w_, w_, u1_, 0.5 * dt);
    if (gravity_) add_gravity(w_, u1_, 0.5 * dt);
    primitives(u1_, &w_, false);
    fill_ghosts(w_);
    if (scalar_) {
      scalar_concentration(sc1_, w_, c_);
      scalar_sweeps(w_, w_, c_, c_, set_.limiter, sc_, sc1_, dt);
      std::swap(sc_, sc1_);
    }
    if (sweeps(w_, w_, set_.limiter, u_, u1_, dt) > 0 && fix) {
      Arrays wn;
      for (int v = 0; v < NV; ++v) wn[v].assign(ntot_, 0.0);
      primitives(u_, &wn, false);
      fill_ghosts(wn);
      first_order_fix(set_.limiter, true, w_, w_, wn, u1_, dt);
    }
    if (gravity_) add_gravity(w_, u1_, dt);
    std::swap(u_, u1_);
  } else {
    predict_muscl_hancock(dt);
    if (gravity_) {
      // The predictor's half-step kick v += g dt/2 (Toro 2009 §15.2 for source terms in MUSCL-Hancock).
      auto H = ptrs(u1_);
      for (int k = 0; k < blk_.n[2]; ++k)
        for (int j = 0; j < blk_.n[1]; ++j)
          for (int i = 0; i < blk_.n[0]; ++i)
            for (int d = 0; d < Dim; ++d) H[1 + d][cell_index(i, j, k)] += 0.5 * dt * gravity_->g[d];
    }
    fill_ghosts(u1_);
    if (scalar_) {
      scalar_predict(dt);
      scalar_sweeps(u1_, w_, cp_, c_, set_.limiter, sc_, sc_, dt);
    }
    if (sweeps(u1_, w_, set_.limiter, u_, u_, dt) > 0 && fix) first_order_fix(set_.limiter, true, u1_, w_, w_, u_, dt);
    if (gravity_) add_gravity(u1_, u_, dt);
  }
  if (diffusion_) diffuse(dt);
}

template <int Dim>
double Godunov<Dim>::advance(double t_stop) {
  if (!(t_ < t_stop)) return t_;
  const StepClock clock = StepClock::plan(t_, dt_next_, t_stop);
  step(clock.dt);
  t_ = clock.end(t_, t_stop);
  ++steps_;
  updates_ += std::int64_t(blk_.n[0]) * blk_.n[1] * blk_.n[2];
  update_dt();
  return t_;
}

// W from U^{n+1}, the health check, and the next CFL step, which must stay above the floor
// (1e-10 of the scene's end time).
template <int Dim>
void Godunov<Dim>::update_dt() {
  const PrimitiveScan scan = primitives(u_, &w_, true);
  if (scan.bad > 0 || !(scan.rate < std::numeric_limits<double>::infinity())) report_failure(u_, w_);
  const double rate = scan.rate;
  dt_next_ = set_.cfl / rate;
  if (diffusion_) dt_next_ = std::min(dt_next_, dt_diffusion_);  // Delta t <= C Delta x^2 / nu joins the CFL step
  if (!(dt_next_ >= dt_floor_)) {
    FailureInfo f;
    f.step = steps_;
    f.time = t_;
    f.quantity = "dt";
    f.value = dt_next_;
    throw NumericalFailure(f);
  }
}

}  // namespace
}  // namespace hb::cartesian
