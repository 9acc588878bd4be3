// Set-up: cells and generators from the scene, the first mesh.
// Part of the one translation unit moving_mesh.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/voronoi/moving_mesh_class.hpp"

namespace hb::voronoi {
namespace {

template <int Dim>
void Voronoi<Dim>::resize(int n) {
  n_ = n;
  for (auto* a : {&r_, &w_, &origin_, &qp_, &v_, &grho_, &gP_, &v1_, &dp_}) a->assign(n, Vec3{0, 0, 0});
  for (auto& g : gv_) g.assign(Dim > 0 ? n : 0, Vec3{0, 0, 0});
  blo_.assign(n, {});
  bhi_.assign(n, {});
  for (auto* a : {&qm_, &qe_, &rho_, &P_, &cs_, &rho1_, &P1_, &dm_, &de_}) a->assign(n, 0.0);
}

template <int Dim>
void Voronoi<Dim>::init_elements(const Scene& scene, const Settings& s, const ElementSet& cells) {
  if (scene.dim != Dim) throw ConfigError(scene.file, "dimension", "voronoi solver built for another dimension");
  set_ = s;
  scene_ = scene;
  gamma_ = scene.gamma;
  const int n = int(cells.size());
  if (n < 2) throw ConfigError(scene.file, "n", "at least 2 cells");
  if (n >= Face::kMaxCells) throw ConfigError(scene.file, "n", "fewer than 2^26 cells (the face record's index width)");
  resize(n);
  for (int i = 0; i < n; ++i) {
    r_[i] = cells.x[i];
    for (int d = Dim; d < 3; ++d) {
      r_[i][d] = 0;
      if (cells.w[i].v[d] != 0)
        throw ConfigError(scene.file, "initial",
                          "velocity along an axis the " + std::to_string(Dim) + "D mesh does not have");
    }
    wrap(r_[i]);
  }
  tess_ = make_tessellator(scene_);
  t_ = 0;
  steps_ = updates_ = hlle_fallbacks_ = recon_fallbacks_ = predictor_fallbacks_ = regularised_ = 0;
  first_order_retries_ = first_order_cells_ = cell_retries_ = 0;
  lo_order_ = false;
  sec_tess_ = sec_grad_ = sec_flux_ = sec_other_ = 0;
  rebuild_mesh();
  // Conserved totals of the Voronoi cells from the cell-averaged states.
  for (int i = 0; i < n; ++i) {
    const Conserved u = to_conserved(cells.w[i], gamma_);
    const double V = mesh_.volume[i];
    qm_[i] = u.mass * V;
    qp_[i] = V * u.mom;
    qe_[i] = u.energy * V;
  }
  dt_floor_ = 1e-10 * std::max(scene.t_end, 1e-300);
  gravity_ = scene.effect_params.gravity;
  sec_gravity_ = sec_scalar_ = 0;
  fx_ = scene.effect_params;
  diffusion_ = fx_.viscosity || fx_.conduction;
  nu_ = fx_.viscosity ? fx_.viscosity->nu : 0.0;
  chi_ = fx_.conduction ? fx_.conduction->chi : 0.0;
  sec_diffusion_ = 0;
  scalar_ = scene.effect_params.scalar.has_value();
  if (scalar_) {
    qs_.assign(n, 0.0);
    ds_.assign(n, 0.0);
    for (int i = 0; i < n; ++i)
      qs_[i] = qm_[i] * (scene.effect_params.scalar->uniform ? *scene.effect_params.scalar->uniform
                                                             : scene.initial->scalar(cells.x[i]));
  }
  if (individual() && set_.predict_frame != PredictFrame::cell)
    throw ConfigError("command line", "opt.predict_frame", "cell with timestep=individual");
  tl_ = TimeLine{};
  active_updates_ = sync_points_ = woken_ = adiabatic_closes_ = 0;
  primitives_and_check();
}

}  // namespace
}  // namespace hb::voronoi
