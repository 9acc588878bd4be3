// Output and I/O: the snapshot view, statistics, checkpoint save and load.
// Part of the one translation unit moving_mesh.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/voronoi/moving_mesh_class.hpp"

namespace hb::voronoi {
namespace {

template <int Dim>
Snapshot Voronoi<Dim>::view() const {
  Snapshot s;
  s.time = t_;
  s.dim = Dim;
  s.resize(n_);
  for (int i = 0; i < n_; ++i) {
    Vec3 x = mesh_.centroid[i];
    wrap(x);
    s.x[i] = x;
    s.v[i] = v_[i];
    s.volume[i] = mesh_.volume[i];
    s.mass[i] = qm_[i];
    s.rho[i] = rho_[i];
    s.P[i] = P_[i];
    s.u[i] = P_[i] / ((gamma_ - 1) * rho_[i]);
    s.h[i] = std::pow(mesh_.volume[i], 1.0 / Dim);
    s.id[i] = std::uint64_t(i);
  }
  if (scalar_) {
    s.scalar.resize(n_);
    for (int i = 0; i < n_; ++i) s.scalar[i] = qs_[i] / qm_[i];
  }
  return s;
}

template <int Dim>
StepStats Voronoi<Dim>::stats() const {
  StepStats st;
  st.steps = steps_;
  st.element_updates = updates_;
  st.phase_seconds["tessellation"] = sec_tess_;
  st.phase_seconds["gradients"] = sec_grad_;
  st.phase_seconds["fluxes"] = sec_flux_;
  st.phase_seconds["other"] = sec_other_;
  if (gravity_) st.phase_seconds["effect:gravity.uniform"] = sec_gravity_;
  if (scalar_) st.phase_seconds["effect:scalar"] = sec_scalar_;
  // Viscosity and conduction share one face loop: listed together, each is charged half of it.
  const double share = (fx_.viscosity && fx_.conduction) ? 0.5 : 1.0;
  if (fx_.viscosity) st.phase_seconds["effect:viscosity"] = share * sec_diffusion_;
  if (fx_.conduction) st.phase_seconds["effect:conduction"] = share * sec_diffusion_;
  st.counters["hlle_fallbacks"] = hlle_fallbacks_;
  st.counters["reconstruction_fallbacks"] = recon_fallbacks_;
  st.counters["predictor_fallbacks"] = predictor_fallbacks_;
  st.counters["regularised_cell_steps"] = regularised_;
  st.counters["first_order_retries"] = first_order_retries_;
  st.counters["first_order_cells"] = first_order_cells_;
  st.counters["first_order_cell_retries"] = cell_retries_;
  st.counters["second_pass_repairs"] = pass2_repairs_;
  st.counters["ghost_retries"] = tess_ ? tess_->ghost_retries : 0;
  st.counters["ghosts"] = std::int64_t(mesh_.ghosts);
  if (Dim == 3) st.counters["exact_circumcentres"] = tess_ ? tess_->exact_circumcentres : 0;
  st.counters["faces"] = std::int64_t(mesh_.faces.size());
  if (individual()) {
    st.counters["active_updates"] = active_updates_;
    st.counters["sync_points"] = sync_points_;
    st.counters["woken"] = woken_;
    st.counters["adiabatic_closes"] = adiabatic_closes_;
    st.time_bins = bins_.histogram();
    if (tess_ && tess_->local_builds > 0) {
      st.counters["local_mesh_builds"] = tess_->local_builds;
      st.counters["local_mesh_points"] = tess_->local_points;
      st.counters["local_mesh_rounds"] = tess_->local_rounds;
    }
  }
  st.last_dt = dt_;
  // Everything the solver holds, at capacity: the mesh (with the triangulation at its peak during a
  // build), per-cell state and scratch, per-face fluxes, the copy kept for a retried step.
  std::size_t bytes = mesh_.bytes() + keep_mesh_.bytes() - keep_mesh_.triangulation_bytes;
  for (auto* a : {&r_, &w_, &origin_, &qp_, &v_, &grho_, &gP_, &v1_, &dp_, &fp_, &keep_qp_, &keep_r_})
    bytes += a->capacity() * sizeof(Vec3);
  for (auto& g : gv_) bytes += g.capacity() * sizeof(Vec3);
  for (auto* a : {&qm_, &qe_, &rho_, &P_, &cs_, &rho1_, &P1_, &dm_, &de_, &fm_, &fe_, &keep_qm_, &keep_qe_, &qs_, &ds_,
                  &keep_qs_})
    bytes += a->capacity() * sizeof(double);
  for (auto* a : {&vS_, &offS_, &ap_}) bytes += a->capacity() * sizeof(Vec3);
  for (auto* a : {&rhoS_, &PS_, &volS_, &am_, &ae_, &as_}) bytes += a->capacity() * sizeof(double);
  bytes += bins_.size() * (1 + 2 * sizeof(Tick)) + is_active_.capacity() + is_involved_.capacity() +
           (active_.capacity() + involved_.capacity()) * sizeof(std::uint32_t) +
           (tick_faces_.capacity() + newbin_.capacity()) * sizeof(int);
  bytes += (blo_.capacity() + bhi_.capacity()) * sizeof(blo_[0]) + lo_cell_.capacity();
  st.bytes = bytes;
  return st;
}

template <int Dim>
void Voronoi<Dim>::save(Checkpoint& c) const {
  c.put_string("solver", "voronoi");
  c.put_int("voronoi.dim", Dim);
  c.put_int("voronoi.n", n_);
  c.put_scalar("voronoi.time", t_);
  c.put_scalar("voronoi.ghost_width", tess_->ghost_width);
  c.put("voronoi.counters",
        std::vector<std::int64_t>{steps_, updates_, hlle_fallbacks_, recon_fallbacks_, predictor_fallbacks_,
                                  regularised_, tess_->ghost_retries, first_order_retries_, first_order_cells_,
                                  cell_retries_, pass2_repairs_});
  std::vector<double> r(3 * n_), p(3 * n_);
  for (int i = 0; i < n_; ++i)
    for (int k = 0; k < 3; ++k) {
      r[3 * i + k] = r_[i][k];
      p[3 * i + k] = qp_[i][k];
    }
  c.put("voronoi.generators", std::move(r));
  c.put("voronoi.mass", qm_);
  c.put("voronoi.momentum", std::move(p));
  c.put("voronoi.energy", qe_);
  if (scalar_) c.put("voronoi.scalar0", qs_);
  if (individual()) save_bins(c);
}

// timestep=individual: everything a tick reads (moving_mesh_bins.hpp) but the mesh, which load rebuilds
// from the generators: the timeline and bins, each cell's state at the start of its step (primitives,
// centroid offset, gradients, limiter bounds, generator velocity) and its accumulated fluxes.
template <int Dim>
void Voronoi<Dim>::save_bins(Checkpoint& c) const {
  c.put_string("voronoi.timestep", "individual");
  c.put("voronoi.timeline", std::vector<double>{tl_.t_begin(), tl_.t_end(), double(tl_.now()), double(active_updates_),
                                                double(sync_points_), double(woken_), double(adiabatic_closes_)});
  if (!tl_.started() || tl_.at_end()) return;  // synchronised: the next interval starts afresh
  c.put("voronoi.bins", bins_.bins_as_reals());
  c.put("voronoi.bin_begin", bins_.begins_as_reals());
  c.put("voronoi.bin_end", bins_.ends_as_reals());
  constexpr int kPer = 3 + 9 * 3 + 2 * NV + 2;  // see the loop
  std::vector<double> r;
  r.reserve(std::size_t(n_) * kPer);
  for (int i = 0; i < n_; ++i) {
    r.push_back(rhoS_[i]);
    r.push_back(PS_[i]);
    r.push_back(volS_[i]);
    for (const Vec3* v : {&vS_[i], &offS_[i], &w_[i], &ap_[i], &grho_[i], &gP_[i], &gv_[0][i], &gv_[1][i], &gv_[2][i]})
      r.insert(r.end(), v->begin(), v->end());
    for (int q = 0; q < NV; ++q) r.push_back(blo_[i][q]);
    for (int q = 0; q < NV; ++q) r.push_back(bhi_[i][q]);
    r.push_back(am_[i]);
    r.push_back(ae_[i]);
  }
  c.put("voronoi.step_start", std::move(r));
  if (scalar_) c.put("voronoi.accumulated_tracer", as_);
  if (gravity_) {  // the hydrostatic images' scales of the starts of the steps (wall_density_scales)
    std::vector<double> s;
    s.reserve(3 * wall_dlnrho_.size());
    for (const Vec3& l : wall_dlnrho_) s.insert(s.end(), l.begin(), l.end());
    c.put("voronoi.wall_density_scales", std::move(s));
  }
}

template <int Dim>
void Voronoi<Dim>::load_bins(const Checkpoint& c) {
  const auto& tl = c.reals("voronoi.timeline");
  if (tl.size() != 7) throw ConfigError(c.file, "voronoi.timeline", "7 values");
  tl_ = TimeLine{};
  active_updates_ = std::int64_t(tl[3]);
  sync_points_ = std::int64_t(tl[4]);
  woken_ = std::int64_t(tl[5]);
  adiabatic_closes_ = std::int64_t(tl[6]);
  if (!(tl[1] > tl[0]) || Tick(tl[2]) == TimeLine::kTicks) return;
  tl_.start(tl[0], tl[1]);
  tl_.set_now(Tick(tl[2]));
  const std::size_t n = std::size_t(n_);
  const auto& b = c.reals("voronoi.bins");
  const auto& b0 = c.reals("voronoi.bin_begin");
  const auto& b1 = c.reals("voronoi.bin_end");
  if (b.size() != n || b0.size() != n || b1.size() != n)
    throw ConfigError(c.file, "voronoi.bins", "arrays of " + std::to_string(n) + " cells");
  bins_.assign(b, b0, b1);
  constexpr int kPer = 3 + 9 * 3 + 2 * NV + 2;
  const auto& r = c.reals("voronoi.step_start");
  if (r.size() != n * kPer) throw ConfigError(c.file, "voronoi.step_start", std::to_string(n * kPer) + " values");
  for (auto* a : {&rhoS_, &PS_, &volS_, &am_, &ae_}) a->assign(n, 0.0);
  for (auto* a : {&vS_, &offS_, &ap_}) a->assign(n, Vec3{0, 0, 0});
  for (int i = 0; i < n_; ++i) {
    const double* q = r.data() + std::size_t(i) * kPer;
    rhoS_[i] = q[0];
    PS_[i] = q[1];
    volS_[i] = q[2];
    q += 3;
    for (Vec3* v : {&vS_[i], &offS_[i], &w_[i], &ap_[i], &grho_[i], &gP_[i], &gv_[0][i], &gv_[1][i], &gv_[2][i]}) {
      *v = Vec3{q[0], q[1], q[2]};
      q += 3;
    }
    for (int k = 0; k < NV; ++k) blo_[i][k] = float(q[k]);
    q += NV;
    for (int k = 0; k < NV; ++k) bhi_[i][k] = float(q[k]);
    q += NV;
    am_[i] = q[0];
    ae_[i] = q[1];
  }
  if (scalar_) {
    as_ = c.reals("voronoi.accumulated_tracer");
    if (as_.size() != n) throw ConfigError(c.file, "voronoi.accumulated_tracer", std::to_string(n) + " values");
  }
  if (gravity_) {
    const auto& s = c.reals("voronoi.wall_density_scales");
    if (s.size() != 3 * n) throw ConfigError(c.file, "voronoi.wall_density_scales", std::to_string(3 * n) + " values");
    wall_dlnrho_.resize(n);
    for (std::size_t i = 0; i < n; ++i) wall_dlnrho_[i] = Vec3{s[3 * i], s[3 * i + 1], s[3 * i + 2]};
  }
}

template <int Dim>
void Voronoi<Dim>::load(const Checkpoint& c) {
  if (c.integer("voronoi.dim") != Dim) throw ConfigError(c.file, "voronoi.dim", "a checkpoint of this dimension");
  if (c.integer("voronoi.n") != n_) throw ConfigError(c.file, "voronoi.n", "the cell count of the scene restarted");
  t_ = c.scalar("voronoi.time");
  tess_->ghost_width = c.scalar("voronoi.ghost_width");
  const auto& cnt = c.counters("voronoi.counters");
  if (cnt.size() != 8 && cnt.size() != 10 && cnt.size() != 11)
    throw ConfigError(c.file, "voronoi.counters", "8, 10 or 11 counters");
  first_order_retries_ = cnt[7];
  first_order_cells_ = cnt.size() > 8 ? cnt[8] : 0;
  cell_retries_ = cnt.size() > 9 ? cnt[9] : 0;
  pass2_repairs_ = cnt.size() > 10 ? cnt[10] : 0;
  steps_ = cnt[0];
  updates_ = cnt[1];
  hlle_fallbacks_ = cnt[2];
  recon_fallbacks_ = cnt[3];
  predictor_fallbacks_ = cnt[4];
  regularised_ = cnt[5];
  tess_->ghost_retries = cnt[6];
  const auto& r = c.reals("voronoi.generators");
  const auto& p = c.reals("voronoi.momentum");
  const auto& m = c.reals("voronoi.mass");
  const auto& e = c.reals("voronoi.energy");
  const std::size_t n = std::size_t(n_);
  if (r.size() != 3 * n || p.size() != 3 * n || m.size() != n || e.size() != n)
    throw ConfigError(c.file, "voronoi.generators", "arrays of " + std::to_string(n) + " cells");
  for (int i = 0; i < n_; ++i)
    for (int k = 0; k < 3; ++k) {
      r_[i][k] = r[3 * i + k];
      qp_[i][k] = p[3 * i + k];
    }
  qm_ = m;
  qe_ = e;
  if (scalar_) {
    qs_ = c.reals("voronoi.scalar0");
    if (qs_.size() != n) throw ConfigError(c.file, "voronoi.scalar0", std::to_string(n) + " values");
  }
  if (individual()) {
    if (!c.has("voronoi.timestep")) throw ConfigError(c.file, "voronoi.timestep", "a run with timestep=individual");
    load_bins(c);
  } else if (c.has("voronoi.timestep")) {
    throw ConfigError(c.file, "voronoi.timestep", "a checkpoint of a run with timestep=global");
  }
  rebuild_mesh();
  // Out of step (individual steps between synchronisation points) an inactive cell's conserved state
  // belongs to the volume of the start of its step: the next tick predicts the states it reads.
  if (!individual() || !tl_.started() || tl_.at_end()) primitives_and_check();
}

}  // namespace
}  // namespace hb::voronoi
