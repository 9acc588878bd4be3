// Set-up: particles from the scene, walls, outflow buffers, the first geometry and time step.
// Part of the one translation unit meshless.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

// ------------------------------------------------------------------------------------------------ init

template <int Dim>
void Meshless<Dim>::init(const Scene& scene, const SolverOptions&) {
  if (scene.dim != Dim) throw ConfigError(scene.file, "dimension", "meshless solver built for another dimension");
  gamma_ = scene.gamma;
  kernel_ = Kernel(set_.kernel, Dim);
  n_target_ = set_.neighbours > 0 ? set_.neighbours : default_neighbours(set_.kernel, Dim);
  da_eps_ = dehnen_aly_epsilon(set_.kernel, Dim, n_target_);
  // 1D outflow walls get buffers of their state (problems/outflow_buffer.hpp): the domain evolved is
  // the extended one, the one reported the scene's box.
  BufferedParticles bp = build_particles_with_outflow_buffers(scene);
  measured_ = bp;
  measured_.e = {};
  dom_ = ParticleDomain::from_scene(bp.scene);
  stored_ = set_.pair_storage == 1 || (set_.pair_storage == -1 && Dim < 3);
  double Lmax = 0;
  for (int a = 0; a < Dim; ++a) Lmax = std::max(Lmax, dom_.L[a]);
  H_cap_ = 2 * Lmax;
  dt_floor_ = 1e-10 * scene.t_end;
  // image transforms
  for (int c = 0; c < 125; ++c) {
    ImageTransform& t = xf_[c];
    for (int a = 0; a < Dim; ++a) {
      const int d = ParticleDomain::image_digit(std::uint8_t(c), a);
      if (d < 3) continue;
      t.mirror = true;
      const BoundarySide& side = d == 3 ? scene.boundary[a].lo : scene.boundary[a].hi;
      t.sx[a] = -1;
      if (side.kind == BoundaryKind::reflective) t.sv[a] = -1;
      if (side.kind == BoundaryKind::inflow) {
        t.inflow = true;
        t.inflow_state = side.inflow;
      }
    }
  }

  ElementSet e = std::move(bp.e);
  const std::size_t n = e.size();
  if (n < 2) throw ConfigError(scene.file, "n", "at least 2 particles");
  x_ = e.x;
  m_ = e.mass;
  p_.assign(n, Vec3{0, 0, 0});
  E_.resize(n);
  // First guess of H: the support that holds N neighbours at the particle's own IC density.
  H_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    H_[i] = std::min(H_cap_, std::pow(n_target_ * e.volume[i] / unit_ball_volume(Dim), 1.0 / Dim));
  compute_geometry(x_, H_, ws_);
  if (set_.masses == Masses::matched) {
    // m_i = rho_IC(x_i) V_i where rho_IC varies by less than 1% over the kernel (H15's particles carry
    // any masses; this removes the volume noise of a glass from the initial density).
    std::vector<double> m_new(m_);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      const double ri = e.w[i].rho;
      bool smooth = true;
      for (std::uint32_t k = ws_.nb_off[i]; k < ws_.nb_off[i + 1] && smooth; ++k) {
        const std::uint32_t j = neighbour_index(ws_.nb[k]);
        const Vec3 d = dom_.displacement(x_[i], x_[j], neighbour_image(ws_.nb[k]));
        if (dot(d, d) >= H_[i] * H_[i]) continue;
        smooth = std::abs(e.w[j].rho / ri - 1) <= 0.01;
      }
      if (smooth) m_new[i] = ri * ws_.vol[i];
    }
    m_.swap(m_new);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Primitive& w = e.w[i];
    const double u = w.P / ((gamma_ - 1) * w.rho);
    double v2 = 0;
    for (int a = 0; a < Dim; ++a) {
      p_[i][a] = m_[i] * w.v[a];
      v2 += w.v[a] * w.v[a];
    }
    E_[i] = m_[i] * (u + 0.5 * v2);
  }
  gravity_ = scene.effect_params.gravity;
  frozen_.clear();
  sec_gravity_ = sec_scalar_ = 0;
  if (gravity_) {
    for (int a = 0; a < Dim; ++a) {
      if (gravity_->g[a] == 0) continue;
      const bool lo = scene.boundary[a].lo.kind == BoundaryKind::reflective;
      const bool hi = scene.boundary[a].hi.kind == BoundaryKind::reflective;
      for (std::size_t i = 0; i < n; ++i)
        if ((lo && x_[i][a] - dom_.lo[a] < H_[i]) || (hi && dom_.hi[a] - x_[i][a] < H_[i]))
          frozen_.push_back(std::uint32_t(i));
    }
    std::sort(frozen_.begin(), frozen_.end());
    frozen_.erase(std::unique(frozen_.begin(), frozen_.end()), frozen_.end());
  }
  fx_ = scene.effect_params;
  diffusion_ = fx_.viscosity || fx_.conduction;
  nu_ = fx_.viscosity ? fx_.viscosity->nu : 0.0;
  chi_ = fx_.conduction ? fx_.conduction->chi : 0.0;
  sec_diffusion_ = 0;
  scalar_ = scene.effect_params.scalar.has_value();
  if (scalar_ && set_.motion == FaceMotion::mfv) stored_ = true;  // from the next geometry on
  if (scalar_) {
    c_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      c_[i] = scene.effect_params.scalar->uniform ? *scene.effect_params.scalar->uniform : scene.initial->scalar(x_[i]);
  }
  health_check();
  primitives(ws_);
  signal_speeds(x_, ws_);
  dt_next_ = next_dt(ws_);
  if (!(dt_next_ >= dt_floor_)) fail(0, "dt", dt_next_);
}

}  // namespace
}  // namespace hb::mfm
