// Output and I/O: the snapshot view, statistics, checkpoint save and load.
// Part of the one translation unit meshless.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

// ------------------------------------------------------------------------------------------------ output

template <int Dim>
Snapshot Meshless<Dim>::view() const {
  Workspace w;
  std::vector<double> H = H_;
  compute_geometry(x_, H, w);
  std::vector<std::size_t> shown;
  Snapshot s = base_view(Dim, H, shown);
  for (std::size_t k = 0; k < shown.size(); ++k) {
    const std::size_t i = shown[k];
    Vec3 v{0, 0, 0};
    for (int a = 0; a < Dim; ++a) v[a] = p_[i][a] / m_[i];
    s.v[k] = v;
    s.volume[k] = w.vol[i];
    s.rho[k] = m_[i] / w.vol[i];
    s.u[k] = u_of(i);
    s.P[k] = (gamma_ - 1) * s.rho[k] * s.u[k];
  }
  return s;
}

template <int Dim>
std::size_t Meshless<Dim>::Workspace::bytes() const {
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t pb = 0;
  for (const auto& p : parts) pb += cap(p);
  return pb + grid.bytes() + lists.bytes() + cap(omega) + cap(vol) + cap(cond) + cap(pk) + cap(partner) + cap(pair) +
         cap(goff) + cap(fill) + cap(divv) + cap(vrel2) + cap(vsig) + cap(dm) + cap(dE) + cap(dp);
}

template <int Dim>
StepStats Meshless<Dim>::stats() const {
  StepStats st;
  base_stats(st);
  st.phase_seconds["geometry"] = sec_geometry_;
  st.phase_seconds["gradients"] = sec_gradients_;
  st.phase_seconds["fluxes"] = sec_fluxes_;
  st.phase_seconds["update"] = sec_update_;
  st.counters["exact_fallbacks"] = cnt_.exact_fallbacks;
  st.counters["face_fallbacks"] = cnt_.face_fallbacks;
  st.counters["sph_faces"] = cnt_.sph_faces;
  st.counters["ill_conditioned"] = ws_.ill_count;
  st.counters["entropy_switch_uses"] = entropy_uses_;
  st.counters["outflow_removed"] = outflowed_;
  std::size_t nnb = individual() ? ap_.nb.size() : ws_.lists.nb.size();
  st.counters["neighbour_entries"] = std::int64_t(nnb);
  if (individual()) {
    st.counters["active_updates"] = active_updates_;
    st.counters["sync_points"] = sync_points_;
    st.counters["woken"] = woken_;
    if (set_.motion == FaceMotion::mfv) st.counters["mass_flux_caps"] = mass_caps_;
    st.time_bins = bins_.histogram();
  }
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  st.bytes = base_bytes() + ws_.bytes() + cap(p_) + cap(E_) + cap(xh_) + ap_.bytes() + cap(base_) + cap(acc_) +
             cap(acc_tracer_) + cap(vdrift_) + cap(t_geometry_) + cap(xg_) + cap(gathered_.flat) +
             cap(gathered_.flat_tick) + cap(gathered_.at) + cap(pair_amount_) + cap(pair_vsig_) + cap(pair_start_) +
             cap(active_) + cap(is_active_);
  for (const auto& c : cross_) st.bytes += cap(c);
  return st;
}

// ------------------------------------------------------------------------------------------------ checkpoint

