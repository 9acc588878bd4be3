// Effects: viscous and conductive pair fluxes, the gravity kick.
// Part of the one translation unit meshless.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

// The viscous and conductive flux of the pair (a, b's image `code`, never mirrored here) into a, out
// of b (the class comment): a pure function of the two records taken in this order.
template <int Dim>
void Meshless<Dim>::diffusion_flux(const Pack& pa, const Pack& pb, std::uint8_t code, std::array<double, Dim>& mom,
                                   double& en) const {
  const double gm1 = gamma_ - 1;
  const Vec3 d3 = dom_.displacement(pa.x, pb.x, code);
  std::array<double, Dim> d;
  double r2 = 0;
  for (int k = 0; k < Dim; ++k) {
    d[k] = d3[k];
    r2 += d[k] * d[k];
  }
  const double r = std::sqrt(r2);
  // the effective face of the hydro fluxes (H15 eq. 18, with the SPH-like fallback)
  const std::array<double, Dim> A = effective_face(pa, pb, d, r, 1 / r).A;
  double G[Dim][Dim];  // G[p][q] = d v_q / d x_p at the face
  for (int q = 0; q < Dim; ++q) {
    double along = 0;
    for (int p = 0; p < Dim; ++p) {
      G[p][q] = 0.5 * (pa.g[(1 + q) * Dim + p] + pb.g[(1 + q) * Dim + p]);
      along += G[p][q] * d[p] / r;
    }
    const double corr = (pb.w[1 + q] - pa.w[1 + q]) / r - along;
    for (int p = 0; p < Dim; ++p) G[p][q] += corr * d[p] / r;
  }
  const double rho = 0.5 * (pa.w[0] + pb.w[0]);
  double div = 0;
  for (int p = 0; p < Dim; ++p) div += G[p][p];
  en = 0;
  double A2 = 0;
  for (int q = 0; q < Dim; ++q) {
    double t = 0;
    for (int p = 0; p < Dim; ++p) t += rho * nu_ * (G[p][q] + G[q][p] - (p == q ? 2.0 / 3.0 * div : 0.0)) * A[p];
    mom[q] = t;  // into a (out of b)
    en += t * 0.5 * (pa.w[1 + q] + pb.w[1 + q]);
    A2 += A[q] * A[q];
  }
  if (chi_ > 0) {
    const double ua = pa.w[NQ - 1] / (gm1 * pa.w[0]), ub = pb.w[NQ - 1] / (gm1 * pb.w[0]);
    en += rho * chi_ * (ub - ua) / r * std::sqrt(A2);
  }
}

template <int Dim>
void Meshless<Dim>::diffusion_fluxes(Workspace& w) {
  const double t0 = cpu_seconds();
  const std::size_t n = x_.size();
#pragma omp parallel for schedule(dynamic, 128) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    std::array<double, Dim> sp{};
    double se = 0;
    for (std::uint32_t k = w.lists.off[i]; k < w.lists.off[i + 1]; ++k) {
      const std::uint32_t j = neighbour_index(w.lists.nb[k]);
      const std::uint8_t code = neighbour_image(w.lists.nb[k]);
      if (ParticleDomain::mirrored(code)) continue;  // walls: free slip, adiabatic
      const bool own = std::uint32_t(i) < j || (std::uint32_t(i) == j && code < ParticleDomain::inverse(code));
      std::array<double, Dim> mom;
      double en;
      if (own) {
        diffusion_flux(w.pk[i], w.pk[j], code, mom, en);
        for (int a = 0; a < Dim; ++a) sp[a] += mom[a];
        se += en;
      } else {
        diffusion_flux(w.pk[j], w.pk[i], ParticleDomain::inverse(code), mom, en);
        for (int a = 0; a < Dim; ++a) sp[a] -= mom[a];
        se -= en;
      }
    }
    for (int a = 0; a < Dim; ++a) w.dp[i][a] += sp[a];
    w.dE[i] += se;
  }
  sec_diffusion_ += cpu_seconds() - t0;
}

template <int Dim>
void Meshless<Dim>::gravity_kick(double dt, const std::vector<Vec3>& p_start) {
  const double t0 = cpu_seconds();
  const std::size_t n = x_.size();
  const Vec3 g = gravity_->g;
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    double mom[Dim];
    for (int a = 0; a < Dim; ++a) mom[a] = p_[i][a];
    double e = 0;
    Vec3 zero{0, 0, 0};
    uniform_gravity_kick(m_[i], zero, g, Dim, dt, mom, e);
    // Work with the step's mean momentum (p^n + p^{n+1})/2: exact for a free fall, and zero for a
    // particle held in balance (the pressure's push and gravity's kick cancel within the step).
    double work = 0;
    for (int a = 0; a < Dim; ++a) {
      work += g[a] * 0.5 * (p_start[i][a] + mom[a]);
      p_[i][a] = mom[a];
      x_[i][a] += 0.5 * dt * dt * g[a];
    }
    E_[i] += dt * work;
  }
  sec_gravity_ += cpu_seconds() - t0;
}

}  // namespace
}  // namespace hb::mfm
