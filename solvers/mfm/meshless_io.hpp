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
  Snapshot s;
  s.time = t_;
  s.dim = Dim;
  // Only the particles in the scene's box: outflow buffers are evolved, not reported.
  const std::vector<std::size_t> shown = measured_.shown(x_);
  s.resize(shown.size());
  for (std::size_t k = 0; k < shown.size(); ++k) {
    const std::size_t i = shown[k];
    s.x[k] = x_[i];
    Vec3 v{0, 0, 0};
    for (int a = 0; a < Dim; ++a) v[a] = p_[i][a] / m_[i];
    s.v[k] = v;
    s.mass[k] = m_[i];
    s.volume[k] = w.vol[i];
    s.rho[k] = m_[i] / w.vol[i];
    s.u[k] = u_of(i);
    s.P[k] = (gamma_ - 1) * s.rho[k] * s.u[k];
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
std::size_t Meshless<Dim>::Workspace::bytes() const {
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t pb = 0;
  for (const auto& p : parts) pb += cap(p);
  return pb + grid.bytes() + cap(omega) + cap(vol) + cap(cond) + cap(pk) + cap(nb_off) + cap(nb) +
         cap(partner) + cap(pair) + cap(goff) + cap(toff) + cap(fill) + [&] {
           std::size_t b = 0;
           for (const auto& c : tcount) b += cap(c);
           return b;
         }() + cap(tr) + cap(gptr) + cap(divv) + cap(vrel2) + cap(vsig) + cap(dm) + cap(dE) +
         cap(dp);
}

template <int Dim>
StepStats Meshless<Dim>::stats() const {
  StepStats st;
  st.steps = steps_;
  st.element_updates = updates_;
  st.phase_seconds["geometry"] = sec_geometry_;
  st.phase_seconds["gradients"] = sec_gradients_;
  st.phase_seconds["fluxes"] = sec_fluxes_;
  st.phase_seconds["update"] = sec_update_;
  if (gravity_) st.phase_seconds["effect:gravity.uniform"] = sec_gravity_;
  if (scalar_) st.phase_seconds["effect:scalar"] = sec_scalar_;  // MFM: 0, carried, never updated
  // Viscosity and conduction share one pair loop: listed together, each is charged half of it.
  const double share = (fx_.viscosity && fx_.conduction) ? 0.5 : 1.0;
  if (fx_.viscosity) st.phase_seconds["effect:viscosity"] = share * sec_diffusion_;
  if (fx_.conduction) st.phase_seconds["effect:conduction"] = share * sec_diffusion_;
  if (gravity_) st.counters["frozen_particles"] = std::int64_t(frozen_.size());
  st.counters["exact_fallbacks"] = cnt_.exact_fallbacks;
  st.counters["face_fallbacks"] = cnt_.face_fallbacks;
  st.counters["sph_faces"] = cnt_.sph_faces;
  st.counters["ill_conditioned"] = ws_.ill_count;
  st.counters["entropy_switch_uses"] = entropy_uses_;
  st.counters["wall_reflections"] = wall_reflections_;
  st.counters["outflow_removed"] = outflowed_;
  std::size_t nnb = ws_.nb.size();
  st.counters["neighbour_entries"] = std::int64_t(nnb);
  st.last_dt = dt_next_;
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  st.bytes = ws_.bytes() + cap(x_) + cap(p_) + cap(m_) + cap(E_) + cap(H_) + cap(xh_);
  return st;
}

// ------------------------------------------------------------------------------------------------ checkpoint

template <int Dim>
void Meshless<Dim>::save(Checkpoint& c) const {
  const std::string pre = std::string(name()) + ".";
  c.put_string("solver", std::string(name()));
  c.put_int(pre + "dim", Dim);
  c.put_int(pre + "n", std::int64_t(x_.size()));
  c.put_scalar(pre + "time", t_);
  c.put_scalar(pre + "dt_next", dt_next_);
  c.put_int(pre + "steps", steps_);
  c.put_int(pre + "element_updates", updates_);
  c.put(pre + "counters", std::vector<std::int64_t>{cnt_.exact_fallbacks, cnt_.face_fallbacks, cnt_.sph_faces,
                                                      entropy_uses_, wall_reflections_, outflowed_});
  const std::size_t n = x_.size();
  std::vector<double> x(3 * n), p(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      x[3 * i + a] = x_[i][a];
      p[3 * i + a] = p_[i][a];
    }
  c.put(pre + "x", std::move(x));
  c.put(pre + "p", std::move(p));
  c.put(pre + "m", m_);
  c.put(pre + "E", E_);
  c.put(pre + "H", H_);
  if (scalar_) c.put(pre + "scalar0", c_);
}

template <int Dim>
void Meshless<Dim>::load(const Checkpoint& c) {
  const std::string pre = std::string(name()) + ".";
  if (c.integer(pre + "dim") != Dim) throw ConfigError(c.file, pre + "dim", "a checkpoint of this dimension");
  const std::size_t n = std::size_t(c.integer(pre + "n"));
  t_ = c.scalar(pre + "time");
  dt_next_ = c.scalar(pre + "dt_next");
  steps_ = c.counter(pre + "steps");
  updates_ = c.counter(pre + "element_updates");
  const auto& k = c.counters(pre + "counters");
  if (k.size() != 6) throw ConfigError(c.file, pre + "counters", "6 counters");
  cnt_.exact_fallbacks = k[0];
  cnt_.face_fallbacks = k[1];
  cnt_.sph_faces = k[2];
  entropy_uses_ = k[3];
  wall_reflections_ = k[4];
  outflowed_ = k[5];
  const auto& x = c.reals(pre + "x");
  const auto& p = c.reals(pre + "p");
  if (x.size() != 3 * n || p.size() != 3 * n) throw ConfigError(c.file, pre + "x", std::to_string(3 * n) + " values");
  x_.resize(n);
  p_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      x_[i][a] = x[3 * i + a];
      p_[i][a] = p[3 * i + a];
    }
  m_ = c.reals(pre + "m");
  E_ = c.reals(pre + "E");
  H_ = c.reals(pre + "H");
  if (m_.size() != n || E_.size() != n || H_.size() != n) throw ConfigError(c.file, pre + "m", std::to_string(n) + " values");
  if (scalar_) {
    c_ = c.reals(pre + "scalar0");
    if (c_.size() != n) throw ConfigError(c.file, pre + "scalar0", std::to_string(n) + " values");
  }
}

}  // namespace
}  // namespace hb::mfm
