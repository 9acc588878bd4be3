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
  std::size_t nnb = ws_.lists.nb.size();
  st.counters["neighbour_entries"] = std::int64_t(nnb);
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  st.bytes = base_bytes() + ws_.bytes() + cap(p_) + cap(E_) + cap(xh_);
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
}

}  // namespace
}  // namespace hb::mfm
