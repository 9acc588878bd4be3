// The step: kick-drift-kick leapfrog, the time step, health checks (positivity).
// Part of the one translation unit sph_solver.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/sph/sph_class.hpp"

namespace hb::sph {
namespace {

// ------------------------------------------------------------------------------------------------ step

template <int Dim>
double Sph<Dim>::next_dt() const {
  double dt = std::numeric_limits<double>::infinity();
  const std::size_t n = x_.size();
#pragma omp parallel for schedule(static) reduction(min : dt) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i)
    if (vsig_[i] > 0) dt = std::min(dt, set_.cfl * ws_.pk[i].H / vsig_[i]);
  if (diffusion_) {
    // explicit diffusion: Delta t <= C Delta x^2 / D (effects.hpp diffusion_dt), Delta x the smallest
    // particle spacing (m / rho)^(1/d); the SPH Laplacian's largest eigenvalue ~ 5 D / Delta x^2 with
    // the cubic kernel on a lattice leaves a factor ~2 below its stability limit.
    double dmin = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) dmin = std::min(dmin, std::pow(m_[i] / ws_.pk[i].rho, 1.0 / Dim));
    dt = std::min(dt, diffusion_dt(fx_, dmin, Dim));
  }
  if (set_.mixed_bins > 0) {  // the test device of option mixed_bins: the smallest of the divided limits
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i)
      if (vsig_[i] > 0) d = std::min(d, std::ldexp(set_.cfl * ws_.pk[i].H / vsig_[i], -mixed_slab(i)));
    dt = std::min(dt, d);
  }
  return dt;
}

template <int Dim>
void Sph<Dim>::step(double dt) {
  const std::size_t n = x_.size();
  const double t0 = cpu_seconds();
  const double hdt = 0.5 * dt;
  fit(vp_, n);
  fit(sp_, n);
  capture_frozen_state();
  std::int64_t floors = 0, folds = 0;
  // first half kick, drift, prediction (Springel 2005 eqs. 24-25)
#pragma omp parallel for schedule(static) reduction(+ : floors, folds) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < Dim; ++a) v_[i][a] += hdt * acc_[i][a];
    s_[i] = positive(s_[i], hdt * ds_[i], floors);
    for (int a = 0; a < Dim; ++a) x_[i][a] += dt * v_[i][a];
    folds += dom_.fold(x_[i], &v_[i]);
    Vec3 vp = v_[i];
    for (int a = 0; a < Dim; ++a) vp[a] += hdt * acc_[i][a];
    vp_[i] = vp;
    std::int64_t dummy = 0;
    sp_[i] = positive(s_[i], hdt * ds_[i], dummy);
  }
  floors_ += floors;
  wall_reflections_ += folds;
  for (std::size_t k = 0; k < frozen_.size(); ++k) {
    // the frozen wall layer neither drifts nor is kicked, and is seen at its held state
    const std::uint32_t i = frozen_[k];
    x_[i] = held_[k].x;
    v_[i] = vp_[i] = held_[k].v;
    s_[i] = sp_[i] = held_[k].s;
  }
  const double t1 = cpu_seconds();
  sec_update_ += t1 - t0;
  density(x_, vp_, sp_, H_, ws_);
  update_alpha(dt, ws_);
  const double t2 = cpu_seconds();
  sec_density_ += t2 - t1;
  forces(x_, ws_);
  const double t3 = cpu_seconds();
  sec_forces_ += t3 - t2;
  if (gravity_ || diffusion_) effect_rates(x_, ws_);
  const double t4 = cpu_seconds();
  floors = 0;
#pragma omp parallel for schedule(static) reduction(+ : floors) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < Dim; ++a) v_[i][a] += hdt * acc_[i][a];
    s_[i] = positive(s_[i], hdt * ds_[i], floors);
  }
  floors_ += floors;
  for (std::size_t k = 0; k < frozen_.size(); ++k) {
    v_[frozen_[k]] = held_[k].v;
    s_[frozen_[k]] = held_[k].s;
  }
  divv_old_ = ws_.divv;
  sec_update_ += cpu_seconds() - t4;
}

template <int Dim>
double Sph<Dim>::advance(double t_stop) {
  if (individual()) return advance_individual(t_stop);
  return global_step(
      t_stop, [&](double dt) { step(dt); },
      [&] {
        health_check();
        return next_dt();
      });
}

template <int Dim>
void Sph<Dim>::health_check() const {
  const std::size_t n = x_.size();
  const bool have_rho = ws_.pk.size() == n;
  auto ok = [&](std::size_t i) {
    bool good = std::isfinite(s_[i]) && s_[i] > 0 && m_[i] > 0;
    for (int a = 0; a < Dim; ++a) good = good && std::isfinite(v_[i][a]) && std::isfinite(x_[i][a]);
    if (have_rho) good = good && ws_.pk[i].rho > 0 && std::isfinite(ws_.pk[i].P) && ws_.pk[i].P > 0;
    return good;
  };
  std::int64_t bad = -1;
#pragma omp parallel for schedule(static) reduction(max : bad) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i)
    if (!ok(i)) bad = std::max(bad, std::int64_t(i));
  if (bad < 0) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (ok(i)) continue;
    for (int a = 0; a < Dim; ++a)
      if (!std::isfinite(v_[i][a]) || !std::isfinite(x_[i][a])) fail(i, "nan", v_[i][a]);
    if (!std::isfinite(s_[i])) fail(i, "nan", s_[i]);
    if (!(s_[i] > 0)) fail(i, psph() ? "internal_energy" : "entropy", s_[i]);
    if (have_rho && !(ws_.pk[i].rho > 0)) fail(i, "density", ws_.pk[i].rho);
    if (have_rho) fail(i, "pressure", ws_.pk[i].P);
    fail(i, "mass", m_[i]);
  }
}

}  // namespace
}  // namespace hb::sph
