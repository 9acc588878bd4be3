// Effects: gravity, viscosity and conduction rates of the SPH particles.
// Part of the one translation unit sph_solver.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/sph/sph_class.hpp"

namespace hb::sph {
namespace {

// ------------------------------------------------------------------------------------------------ effects

// Adds the listed effects' rates to those of the force pass: the physical diffusion pair pass
// (interactions.hpp diffusion_pair, with the predicted state of the density pass) and the uniform
// acceleration g. Pairs are taken as in forces(): the lower index first from both sides, so each pair's
// numbers enter both particles with opposite signs; wall mirror images are skipped (free-slip,
// adiabatic walls, as the other solvers' diffusion), and so are a particle's own periodic images (their
// contributions cancel in pairs).
template <int Dim>
void Sph<Dim>::effect_rates(const std::vector<Vec3>& pos, Workspace& w) {
  const std::size_t n = pos.size();
  if (diffusion_ && !diffusion_in_pairs_) {
    const double t0 = cpu_seconds();
    const double nu = fx_.viscosity ? fx_.viscosity->nu : 0.0, chi = fx_.conduction ? fx_.conduction->chi : 0.0;
    const Kernel kernel = kernel_;
    const double gm1 = gamma_ - 1;
    auto part = [&](std::uint32_t i) { return diffusion_part(i, w); };
#pragma omp parallel for schedule(dynamic, 256) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      std::array<double, Dim> F{};
      double e = 0;
      const DiffusionPart pi = part(std::uint32_t(i));
      for (std::uint32_t k = w.lists.off[i]; k < w.lists.off[i + 1]; ++k) {
        const std::uint32_t j = neighbour_index(w.lists.nb[k]);
        const std::uint8_t code = neighbour_image(w.lists.nb[k]);
        if (xf_[code].mirror || j == i) continue;
        const Vec3 d = dom_.displacement(pos[i], pos[j], code);
        const double Hm = std::max(pi.H, w.pk[j].H);
        if (!(dot(d, d) < Hm * Hm)) continue;
        if (i < j) {
          const DiffusionResult<Dim> r = diffusion_pair<Dim>(pi, part(j), d, kernel, nu, chi);
          for (int a = 0; a < Dim; ++a) F[a] += r.F[a];
          e += r.eA;
        } else {
          const Vec3 dj = dom_.displacement(pos[j], pos[i], ParticleDomain::inverse(code));
          const DiffusionResult<Dim> r = diffusion_pair<Dim>(part(j), pi, dj, kernel, nu, chi);
          for (int a = 0; a < Dim; ++a) F[a] -= r.F[a];
          e += r.eB;
        }
      }
      const double im = 1 / m_[i];
      for (int a = 0; a < Dim; ++a) acc_[i][a] += F[a] * im;
      const double du = e * im;
      ds_[i] += psph() ? du : gm1 * du / std::pow(pi.rho, gm1);
    }
    sec_diffusion_ += cpu_seconds() - t0;
  }
  if (gravity_) {
    const double t0 = cpu_seconds();
    const Vec3 g = gravity_->g;
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < Dim; ++a) acc_[i][a] += g[a];
    sec_gravity_ += cpu_seconds() - t0;
  }
}

// What the diffusion pair reads of particle i: its Part of the density pass (predicted while it is
// inactive), and the div v of its last density pass (checkpointed as divv_base_, so that a restart,
// which recomputes the workspace, sees the same numbers).
template <int Dim>
DiffusionPart Sph<Dim>::diffusion_part(std::uint32_t i, const Workspace& w) const {
  const Part& p = w.pk[i];
  DiffusionPart d;
  d.v = p.v;
  d.m = p.m;
  d.H = p.H;
  d.rho = p.rho;
  d.u = p.u;
  d.divv = diffusion_in_pairs_ && !is_active_.empty() && !is_active_[i] ? divv_base_[i] : w.divv[i];
  return d;
}

// Individual steps: the diffusion pair of i and j (d = x_j - x_i as i sees it) added to i's share of
// the pair, evaluated with the lower index as A as the hydro pair is (pair_seen_from), so that i's
// share is exactly minus j's; wall mirrors and i's own images take none (effect_rates).
template <int Dim>
void Sph<Dim>::add_diffusion(std::size_t i, std::uint32_t j, const Vec3& d, std::uint8_t code,
                             const std::vector<Vec3>& pos, const Workspace& w, PairShare& out) const {
  const double nu = fx_.viscosity ? fx_.viscosity->nu : 0.0, chi = fx_.conduction ? fx_.conduction->chi : 0.0;
  const std::uint32_t ii = std::uint32_t(i);
  if (i < j) {
    const DiffusionResult<Dim> r =
        diffusion_pair<Dim>(diffusion_part(ii, w), diffusion_part(j, w), d, kernel_, nu, chi);
    for (int a = 0; a < Dim; ++a) out.F[a] += r.F[a];
    out.ei += r.eA;
    out.ej += r.eB;
  } else {
    const Vec3 dj = dom_.displacement(pos[j], pos[i], ParticleDomain::inverse(code));
    const DiffusionResult<Dim> r =
        diffusion_pair<Dim>(diffusion_part(j, w), diffusion_part(ii, w), dj, kernel_, nu, chi);
    for (int a = 0; a < Dim; ++a) out.F[a] -= r.F[a];
    out.ei += r.eB;
    out.ej += r.eA;
  }
}

}  // namespace
}  // namespace hb::sph
