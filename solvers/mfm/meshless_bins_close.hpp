// The ends of the steps with individual time steps (meshless_bins.hpp): the accumulated fluxes
// applied, the entropy switch (decided at the close or at the next geometry), gravity's kick and the
// trapezoidal position correction.
// Part of the one translation unit meshless.cpp, which includes it once, in its order.
#pragma once
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

// The ends of the steps of the active particles: accumulated fluxes applied, the entropy switch, the
// trapezoidal position correction. The switch's shock test (apply_entropy_switch) reads div v, which
// for a particle on a long step is that of its start: a particle the shock reached within its step
// then passed as unshocked and lost its shock heating (sedov_2d 64^2 mfm: u from the fluxes 50x the
// start's, set back to the adiabatic value; 27 such uses cost 6.8e-8 of the energy against 1.4e-9
// with global steps). So, unless the interval ends here, a candidate of the switch is decided when its
// next step's geometry gives its new volume (decide_entropy_switch): the same test on the mean
// compression over the two geometries' interval.
template <int Dim>
void Meshless<Dim>::close_steps(Tick now, bool last) {
  std::int64_t switched = 0;
  for (const std::uint32_t i : active_) {
    const double dt = tl_.span(bins_.begin(i), now);
    const double u0 = u_of(i);
    Cons& d = acc_[i];
    if (!frozen_flag_.empty() && frozen_flag_[i]) {  // the wall layer keeps its state (class comment)
      d = Cons{};
      if (mfv_tracer()) acc_tracer_[i] = 0;
      continue;
    }
    const Vec3 p_start = p_[i];
    const double tracer = mfv_tracer() ? m_[i] * c_[i] + acc_tracer_[i] : 0.0;  // m c after the step
    if (set_.motion == FaceMotion::mfv) m_[i] += d[0];
    if (mfv_tracer()) {
      c_[i] = tracer / m_[i];
      acc_tracer_[i] = 0;
    }
    for (int a = 0; a < Dim; ++a) p_[i][a] += d[1 + a];
    E_[i] += d[Dim + 1];
    d = Cons{};
    if (set_.entropy_switch) {
      // A step that would end with u <= 0 takes the switch's adiabatic value whatever its shock test.
      // In a cold converging flow (noh_2d) E - KE is a small difference that a long step's summed
      // fluxes can overshoot, and the shock test declines there because any compression is
      // "supersonic" as c_s -> 0; the global step, refreshed at every small step, does not overshoot.
      if (!(u_of(i) > 0) && u0 > 0) {
        take_adiabatic(i, u0, dt);
        ++switched;
      } else if (last) {
        switched += apply_entropy_switch(i, u0, dt);
      } else if (switch_candidate(i, u0, ws_.divv[i])) {
        pending_switch_.push_back({i, u0, dt});
      }
    }
    if (gravity_) {
      // The drift has followed the free fall, x0 + v0 dt + g dt^2 / 2, with vdrift_ = v0 + g dt now; the
      // trapezoidal correction adds the hydro part, dt (v_hydro - v0) / 2, as the global step's drift.
      // Then the global step's kick over this particle's step (gravity_kick): p += m g dt, with the
      // work of the step's mean momentum.
      const Vec3& g = gravity_->g;
      double work = 0;
      for (int a = 0; a < Dim; ++a) {
        x_[i][a] += 0.5 * dt * (p_[i][a] / m_[i] - (vdrift_[i][a] - dt * g[a]));
        p_[i][a] += dt * m_[i] * g[a];
        work += g[a] * 0.5 * (p_start[a] + p_[i][a]);
        vdrift_[i][a] = p_[i][a] / m_[i];
      }
      E_[i] += dt * work;
    } else {
      for (int a = 0; a < Dim; ++a) {
        const double v1 = p_[i][a] / m_[i];
        x_[i][a] += 0.5 * dt * (v1 - vdrift_[i][a]);
        vdrift_[i][a] = v1;
      }
    }
    wall_reflections_ += fold_particle(i);
  }
  entropy_uses_ += switched;
  std::sort(pending_switch_.begin(), pending_switch_.end(),
            [](const PendingSwitch& a, const PendingSwitch& b) { return a.i < b.i; });
}

// A candidate of the entropy switch (close_steps) decided at its new geometry, at time tg: shocked if
// its mean compression since its last geometry, ln(rho_new / rho_old) / (tg - t_old), is faster than
// the test's 0.5 c0 / H (H15 §2.5, as apply_entropy_switch); else the adiabatic value of its step.
template <int Dim>
void Meshless<Dim>::decide_entropy_switch(std::uint32_t i, double tg) {
  const auto it = std::lower_bound(pending_switch_.begin(), pending_switch_.end(), i,
                                   [](const PendingSwitch& p, std::uint32_t k) { return p.i < k; });
  if (it == pending_switch_.end() || it->i != i) return;
  const double rho_old = base_[i].w[0], rho_new = m_[i] / ws_.vol[i], span = tg - t_geometry_[i];
  const double c0 = std::sqrt(gamma_ * (gamma_ - 1) * it->u0);
  const bool shocked = std::log(rho_new / rho_old) * H_[i] > 0.5 * c0 * span;
  if (!shocked) {
    take_adiabatic(i, it->u0, it->dt);
    ++entropy_uses_;
  }
  pending_switch_.erase(it);
}

}  // namespace
}  // namespace hb::mfm
