// Set-up: particles from the scene, walls, outflow buffers, the first density pass; settling of a glass.
// Part of the one translation unit sph_solver.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/sph/sph_class.hpp"

namespace hb::sph {
namespace {

// ------------------------------------------------------------------------------------------------ init

template <int Dim>
void Sph<Dim>::init(const Scene& scene, const SolverOptions&) {
  if (scene.dim != Dim) throw ConfigError(scene.file, "dimension", "sph solver built for another dimension");
  gamma_ = scene.gamma;
  kernel_ = Kernel(set_.kernel, Dim);
  n_target_ = set_.neighbours > 0 ? set_.neighbours : default_neighbours(set_.kernel, Dim);
  da_eps_ = dehnen_aly_epsilon(set_.kernel, Dim, n_target_);
  const ElementSet e = start_particles(scene, Dim);
  const std::size_t n = e.size();
  x_ = e.x;
  m_ = e.mass;
  v_.assign(n, Vec3{0, 0, 0});
  s_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < Dim; ++a) v_[i][a] = e.w[i].v[a];
    s_[i] = e.w[i].P / ((gamma_ - 1) * e.w[i].rho);  // u
  }
  first_supports(e, n_target_, Dim);
  // Settling needs uniform pressure: not under a non-zero gravity (a listed g = 0 changes nothing, so
  // that a zero-gravity run stays bit-identical to hydro only).
  const bool weighed = scene.effect_params.gravity && norm(scene.effect_params.gravity->g) > 0;
  // A restart takes the settled positions from its checkpoint: the sweeps are counted, not redone.
  const bool settled = !weighed && settles(scene, e);
  settle_sweeps_ = settled ? set_.settle : 0;
  if (settled && !restarting_) settle(scene, e);
  if (!psph()) {
    // entropy A = (gamma-1) u / rho^(gamma-1) from the SPH density (GADGET-2 converts so at start)
    density(x_, v_, s_, H_, ws_);  // tsph: y = rho does not depend on s
    for (std::size_t i = 0; i < n; ++i) s_[i] = (gamma_ - 1) * s_[i] / std::pow(ws_.pk[i].rho, gamma_ - 1);
  }
  const bool constant = set_.av_switch == ViscositySwitch::none;
  alpha_.assign(n, constant ? set_.alpha_max : set_.alpha_min);
  acc_.assign(n, Vec3{0, 0, 0});
  ds_.assign(n, 0.0);
  vsig_.assign(n, 0.0);
  health_check();
  density(x_, v_, s_, H_, ws_);
  start_effects(scene);
  // the frozen wall layer (see the member comment), from the supports of the first density pass
  freeze_wall_layer(scene, Dim, set_.wall_layer);
  start_scalar(scene);
  diffusion_in_pairs_ = individual() && diffusion_;
  divv_old_ = ws_.divv;
  update_alpha(0, ws_);
  forces(x_, ws_);
  if (gravity_ || diffusion_) effect_rates(x_, ws_);
  if (diffusion_in_pairs_) pair_diffusion_clock_.take();  // the set-up's pairs: its time is the set-up's
  dt_next_ = next_dt();
  if (!(dt_next_ >= dt_floor_)) fail(0, "dt", dt_next_);
}

// ------------------------------------------------------------------------------------------------ settling

