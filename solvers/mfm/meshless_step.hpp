// The step: signal speeds and the time step, outflow removal, the update, health checks (positivity).
// Part of the one translation unit meshless.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

// Signal speeds (thesis eq. 3.18) from the centre states, for the first step.
template <int Dim>
void Meshless<Dim>::signal_speeds(const std::vector<Vec3>& pos, Workspace& w) const {
  const std::size_t n = pos.size();
  w.vsig.assign(n, 0.0);
#pragma omp parallel for schedule(dynamic, 256) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    const Prim& qi = w.pk[i].w;
    const double ci = std::sqrt(gamma_ * qi[NQ - 1] / qi[0]);
    double vs = 2 * ci;
    for (std::uint32_t k = w.lists.off[i]; k < w.lists.off[i + 1]; ++k) {
      const std::uint32_t j = neighbour_index(w.lists.nb[k]);
      const std::uint8_t code = neighbour_image(w.lists.nb[k]);
      Prim qj;
      image_state(j, code, w, qj);
      const Vec3 d = dom_.displacement(pos[i], pos[j], code);
      double vd = 0, r2 = 0;
      for (int a = 0; a < Dim; ++a) {
        vd += (qj[1 + a] - qi[1 + a]) * d[a];
        r2 += d[a] * d[a];
      }
      const double cj = std::sqrt(gamma_ * qj[NQ - 1] / qj[0]);
      vs = std::max(vs, ci + cj - std::min(0.0, vd / std::sqrt(r2)));
    }
    w.vsig[i] = vs;
  }
}

// Dual energy (H15 §2.5): the thermal energy E - KE is unreliable where it is a small fraction of
// the local kinetic energy; there, unless the flow is shocked (supersonic compression over the
// kernel), particle i takes the adiabatic value u0 exp(-(gamma-1) dt div v) from the start of its
// step. Returns whether it did.
template <int Dim>
bool Meshless<Dim>::apply_entropy_switch(std::size_t i, double u0, double dt) {
  if (!switch_candidate(i, u0, ws_.divv[i])) return false;
  take_adiabatic(i, u0, dt);
  return true;
}

// Cold (the thermal energy from E - KE a small fraction of the kinetic energy of the flow across
// the kernel) and not shocked (compression slower than supersonic over the kernel, from div v).
template <int Dim>
bool Meshless<Dim>::switch_candidate(std::size_t i, double u0, double divv) const {
  const double c0 = std::sqrt(gamma_ * (gamma_ - 1) * std::max(u0, 0.0));
  const bool cold = !(u_of(i) > 0.005 * ws_.vrel2[i]);
  const bool shocked = -divv * H_[i] > 0.5 * c0;
  return cold && !shocked && u0 > 0;
}

// Particle i's thermal energy set to u0 exp(-(gamma-1) dt div v), its momentum kept.
template <int Dim>
void Meshless<Dim>::take_adiabatic(std::size_t i, double u0, double dt) {
  const double ua = u0 * std::exp(-(gamma_ - 1) * dt * ws_.divv[i]);
  double v2 = 0;
  for (int a = 0; a < Dim; ++a) v2 += p_[i][a] * p_[i][a];
  E_[i] = m_[i] * ua + 0.5 * v2 / m_[i];
}

template <int Dim>
double Meshless<Dim>::next_dt(const Workspace& w) const {
  double dt = std::numeric_limits<double>::infinity();
  const std::size_t n = x_.size();
#pragma omp parallel for schedule(static) reduction(min : dt) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    // the signal speed of the last flux evaluation, or twice the new sound speed if larger
    const double u = u_of(i);
    const double c = std::sqrt(gamma_ * (gamma_ - 1) * std::max(u, 0.0));
    const double vs = std::max(w.vsig[i], 2 * c);
    if (vs > 0) dt = std::min(dt, std::ldexp(set_.cfl * H_[i] / vs, set_.mixed_bins > 0 ? -mixed_slab(i) : 0));
  }
  if (diffusion_) {
    // Delta t <= C Delta x^2 / D (effects.hpp), Delta x the smallest particle spacing V^{1/d}.
    double dmin = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i)
      dmin = std::min(dmin, std::pow(m_[i] / std::max(w.pk.empty() ? 1.0 : w.pk[i].w[0], 1e-300), 1.0 / Dim));
    dt = std::min(dt, diffusion_dt(fx_, dmin, Dim));
  }
  return dt;
}

// ------------------------------------------------------------------------------------------------ step

