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
  stored_ = set_.pair_storage == 1 || (set_.pair_storage == -1 && Dim < 3);
  const ElementSet e = start_particles(scene, Dim);
  const std::size_t n = e.size();
  x_ = e.x;
  m_ = e.mass;
  p_.assign(n, Vec3{0, 0, 0});
  E_.resize(n);
  first_supports(e, n_target_, Dim);
  compute_geometry(x_, H_, ws_);
  if (set_.masses == Masses::matched) {
    // m_i = rho_IC(x_i) V_i where rho_IC varies by less than 1% over the kernel (H15's particles carry
    // any masses; this removes the volume noise of a glass from the initial density).
    std::vector<double> m_new(m_);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      const double ri = e.w[i].rho;
      bool smooth = true;
      for (std::uint32_t k = ws_.lists.off[i]; k < ws_.lists.off[i + 1] && smooth; ++k) {
        const std::uint32_t j = neighbour_index(ws_.lists.nb[k]);
        const Vec3 d = dom_.displacement(x_[i], x_[j], neighbour_image(ws_.lists.nb[k]));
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
  start_effects(scene);
  freeze_wall_layer(scene, Dim, 1.0);  // one support H (H15 §4.8; the class comment)
  nu_ = fx_.viscosity ? fx_.viscosity->nu : 0.0;
  chi_ = fx_.conduction ? fx_.conduction->chi : 0.0;
  if (scalar_ && set_.motion == FaceMotion::mfv) stored_ = true;  // from the next geometry on
  start_scalar(scene);
  health_check();
  primitives(ws_);
  signal_speeds(x_, ws_);
  dt_next_ = next_dt(ws_);
  if (!(dt_next_ >= dt_floor_)) fail(0, "dt", dt_next_);
}

}  // namespace
}  // namespace hb::mfm