// Settles a multi-D glass under this solver's own pressure forces before t = 0 (option `settle`, the
// number of sweeps). The shared particle glass (solvers/common/particle_sets.cpp) is relaxed with its own
// cubic-spline repulsion, not with these SPH forces, so it is no SPH equilibrium: a uniform fluid at
// rest on it (the KHI box with U = 0 and no seed, 64^2, cubic) develops velocity noise of 0.04 = 2% of
// c_s by t = 0.05, and 0.06 (3%) where it is stretched to the KHI's density profile: 4-6 times the
// KHI seed of 0.01 (docs/sph.md). SPH codes start from glasses settled with their own kernel (GADGET-2's
// and SWIFT's glass files); this does the same in place. Applied only where the target state is a
// static SPH equilibrium: a smooth IC (no jump for particles to drift across) in uniform pressure and
// without gravity, where the exact pressure force vanishes and every SPH force is E0 error.
// Each sweep is one step of damped dynamics at rest: density and pressure force with the velocities
// of the IC held at zero, no viscosity or conductivity; w_i <- 0.9 (w_i + a_i dt_i), x_i += w_i dt_i
// with dt_i = 0.3 H_i / c_i (the fastest kernel-scale mode, omega ~ 3 c / H, stays within the leapfrog
// limit omega dt < 2), the move capped at 0.05 H_i. The friction (10% of w per sweep) damps every mode
// at least at that rate; plain steepest descent (w = a dt / 2 each sweep) reduced the rms residual
// |a| H / c^2 only 4x in 400 sweeps and went unstable at dt = 0.5 H / c, the damped sweeps 40x in
// 300 (1.9e-2 -> 4.8e-4, uniform KHI box, 64^2). u (psph) or A (tsph) is re-sampled from the IC at
// each new position, so the set relaxes toward uniform smoothed pressure with the IC's entropy profile,
// i.e. toward the IC's density. Afterwards v and u come from the IC at the settled positions; masses
// stay equal. Where it applies: settles().
template <int Dim>
bool Sph<Dim>::settles(const Scene& scene, const ElementSet& e) const {
  if (set_.settle <= 0 || Dim < 2 || scene.particle_lattice != "glass" || !scene.initial || !scene.initial->smooth())
    return false;
  const double P0 = e.w[0].P;
  for (std::size_t i = 0; i < e.size(); ++i)
    if (!(std::abs(e.w[i].P / P0 - 1) <= 1e-12)) return false;
  return true;
}

template <int Dim>
void Sph<Dim>::settle(const Scene& scene, const ElementSet& e) {
  const std::size_t n = x_.size();
  const double P0 = e.w[0].P;
  const InitialCondition& ic = *scene.initial;
  const double gm1 = gamma_ - 1;
  auto resample = [&](std::size_t i) {
    const double rho = ic.at(x_[i]).rho;
    s_[i] = psph() ? P0 / (gm1 * rho) : P0 / std::pow(rho, gamma_);
  };
  for (std::size_t i = 0; i < n; ++i) resample(i);
  const std::vector<Vec3> rest(n, Vec3{0, 0, 0});
  const double cond = set_.alpha_conduction;
  set_.alpha_conduction = 0;
  vsig_.assign(n, 0.0);
  std::vector<Vec3> vs(n, Vec3{0, 0, 0});  // the settling velocities w_i
  for (int it = 0; it < set_.settle; ++it) {
    density(x_, rest, s_, H_, ws_);
    for (std::size_t i = 0; i < n; ++i) ws_.pk[i].alpha = 0;
    forces(x_, ws_);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      const double H = ws_.pk[i].H, dt = 0.3 * H / ws_.pk[i].c;
      Vec3 dx{0, 0, 0};
      for (int a = 0; a < Dim; ++a) {
        vs[i][a] = 0.9 * (vs[i][a] + acc_[i][a] * dt);
        dx[a] = vs[i][a] * dt;
      }
      const double len = norm(dx), cap = 0.05 * H;
      if (len > cap) dx = (cap / len) * dx;
      x_[i] = x_[i] + dx;
      dom_.fold(x_[i], nullptr);
      resample(i);
    }
  }
  set_.alpha_conduction = cond;
  for (std::size_t i = 0; i < n; ++i) {
    const Primitive w = ic.at(x_[i]);
    for (int a = 0; a < Dim; ++a) v_[i][a] = w.v[a];
    s_[i] = w.P / (gm1 * w.rho);  // u
  }
}

}  // namespace
}  // namespace hb::sph