template <int Dim>
bool Meshless<Dim>::outside_outflow(const Vec3& x) const {
  for (int a = 0; a < Dim; ++a) {
    if (dom_.periodic[a]) continue;
    if ((x[a] < dom_.lo[a] && dom_.lo_kind[a] == BoundaryKind::outflow) ||
        (x[a] > dom_.hi[a] && dom_.hi_kind[a] == BoundaryKind::outflow))
      return true;
  }
  return false;
}

// An outflow wall lets the fluid leave: a particle that has crossed it is gone, with its mass, momentum
// and energy (as the mesh solvers' boundary fluxes carry them out; the conservation metrics then show
// the outflow, as they do for the meshes). Folding it back, as a wall does, would pile the leaving mass
// up at the wall (Einfeldt 1-2-3: L1(rho) 0.74 instead of 0.03). The zero-gradient mirror images keep
// supplying the neighbours beyond the wall. An outflow wall where the flow enters opens a gap, since
// no particles are created there (the metrics see only the particles).
template <int Dim>
void Meshless<Dim>::remove_outflowed() {
  const std::size_t n = x_.size();
  std::size_t keep = 0;
  std::vector<std::uint32_t> new_index;
  for (std::size_t i = 0; i < n; ++i) {
    if (outside_outflow(x_[i])) {
      if (new_index.empty()) {
        new_index.resize(n);
        for (std::size_t k = 0; k < i; ++k) new_index[k] = std::uint32_t(k);
      }
      new_index[i] = std::uint32_t(-1);
      continue;
    }
    if (!new_index.empty()) {
      new_index[i] = std::uint32_t(keep);
      x_[keep] = x_[i];
      p_[keep] = p_[i];
      m_[keep] = m_[i];
      E_[keep] = E_[i];
      H_[keep] = H_[i];
      if (scalar_) c_[keep] = c_[i];
    }
    ++keep;
  }
  if (keep == n) return;
  if (keep < 2) fail(0, "particles_left", double(keep));
  if (ws_.vsig.size() == n) {  // the signal speeds the next interval's time bins start from (individual steps)
    for (std::size_t i = 0; i < n; ++i)
      if (new_index[i] != std::uint32_t(-1)) ws_.vsig[new_index[i]] = ws_.vsig[i];
    ws_.vsig.resize(keep);
  }
  outflowed_ += std::int64_t(n - keep);
  x_.resize(keep);
  p_.resize(keep);
  m_.resize(keep);
  E_.resize(keep);
  H_.resize(keep);
  if (scalar_) c_.resize(keep);
  // The frozen layer sits at reflective walls, never beyond an outflow wall: only its indices shift.
  for (auto& f : frozen_) f = new_index[f];
}

template <int Dim>
void Meshless<Dim>::step(double dt) {
  const std::size_t n = x_.size();
  double t0 = cpu_seconds();
  // 1. predictor drift
  xh_.resize(n);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 y = x_[i];
    for (int a = 0; a < Dim; ++a) y[a] += 0.5 * dt * p_[i][a] / m_[i];
    dom_.fold(y, nullptr, true);  // half-step geometry only: an outflowing particle still counts
    xh_[i] = y;
  }
  // 2.-3. geometry and primitives at the half step
  compute_geometry(xh_, H_, ws_);
  primitives(ws_);
  double t1 = cpu_seconds();
  sec_geometry_ += t1 - t0;
  // 4. gradients and prediction (the velocity gradient also feeds the entropy switch at order 1)
  gradients(xh_, H_, ws_);
  if (set_.order >= 2) predict(dt, ws_);
  double t2 = cpu_seconds();
  sec_gradients_ += t2 - t1;
  // 5. fluxes
  fluxes(xh_, H_, ws_, cnt_);
  if (diffusion_) diffusion_fluxes(ws_);
  double t3 = cpu_seconds();
  sec_fluxes_ += t3 - t2;
  // 5b. MFV tracer fluxes, from the stored pair fluxes and c^n (upwind).
  std::vector<double> tracer;  // m c after the step (MFV with a scalar)
  if (scalar_ && set_.motion == FaceMotion::mfv) {
    const double ts = cpu_seconds();
    tracer.resize(n);
#pragma omp parallel for schedule(dynamic, 128) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      double d = 0;
      for (std::uint32_t k = ws_.lists.off[i]; k < ws_.lists.off[i + 1]; ++k) {
        const std::uint32_t j = neighbour_index(ws_.lists.nb[k]);
        const std::uint8_t code = neighbour_image(ws_.lists.nb[k]);
        const bool own = ParticleDomain::mirrored(code) || std::uint32_t(i) < j ||
                         (std::uint32_t(i) == j && code < ParticleDomain::inverse(code));
        const PairFlux<Dim>& f = own ? ws_.pair[k] : ws_.pair[ws_.partner[k]];
        // f.mass flows from the pair's owner to the other particle.
        const double c_other = own ? (xf_[code].inflow ? 0.0 : c_[j]) : c_[i];
        const double c_owner = own ? c_[i] : c_[j];
        d += (own ? -1.0 : 1.0) * f.mass * (f.mass >= 0 ? c_owner : c_other);
      }
      tracer[i] = m_[i] * c_[i] + dt * d;
    }
    sec_scalar_ += cpu_seconds() - ts;
  }
  // 6. update and drift
  std::vector<Vec3> p_start;
  if (gravity_) p_start = p_;
  struct Held {
    Vec3 x, p;
    double m, E;
  };
  std::vector<Held> held(frozen_.size());
  for (std::size_t k = 0; k < frozen_.size(); ++k) {
    const std::uint32_t i = frozen_[k];
    held[k] = {x_[i], p_[i], m_[i], E_[i]};
  }
  std::int64_t switched = 0;
