// Set-up: cells from the scene, boundaries, the first time step.
// Part of the one translation unit godunov.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/cartesian/godunov_class.hpp"

namespace hb::cartesian {
namespace {

template <int Dim>
void Godunov<Dim>::init_cells(const Scene& scene, const Settings& s, const ElementSet& cells) {
  set_ = s;
  gamma_ = scene.gamma;
  bc_ = scene.boundary;
  const std::array<int, 3> shape = scene.grid_shape();
  if (scene.dim != Dim) throw ConfigError(scene.file, "dimension", "cartesian solver built for another dimension");
  blk_.ng = NG;
  blk_.n = {1, 1, 1};
  for (int d = 0; d < Dim; ++d) {
    blk_.n[d] = shape[d];
    if (shape[d] < 2) throw ConfigError(scene.file, "n", "at least 2 cells per axis");
    dx_[d] = scene.box.length(d) / shape[d];
    lo_[d] = scene.box.lo[d];
  }
  const std::ptrdiff_t sx = blk_.n[0] + 2 * NG;
  const std::ptrdiff_t sy = Dim > 1 ? blk_.n[1] + 2 * NG : 1;
  const std::ptrdiff_t sz = Dim > 2 ? blk_.n[2] + 2 * NG : 1;
  blk_.stride = {1, sx, sx * sy};
  ntot_ = std::size_t(sx * sy * sz);
  const std::size_t ncell = std::size_t(blk_.n[0]) * blk_.n[1] * blk_.n[2];
  if (cells.size() != ncell)
    throw ConfigError(scene.file, "n",
                      "IC builder gave " + std::to_string(cells.size()) + " cells, expected " + std::to_string(ncell));
  for (auto* a : {&u_, &u1_, &w_})
    for (auto& v : *a) v.assign(ntot_, 0.0);
  for (int k = 0; k < blk_.n[2]; ++k)
    for (int j = 0; j < blk_.n[1]; ++j)
      for (int i = 0; i < blk_.n[0]; ++i) {
        const std::int64_t id = interior_id(i, j, k);
        const Primitive& p = cells.w[id];
        for (int d = Dim; d < 3; ++d)
          if (p.v[d] != 0)
            throw ConfigError(scene.file, "initial",
                              "velocity along an axis the " + std::to_string(Dim) + "D mesh does not have");
        const Conserved q = to_conserved(p, gamma_);
        const std::ptrdiff_t c = cell_index(i, j, k);
        u_[0][c] = q.mass;
        for (int d = 0; d < Dim; ++d) u_[1 + d][c] = q.mom[d];
        u_[NV - 1][c] = q.energy;
      }
  threads_ = std::max(1, omp_get_max_threads());
  row_len_ = std::size_t(blk_.n[0]) + 1;
  // Per thread: two face rows for a sweep; in 3D the fused pass needs one x row, two y rows and two
  // planes of z face rows for its block of kFusedRows rows.
  const std::size_t fused = Dim == 3 ? std::size_t(3 + 2 * kFusedRows) * NV * row_len_ : 0;
  scratch_.assign(threads_, std::vector<double>(std::max(2 * NV * row_len_, fused), 0.0));
  t_ = 0;
  steps_ = updates_ = fallbacks_ = predictor_fallbacks_ = first_order_fixes_ = 0;
  sec_fluxes_ = sec_primitives_ = sec_boundaries_ = sec_predict_ = sec_fixes_ = 0;
  dt_floor_ = 1e-10 * std::max(scene.t_end, 1e-300);
  const EffectParams& fx = scene.effect_params;
  gravity_ = fx.gravity;
  gravity_axis_ = -1;
  if (gravity_)
    for (int d = 0; d < Dim; ++d)
      if ((*gravity_).g[d] != 0) gravity_axis_ = d;
  wall_ = {};
  if (gravity_axis_ >= 0) {
    wall_[gravity_axis_][0] = bc_[gravity_axis_].lo.kind == BoundaryKind::reflective;
    wall_[gravity_axis_][1] = bc_[gravity_axis_].hi.kind == BoundaryKind::reflective;
  }
  diffusion_ = fx.viscosity || fx.conduction;
  has_viscosity_ = fx.viscosity.has_value();
  has_conduction_ = fx.conduction.has_value();
  nu_ = fx.viscosity ? fx.viscosity->nu : 0.0;
  chi_ = fx.conduction ? fx.conduction->chi : 0.0;
  if (diffusion_) {
    double dxmin = dx_[0];
    for (int d = 1; d < Dim; ++d) dxmin = std::min(dxmin, dx_[d]);
    dt_diffusion_ = diffusion_dt(fx, dxmin, Dim);
    grad_.assign(Dim * Dim, std::vector<double>(ntot_, 0.0));
  }
  sec_gravity_ = sec_viscosity_ = sec_scalar_ = 0;
  scalar_ = fx.scalar.has_value();
  if (scalar_) {
    // rho c from the cell-average density and the point concentration at the centre (second order).
    sc_.assign(ntot_, 0.0);
    sc1_.assign(ntot_, 0.0);
    c_.assign(ntot_, 0.0);
    cp_.assign(ntot_, 0.0);
    for (int k = 0; k < blk_.n[2]; ++k)
      for (int j = 0; j < blk_.n[1]; ++j)
        for (int i = 0; i < blk_.n[0]; ++i) {
          const std::ptrdiff_t c = cell_index(i, j, k);
          sc_[c] = u_[0][c] * (fx.scalar->uniform ? *fx.scalar->uniform : scene.initial->scalar(centre(i, j, k)));
        }
  }
  update_dt();
}

}  // namespace
}  // namespace hb::cartesian
