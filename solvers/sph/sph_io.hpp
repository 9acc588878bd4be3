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
  Snapshot s;
  s.time = t_;
  s.dim = Dim;
  // Only the particles in the scene's box: outflow buffers are evolved, not reported.
  const std::vector<std::size_t> shown = measured_.shown(x_);
  s.resize(shown.size());
  for (std::size_t k = 0; k < shown.size(); ++k) {
    const std::size_t i = shown[k];
    s.x[k] = x_[i];
    s.v[k] = v_[i];
    s.mass[k] = m_[i];
    s.rho[k] = w.pk[i].rho;
    s.volume[k] = m_[i] / w.pk[i].rho;
    s.u[k] = w.pk[i].u;
    s.P[k] = w.pk[i].P;
    s.h[k] = H[i];
    s.id[k] = i;
  }
  if (scalar_) {
    s.scalar.resize(shown.size());
    for (std::size_t k = 0; k < shown.size(); ++k) s.scalar[k] = c_[shown[k]];
  }
  return s;
}

template <int Dim>
std::size_t Sph<Dim>::Workspace::bytes() const {
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t pb = 0;
  for (const auto& p : parts) pb += cap(p);
  return pb + grid.bytes() + cap(pk) + cap(divv) + cap(curl) + cap(goff) + cap(nb_off) + cap(fill) + cap(gl) + cap(nb);
}

template <int Dim>
StepStats Sph<Dim>::stats() const {
  StepStats st;
  st.steps = steps_;
  st.element_updates = updates_;
  st.phase_seconds["density"] = sec_density_;
  st.phase_seconds["forces"] = sec_forces_;
  st.phase_seconds["update"] = sec_update_;
  st.counters["thermal_floor_uses"] = floors_;
  st.counters["wall_reflections"] = wall_reflections_;
  st.counters["neighbour_entries"] = std::int64_t(ws_.nb.size());
  if (settle_sweeps_ > 0) st.counters["settle_sweeps"] = settle_sweeps_;
  if (gravity_) {
    st.phase_seconds["effect:gravity.uniform"] = sec_gravity_;
    st.counters["frozen_particles"] = std::int64_t(frozen_.size());
  }
  if (scalar_) st.phase_seconds["effect:scalar"] = 0.0;  // carried: no work
  // viscosity and conduction share one pair pass: listed together, each is charged half of it
  const double share = (fx_.viscosity && fx_.conduction) ? 0.5 : 1.0;
  if (fx_.viscosity) st.phase_seconds["effect:viscosity"] = share * sec_diffusion_;
  if (fx_.conduction) st.phase_seconds["effect:conduction"] = share * sec_diffusion_;
  st.last_dt = dt_next_;
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  st.bytes = ws_.bytes() + cap(x_) + cap(v_) + cap(acc_) + cap(m_) + cap(s_) + cap(ds_) + cap(H_) + cap(alpha_) +
             cap(divv_old_) + cap(vsig_) + cap(vp_) + cap(sp_) + cap(c_) + cap(frozen_) + cap(held_);
  return st;
}

// ------------------------------------------------------------------------------------------------ checkpoint

namespace {
std::vector<double> flat(const std::vector<Vec3>& v) {
  std::vector<double> o(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int a = 0; a < 3; ++a) o[3 * i + a] = v[i][a];
  return o;
}
std::vector<Vec3> unflat(const std::vector<double>& o) {
  std::vector<Vec3> v(o.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int a = 0; a < 3; ++a) v[i][a] = o[3 * i + a];
  return v;
}
}  // namespace

template <int Dim>
void Sph<Dim>::save(Checkpoint& c) const {
  const std::string pre = "sph.";
  c.put_string("solver", "sph");
  c.put_string(pre + "formulation", psph() ? "psph" : "tsph");
  c.put_int(pre + "dim", Dim);
  c.put_int(pre + "n", std::int64_t(x_.size()));
  c.put_scalar(pre + "time", t_);
  c.put_scalar(pre + "dt_next", dt_next_);
  c.put_int(pre + "steps", steps_);
  c.put_int(pre + "element_updates", updates_);
  c.put(pre + "counters", std::vector<std::int64_t>{floors_, wall_reflections_});
  c.put(pre + "x", flat(x_));
  c.put(pre + "v", flat(v_));
  c.put(pre + "acc", flat(acc_));
  c.put(pre + "m", m_);
  c.put(pre + "s", s_);
  c.put(pre + "ds", ds_);
  c.put(pre + "H", H_);
  c.put(pre + "alpha", alpha_);
  c.put(pre + "divv_old", divv_old_);
  c.put(pre + "vsig", vsig_);
  if (scalar_) c.put(pre + "scalar0", c_);
}

template <int Dim>
void Sph<Dim>::load(const Checkpoint& c) {
  const std::string pre = "sph.";
  if (c.integer(pre + "dim") != Dim) throw ConfigError(c.file, pre + "dim", "a checkpoint of this dimension");
  if (c.string(pre + "formulation") != (psph() ? "psph" : "tsph"))
    throw ConfigError(c.file, pre + "formulation", "the formulation the run was started with");
  const std::size_t n = std::size_t(c.integer(pre + "n"));
  t_ = c.scalar(pre + "time");
  dt_next_ = c.scalar(pre + "dt_next");
  steps_ = c.counter(pre + "steps");
  updates_ = c.counter(pre + "element_updates");
  const auto& k = c.counters(pre + "counters");
  if (k.size() != 2) throw ConfigError(c.file, pre + "counters", "2 counters");
  floors_ = k[0];
  wall_reflections_ = k[1];
  x_ = unflat(c.reals(pre + "x"));
  v_ = unflat(c.reals(pre + "v"));
  acc_ = unflat(c.reals(pre + "acc"));
  m_ = c.reals(pre + "m");
  s_ = c.reals(pre + "s");
  ds_ = c.reals(pre + "ds");
  H_ = c.reals(pre + "H");
  alpha_ = c.reals(pre + "alpha");
  divv_old_ = c.reals(pre + "divv_old");
  vsig_ = c.reals(pre + "vsig");
  for (const auto* v : {&m_, &s_, &ds_, &H_, &alpha_, &divv_old_, &vsig_})
    if (v->size() != n) throw ConfigError(c.file, pre + "m", std::to_string(n) + " values");
  if (x_.size() != n || v_.size() != n || acc_.size() != n)
    throw ConfigError(c.file, pre + "x", std::to_string(3 * n) + " values");
  if (scalar_) {
    c_ = c.reals(pre + "scalar0");
    if (c_.size() != n) throw ConfigError(c.file, pre + "scalar0", std::to_string(n) + " values");
  }
  // the time step reads the support radii of the workspace: bring it to the loaded state
  std::vector<double> H = H_;
  density(x_, v_, s_, H, ws_);
}

}  // namespace
}  // namespace hb::sph