#pragma omp parallel for schedule(static) reduction(+ : switched) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    const double m0 = m_[i];
    Vec3 v0{0, 0, 0};
    for (int a = 0; a < Dim; ++a) v0[a] = p_[i][a] / m0;
    const double u0 = u_of(i);
    if (set_.motion == FaceMotion::mfv) m_[i] += dt * ws_.dm[i];
    for (int a = 0; a < Dim; ++a) p_[i][a] += dt * ws_.dp[i][a];
    E_[i] += dt * ws_.dE[i];
    if (set_.entropy_switch) switched += apply_entropy_switch(i, u0, dt);
    Vec3 y = x_[i];
    for (int a = 0; a < Dim; ++a) y[a] += dt * 0.5 * (v0[a] + p_[i][a] / m_[i]);
    x_[i] = y;
  }
  entropy_uses_ += switched;
  if (gravity_) gravity_kick(dt, p_start);
  if (!tracer.empty()) {
    std::vector<double> c_held(frozen_.size());
    for (std::size_t k = 0; k < frozen_.size(); ++k) c_held[k] = c_[frozen_[k]];
    for (std::size_t i = 0; i < n; ++i) c_[i] = tracer[i] / m_[i];
    for (std::size_t k = 0; k < frozen_.size(); ++k) c_[frozen_[k]] = c_held[k];
  }
  for (std::size_t k = 0; k < frozen_.size(); ++k) {
    const std::uint32_t i = frozen_[k];
    x_[i] = held[k].x;
    p_[i] = held[k].p;
    m_[i] = held[k].m;
    E_[i] = held[k].E;
  }
  std::int64_t folds = 0;
#pragma omp parallel for schedule(static) reduction(+ : folds) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) folds += dom_.fold(x_[i], &p_[i], false);  // remove_outflowed() takes the rest
  wall_reflections_ += folds;
  sec_update_ += cpu_seconds() - t3;
}

template <int Dim>
double Meshless<Dim>::advance(double t_stop) {
  if (!(t_ < t_stop)) return t_;
  if (individual()) return advance_individual(t_stop);
  global_step(
      t_stop, [&](double dt) { step(dt); },
      [&] {
        health_check();
        return next_dt(ws_);  // from this step's workspace, indexed by the particles before removal
      });
  remove_outflowed();
  return t_;
}

template <int Dim>
void Meshless<Dim>::health_check(const std::vector<std::uint32_t>* subset) const {
  const std::size_t count = subset ? subset->size() : x_.size();
  auto at = [&](std::size_t k) { return subset ? std::size_t((*subset)[k]) : k; };
  std::int64_t bad = -1;
#pragma omp parallel for schedule(static) reduction(max : bad) if (count >= kParallelMin)
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = at(k);
    bool ok = m_[i] > 0 && std::isfinite(E_[i]) && u_of(i) > 0;
    for (int a = 0; a < Dim; ++a) ok = ok && std::isfinite(p_[i][a]) && std::isfinite(x_[i][a]);
    if (!ok) bad = std::max(bad, std::int64_t(k));
  }
  if (bad < 0) return;
  // report the first offending particle
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = at(k);
    for (int a = 0; a < Dim; ++a)
      if (!std::isfinite(p_[i][a]) || !std::isfinite(x_[i][a])) fail(i, "nan", p_[i][a]);
    if (!std::isfinite(E_[i])) fail(i, "nan", E_[i]);
    if (!(m_[i] > 0)) fail(i, "mass", m_[i]);
    if (!(u_of(i) > 0)) fail(i, "internal_energy", u_of(i));
  }
}

}  // namespace
}  // namespace hb::mfm
