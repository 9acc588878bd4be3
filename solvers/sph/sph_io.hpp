// Output and I/O: the snapshot view, statistics, checkpoint save and load.
// Part of the one translation unit sph_solver.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/sph/sph_class.hpp"

namespace hb::sph {
namespace {

// ------------------------------------------------------------------------------------------------ output

template <int Dim>
Snapshot Sph<Dim>::view() const {
  Workspace w;
  std::vector<double> H = H_;
  density(x_, v_, s_, H, w);
  std::vector<std::size_t> shown;
  Snapshot s = base_view(Dim, H, shown);
  for (std::size_t k = 0; k < shown.size(); ++k) {
    const std::size_t i = shown[k];
    s.v[k] = v_[i];
    s.rho[k] = w.pk[i].rho;
    s.volume[k] = m_[i] / w.pk[i].rho;
    s.u[k] = w.pk[i].u;
    s.P[k] = w.pk[i].P;
  }
  return s;
}

template <int Dim>
std::size_t Sph<Dim>::Workspace::bytes() const {
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t pb = 0;
  for (const auto& p : parts) pb += cap(p);
  return pb + grid.bytes() + lists.bytes() + cap(pk) + cap(divv) + cap(curl) + cap(goff);
}

template <int Dim>
StepStats Sph<Dim>::stats() const {
  StepStats st;
  base_stats(st);
  st.phase_seconds["density"] = sec_density_;
  st.phase_seconds["forces"] = sec_forces_;
  st.phase_seconds["update"] = sec_update_;
  st.counters["thermal_floor_uses"] = floors_;
  st.counters["neighbour_entries"] = std::int64_t(individual() ? al_.nb.size() : ws_.lists.nb.size());
  if (settle_sweeps_ > 0) st.counters["settle_sweeps"] = settle_sweeps_;
  if (individual()) {
    st.counters["active_updates"] = active_updates_;
    st.counters["sync_points"] = sync_points_;
    st.counters["woken"] = woken_;
    if (exchanged()) st.counters["exchanged_pairs"] = exchanged_;
    st.time_bins = bins_.histogram();
  }
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  st.bytes = base_bytes() + ws_.bytes() + cap(v_) + cap(acc_) + cap(s_) + cap(ds_) + cap(alpha_) + cap(divv_old_) +
             cap(vsig_) + cap(vp_) + cap(sp_) + cap(held_) + cap(kc_) + cap(ec_) + cap(hp_) + cap(hn_) +
             cap(reactions_) + cap(inflight_) + cap(kmid_);
  st.bytes += cap(vsig_nb_);
  st.bytes += react_slots_.bytes() + open_slots_.bytes() + cap(inflight_next_);
  return st;
}

// ------------------------------------------------------------------------------------------------ checkpoint

template <int Dim>
void Sph<Dim>::save(Checkpoint& c) const {
  const std::string pre = "sph.";
  c.put_string("solver", "sph");
  c.put_string(pre + "formulation", psph() ? "psph" : "tsph");
  save_base(c, pre, Dim, {floors_, wall_reflections_});
  put_vectors(c, pre + "v", v_);
  put_vectors(c, pre + "acc", acc_);
  c.put(pre + "s", s_);
  c.put(pre + "ds", ds_);
  c.put(pre + "alpha", alpha_);
  c.put(pre + "divv_old", divv_old_);
  c.put(pre + "vsig", vsig_);
  if (individual()) {
    c.put_string(pre + "timestep", "individual");
    c.put(pre + "timeline", std::vector<double>{tl_.t_begin(), tl_.t_end(), double(tl_.now()), double(active_updates_),
                                                double(sync_points_), double(woken_)});
    c.put(pre + "bins", bins_.bins_as_reals());
    c.put(pre + "bin_begin", bins_.begins_as_reals());
    c.put(pre + "bin_end", bins_.ends_as_reals());
    c.put(pre + "divv_base", divv_base_);
    std::vector<double> pb;
    pb.reserve(pk_base_.size() * 13);
    for (const Part& p : pk_base_)
      for (double v : {p.v[0], p.v[1], p.v[2], p.m, p.H, p.xw, p.y, p.P, p.corr, p.rho, p.c, p.u, p.alpha})
        pb.push_back(v);
    c.put(pre + "part_base", pb);
    if (exchanged()) {
      c.put(pre + "kick_mid", std::vector<double>(kmid_.begin(), kmid_.end()));
      std::vector<std::int64_t> fi;
      std::vector<double> fr;
      for (const InFlight& f : inflight_) {
        fi.insert(fi.end(), {std::int64_t(f.source), std::int64_t(f.recv), f.mid});
        fr.insert(fr.end(), f.a.begin(), f.a.end());
        fr.push_back(f.ds);
      }
      c.put(pre + "inflight_ids", std::move(fi));
      c.put_int(pre + "exchanged_pairs", exchanged_);
      c.put(pre + "inflight_rates", std::move(fr));
      c.put(pre + "vsig_neighbours", vsig_nb_);
    }
  }
}

template <int Dim>
void Sph<Dim>::load(const Checkpoint& c) {
  const std::string pre = "sph.";
  if (c.string(pre + "formulation") != (psph() ? "psph" : "tsph"))
    throw ConfigError(c.file, pre + "formulation", "the formulation the run was started with");
  std::vector<std::int64_t> k;
  const std::size_t n = load_base(c, pre, Dim, 2, k);
  floors_ = k[0];
  wall_reflections_ = k[1];
  v_ = get_vectors(c, pre + "v", n);
  acc_ = get_vectors(c, pre + "acc", n);
  s_ = get_reals(c, pre + "s", n);
  ds_ = get_reals(c, pre + "ds", n);
  alpha_ = get_reals(c, pre + "alpha", n);
  divv_old_ = get_reals(c, pre + "divv_old", n);
  vsig_ = get_reals(c, pre + "vsig", n);
  if (individual()) {
    const auto tl = get_reals(c, pre + "timeline", 6);
    if (tl[1] > tl[0]) {
      tl_.start(tl[0], tl[1]);
      tl_.set_now(Tick(tl[2]));
    }
    active_updates_ = std::int64_t(tl[3]);
    sync_points_ = std::int64_t(tl[4]);
    woken_ = std::int64_t(tl[5]);
    bins_.assign(get_reals(c, pre + "bins", n), get_reals(c, pre + "bin_begin", n), get_reals(c, pre + "bin_end", n));
    divv_base_ = get_reals(c, pre + "divv_base", n);
    const auto pb = get_reals(c, pre + "part_base", n * 13);
    pk_base_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double* q = pb.data() + 13 * i;
      Part& p = pk_base_[i];
      p.v = {q[0], q[1], q[2]};
      p.m = q[3], p.H = q[4], p.xw = q[5], p.y = q[6], p.P = q[7], p.corr = q[8], p.rho = q[9], p.c = q[10],
      p.u = q[11], p.alpha = q[12];
    }
    if (exchanged()) load_exchange(c, pre, n);
  }
  // the time step reads the support radii of the workspace: bring it to the loaded state
  std::vector<double> H = H_;
  density(x_, v_, s_, H, ws_);
  if (individual() && tl_.started() && tl_.at_end()) {
    // at a synchronisation point the next interval's opening kicks read every particle's Part and div v
    // of its last density pass (open_interval), which the state alone does not give back (that pass
    // saw the predicted velocities and u, and the switch's alpha): they are the checkpointed bases
    ws_.pk = pk_base_;
    ws_.divv = divv_base_;
  }
}

// reactions=exchanged: each particle's kick midpoint and the impulses in flight (sph_exchange.hpp)
template <int Dim>
void Sph<Dim>::load_exchange(const Checkpoint& c, const std::string& pre, std::size_t n) {
  const auto km = get_reals(c, pre + "kick_mid", n);
  kmid_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(km[i] >= 0 && km[i] <= double(TimeLine::kTicks)) || km[i] != std::floor(km[i]))
      throw ConfigError(c.file, pre + "kick_mid", "ticks of the interval");
    kmid_[i] = Tick(km[i]);
  }
  exchanged_ = c.counter(pre + "exchanged_pairs");
  vsig_nb_ = get_reals(c, pre + "vsig_neighbours", n);
  for (double v : vsig_nb_)
    if (!(v >= 0 && std::isfinite(v))) throw ConfigError(c.file, pre + "vsig_neighbours", "signal speeds >= 0");
  const auto& fi = c.ints(pre + "inflight_ids");
  const auto& fr = c.reals(pre + "inflight_rates");
  const std::size_t m = fi.size() / 3;
  if (fi.size() != 3 * m || fr.size() != (Dim + 1) * m)
    throw ConfigError(c.file, pre + "inflight_ids", "3 ids per impulse and Dim + 1 rates in inflight_rates");
  inflight_.resize(m);
  for (std::size_t q = 0; q < m; ++q) {
    InFlight& f = inflight_[q];
    if (fi[3 * q] < 0 || fi[3 * q] >= std::int64_t(n) || fi[3 * q + 1] < 0 || fi[3 * q + 1] >= std::int64_t(n) ||
        fi[3 * q + 2] < 0 || fi[3 * q + 2] > TimeLine::kTicks)
      throw ConfigError(c.file, pre + "inflight_ids", "particle indices below " + std::to_string(n) + " and ticks");
    f.source = std::uint32_t(fi[3 * q]);
    f.recv = std::uint32_t(fi[3 * q + 1]);
    f.mid = fi[3 * q + 2];
    f.t_mid = tl_.time(f.mid);
    for (int a = 0; a < Dim; ++a) f.a[a] = fr[(Dim + 1) * q + a];
    f.ds = fr[(Dim + 1) * q + Dim];
  }
}

}  // namespace
}  // namespace hb::sph