template <int Dim>
void Meshless<Dim>::save(Checkpoint& c) const {
  const std::string pre = std::string(name()) + ".";
  c.put_string("solver", std::string(name()));
  save_base(c, pre, Dim,
            {cnt_.exact_fallbacks, cnt_.face_fallbacks, cnt_.sph_faces, entropy_uses_, wall_reflections_, outflowed_});
  put_vectors(c, pre + "p", p_);
  c.put(pre + "E", E_);
  if (individual()) {
    // everything a tick reads (meshless_bins.hpp): the timeline and bins, each particle's record of
    // the start of its step, its accumulated fluxes, drift velocity, signal speed, div v and |dv|^2
    c.put_string(pre + "timestep", "individual");
    c.put(pre + "timeline", std::vector<double>{tl_.t_begin(), tl_.t_end(), double(tl_.now()), double(active_updates_),
                                                double(sync_points_), double(woken_), double(mass_caps_)});
    // the signal speeds, div v and |dv|^2 of the last geometry: the bins of the next tick read them,
    // also at a synchronisation point, where the next interval starts
    c.put(pre + "vsig", ws_.vsig);
    c.put(pre + "divv", ws_.divv);
    c.put(pre + "vrel2", ws_.vrel2);
    if (!tl_.started() || tl_.at_end()) return;  // synchronised: the rest starts afresh
    c.put(pre + "bins", bins_.bins_as_reals());
    c.put(pre + "bin_begin", bins_.begins_as_reals());
    c.put(pre + "bin_end", bins_.ends_as_reals());
    std::vector<double> r;
    r.reserve(base_.size() * kPackReals);
    for (const Pack& p : base_) {
      for (int a = 0; a < 3; ++a) r.push_back(p.x[a]);
      for (double v : {p.H, p.inv_h, p.area_k, p.sph_k, p.c, double(p.ill), double(p.smooth)}) r.push_back(v);
      r.insert(r.end(), p.B.begin(), p.B.end());
      r.insert(r.end(), p.w.begin(), p.w.end());
      r.insert(r.end(), p.g.begin(), p.g.end());
    }
    c.put(pre + "step_start", r);
    r.clear();
    for (const Cons& a : acc_) r.insert(r.end(), a.begin(), a.end());
    c.put(pre + "accumulated", r);
    if (mfv_tracer()) c.put(pre + "accumulated_tracer", acc_tracer_);
    put_vectors(c, pre + "vdrift", vdrift_);
    c.put(pre + "t_geometry", t_geometry_);
  }
}

template <int Dim>
void Meshless<Dim>::load(const Checkpoint& c) {
  const std::string pre = std::string(name()) + ".";
  std::vector<std::int64_t> k;
  const std::size_t n = load_base(c, pre, Dim, 6, k);
  cnt_.exact_fallbacks = k[0];
  cnt_.face_fallbacks = k[1];
  cnt_.sph_faces = k[2];
  entropy_uses_ = k[3];
  wall_reflections_ = k[4];
  outflowed_ = k[5];
  p_ = get_vectors(c, pre + "p", n);
  E_ = get_reals(c, pre + "E", n);
  if (individual()) {
    const auto tl = get_reals(c, pre + "timeline", 7);
    tl_ = TimeLine{};
    active_updates_ = std::int64_t(tl[3]);
    sync_points_ = std::int64_t(tl[4]);
    woken_ = std::int64_t(tl[5]);
    mass_caps_ = std::int64_t(tl[6]);
    ws_.vsig = get_reals(c, pre + "vsig", n);
    ws_.divv = get_reals(c, pre + "divv", n);
    ws_.vrel2 = get_reals(c, pre + "vrel2", n);
    if (!(tl[1] > tl[0]) || Tick(tl[2]) == TimeLine::kTicks) return;
    tl_.start(tl[0], tl[1]);
    tl_.set_now(Tick(tl[2]));
    bins_.assign(get_reals(c, pre + "bins", n), get_reals(c, pre + "bin_begin", n), get_reals(c, pre + "bin_end", n));
    const auto r = get_reals(c, pre + "step_start", n * kPackReals);
    base_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double* q = r.data() + kPackReals * i;
      Pack& p = base_[i];
      p.x = {q[0], q[1], q[2]};
      p.H = q[3], p.inv_h = q[4], p.area_k = q[5], p.sph_k = q[6], p.c = q[7], p.ill = int(q[8]), p.smooth = int(q[9]);
      q += 10;
      std::copy(q, q + Dim * Dim, p.B.begin());
      q += Dim * Dim;
      std::copy(q, q + NQ, p.w.begin());
      q += NQ;
      std::copy(q, q + NQ * Dim, p.g.begin());
    }
    const auto a = get_reals(c, pre + "accumulated", n * (Dim + 2));
    acc_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      std::copy(a.begin() + (Dim + 2) * i, a.begin() + (Dim + 2) * (i + 1), acc_[i].begin());
    if (mfv_tracer()) acc_tracer_ = get_reals(c, pre + "accumulated_tracer", n);
    vdrift_ = get_vectors(c, pre + "vdrift", n);
    t_geometry_ = get_reals(c, pre + "t_geometry", n);
    ws_.pk.resize(n);
  } else if (c.has(pre + "timestep")) {
    throw ConfigError(c.file, pre + "timestep", "a checkpoint of a run with timestep=global");
  }
}

}  // namespace
}  // namespace hb::mfm
