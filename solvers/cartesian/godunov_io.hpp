// Output and I/O: the snapshot view, statistics, checkpoint save and load.
// Part of the one translation unit godunov.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/cartesian/godunov_class.hpp"

namespace hb::cartesian {
namespace {

template <int Dim>
Snapshot Godunov<Dim>::view() const {
  Snapshot s;
  s.time = t_;
  s.dim = Dim;
  const std::size_t n = std::size_t(blk_.n[0]) * blk_.n[1] * blk_.n[2];
  s.resize(n);
  double vol = 1;
  for (int d = 0; d < Dim; ++d) vol *= dx_[d];
  const double h = std::pow(vol, 1.0 / Dim);
  for (int k = 0; k < blk_.n[2]; ++k)
    for (int j = 0; j < blk_.n[1]; ++j)
      for (int i = 0; i < blk_.n[0]; ++i) {
        const std::int64_t id = interior_id(i, j, k);
        const std::ptrdiff_t c = cell_index(i, j, k);
        s.x[id] = centre(i, j, k);
        Vec3 v{0, 0, 0};
        for (int d = 0; d < Dim; ++d) v[d] = w_[1 + d][c];
        s.v[id] = v;
        s.volume[id] = vol;
        s.rho[id] = w_[0][c];
        s.mass[id] = w_[0][c] * vol;
        s.P[id] = w_[NV - 1][c];
        s.u[id] = w_[NV - 1][c] / ((gamma_ - 1) * w_[0][c]);
        s.h[id] = h;
        s.id[id] = std::uint64_t(id);
      }
  if (scalar_) {
    s.scalar.resize(n);
    for (int k = 0; k < blk_.n[2]; ++k)
      for (int j = 0; j < blk_.n[1]; ++j)
        for (int i = 0; i < blk_.n[0]; ++i)
          s.scalar[interior_id(i, j, k)] = sc_[cell_index(i, j, k)] / u_[0][cell_index(i, j, k)];
  }
  return s;
}

template <int Dim>
StepStats Godunov<Dim>::stats() const {
  StepStats st;
  st.steps = steps_;
  st.element_updates = updates_;
  st.phase_seconds["fluxes"] = sec_fluxes_;
  st.phase_seconds["primitives"] = sec_primitives_;
  st.phase_seconds["boundaries"] = sec_boundaries_;
  st.phase_seconds["positivity_fix"] = sec_fixes_;
  if (set_.integrator == Integrator::muscl_hancock) st.phase_seconds["predict"] = sec_predict_;
  if (gravity_) st.phase_seconds["effect:gravity.uniform"] = sec_gravity_;
  if (scalar_) st.phase_seconds["effect:scalar"] = sec_scalar_;
  // Viscosity and conduction share one face loop: listed together, each is charged half of it.
  if (diffusion_) {
    const bool both = has_viscosity_ && has_conduction_;
    if (has_viscosity_) st.phase_seconds["effect:viscosity"] = both ? 0.5 * sec_viscosity_ : sec_viscosity_;
    if (has_conduction_) st.phase_seconds["effect:conduction"] = both ? 0.5 * sec_viscosity_ : sec_viscosity_;
  }
  st.counters["hlle_fallbacks"] = fallbacks_;
  st.counters["first_order_fixes"] = first_order_fixes_;
  if (set_.integrator == Integrator::muscl_hancock) st.counters["predictor_fallbacks"] = predictor_fallbacks_;
  st.last_dt = dt_next_;
  std::size_t bytes = 0;
  for (const Arrays* a : {&u_, &u1_, &w_})
    for (auto& v : *a) bytes += v.capacity() * sizeof(double);
  for (auto& s : scratch_) bytes += s.capacity() * sizeof(double);
  st.bytes = bytes;
  return st;
}

template <int Dim>
void Godunov<Dim>::save(Checkpoint& c) const {
  c.put_string("solver", "cartesian");
  c.put_int("cartesian.dim", Dim);
  c.put("cartesian.shape", std::vector<std::int64_t>{blk_.n[0], blk_.n[1], blk_.n[2]});
  c.put_scalar("cartesian.time", t_);
  c.put_int("cartesian.steps", steps_);
  c.put_int("cartesian.element_updates", updates_);
  c.put_int("cartesian.hlle_fallbacks", fallbacks_);
  c.put_int("cartesian.predictor_fallbacks", predictor_fallbacks_);
  c.put_int("cartesian.first_order_fixes", first_order_fixes_);
  const std::size_t n = std::size_t(blk_.n[0]) * blk_.n[1] * blk_.n[2];
  for (int v = 0; v < NV; ++v) {
    std::vector<double> a(n);
    for (int k = 0; k < blk_.n[2]; ++k)
      for (int j = 0; j < blk_.n[1]; ++j)
        for (int i = 0; i < blk_.n[0]; ++i) a[interior_id(i, j, k)] = u_[v][cell_index(i, j, k)];
    c.put("cartesian.U" + std::to_string(v), std::move(a));
  }
  if (scalar_) {
    std::vector<double> a(n);
    for (int k = 0; k < blk_.n[2]; ++k)
      for (int j = 0; j < blk_.n[1]; ++j)
        for (int i = 0; i < blk_.n[0]; ++i) a[interior_id(i, j, k)] = sc_[cell_index(i, j, k)];
    c.put("cartesian.scalar0", std::move(a));
  }
}

template <int Dim>
void Godunov<Dim>::load(const Checkpoint& c) {
  if (c.integer("cartesian.dim") != Dim) throw ConfigError(c.file, "cartesian.dim", "a checkpoint of this dimension");
  const auto& shape = c.ints("cartesian.shape");
  for (int d = 0; d < 3; ++d)
    if (shape.at(d) != blk_.n[d]) throw ConfigError(c.file, "cartesian.shape", "the mesh of the scene being restarted");
  t_ = c.scalar("cartesian.time");
  steps_ = c.counter("cartesian.steps");
  updates_ = c.counter("cartesian.element_updates");
  fallbacks_ = c.counter("cartesian.hlle_fallbacks");
  predictor_fallbacks_ = c.counter("cartesian.predictor_fallbacks");
  first_order_fixes_ = c.counter("cartesian.first_order_fixes");
  const std::size_t n = std::size_t(blk_.n[0]) * blk_.n[1] * blk_.n[2];
  for (int v = 0; v < NV; ++v) {
    const auto& a = c.reals("cartesian.U" + std::to_string(v));
    if (a.size() != n) throw ConfigError(c.file, "cartesian.U" + std::to_string(v), std::to_string(n) + " values");
    for (int k = 0; k < blk_.n[2]; ++k)
      for (int j = 0; j < blk_.n[1]; ++j)
        for (int i = 0; i < blk_.n[0]; ++i) u_[v][cell_index(i, j, k)] = a[interior_id(i, j, k)];
  }
  if (scalar_) {
    const auto& a = c.reals("cartesian.scalar0");
    if (a.size() != n) throw ConfigError(c.file, "cartesian.scalar0", std::to_string(n) + " values");
    for (int k = 0; k < blk_.n[2]; ++k)
      for (int j = 0; j < blk_.n[1]; ++j)
        for (int i = 0; i < blk_.n[0]; ++i) sc_[cell_index(i, j, k)] = a[interior_id(i, j, k)];
  }
  update_dt();
}

}  // namespace
}  // namespace hb::cartesian
