// What the slabs of the 2D and 3D local builds (tess2d_slab.hpp, tess3d_local.hpp) share: a round's
// new points into a slab's triangulation, the slabs' outcome and diagnostics, and their faces in the
// whole build's order.
#pragma once
#include <omp.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "solvers/voronoi/mesh.hpp"

namespace hb::voronoi {

// A slab at the start of a build over np points (generators and ghosts).
template <class Slab>
void reset_slab(Slab& S, int np) {
  S.picked.assign(std::size_t(np), 0);
  S.vh.resize(std::size_t(np));
  S.sel.clear();
  S.grew.assign(S.act.size(), 0);
  S.faces.clear();
  if constexpr (requires { S.cells; }) S.cells.clear();
  if constexpr (requires { S.exact; }) S.exact = 0;
  S.points = S.rounds = 0;
  S.certified = false;
  S.ghosts_ok = S.edges_ok = true;
}

// A round of a slab's build: its points sel[before..] into its triangulation (a fresh one at round 0;
// the triangulation of a point set is unique, whatever the order the points came in) and their
// vertex handles by point id. False, with edges_ok cleared, for a duplicate generator (the whole
// build reports it). point(x): the triangulation's point of a position.
template <class Slab, class Pos, class MakePoint>
bool insert_round(Slab& S, std::size_t before, int round, Pos&& pos, MakePoint&& point) {
  ++S.rounds;
  S.points += std::int64_t(S.sel.size() - before);
  S.pts.clear();
  for (std::size_t q = before; q < S.sel.size(); ++q) S.pts.emplace_back(point(pos(S.sel[q])), S.sel[q]);
  if (round == 0) S.dt = decltype(S.dt)();
  S.dt.insert(S.pts.begin(), S.pts.end());
  if (S.dt.number_of_vertices() != S.sel.size()) {
    S.edges_ok = false;
    return false;
  }
  for (auto v = S.dt.finite_vertices_begin(); v != S.dt.finite_vertices_end(); ++v) S.vh[v->info()] = v;
  return true;
}

// A slab's certificate for its active point q: a failed one grows the point's search radius rho and its
// cell's kept search factor by 1.5 (both belong to this slab alone) and marks the slab uncertified.
template <class Slab>
void grow_search(Slab& S, int q, bool ok, double& rho, double& factor) {
  S.grew[q] = !ok;
  if (ok) return;
  rho *= 1.5;
  factor *= 1.5;
  S.certified = false;
}

// The slabs' outcome: their diagnostics added to the tessellator's; {every slab certified with its
// edges found, every slab's ghost check passed}.
template <class Slab>
std::pair<bool, bool> slabs_outcome(const std::vector<Slab>& slabs, int ns, Tessellator& t) {
  bool ok = true, ghosts_ok = true;
  for (int g = 0; g < ns; ++g) {
    const Slab& S = slabs[g];
    if constexpr (requires { S.exact; }) t.exact_circumcentres += S.exact;
    t.local_points += S.points;
    t.local_rounds += S.rounds;
    ok = ok && S.certified && S.edges_ok;
    ghosts_ok = ghosts_ok && S.ghosts_ok;
  }
  return {ok, ghosts_ok};
}

// The faces of the slabs in (cell, key) order, the order the whole builds store them in: counted by
// owner, placed, and each owner's few sorted by key. A face's (owner, key) is unique, so how the cells
// were split into slabs changes nothing.
class SlabFaceOrder {
 public:
  // slabs[g].faces: records {owner, key, f}. disjoint: every owner's faces come from one slab (every
  // cell active), so the slabs count and place theirs in parallel; otherwise an inactive owner can take
  // faces from several slabs, and one thread counts and places.
  template <class Slab>
  void build(int n, const std::vector<Slab>& slabs, int ns, bool disjoint, std::vector<Face>& out) {
    const bool par = disjoint && ns > 1;
    start_.assign(std::size_t(n) + 1, 0);
#pragma omp parallel for schedule(static, 1) num_threads(ns) if (par)
    for (int g = 0; g < ns; ++g)
      for (const auto& q : slabs[g].faces) ++start_[std::size_t(q.owner) + 1];
    for (int i = 0; i < n; ++i) start_[i + 1] += start_[i];
    const std::size_t nf = start_[std::size_t(n)];
    slot_.resize(nf);
    fill_.assign(start_.begin(), start_.end() - 1);
#pragma omp parallel for schedule(static, 1) num_threads(ns) if (par)
    for (int g = 0; g < ns; ++g)
      for (std::size_t k = 0; k < slabs[g].faces.size(); ++k) {
        const auto& q = slabs[g].faces[k];
        slot_[fill_[std::size_t(q.owner)]++] = {q.key, (std::uint64_t(g) << 32) | k};
      }
    out.resize(nf);
#pragma omp parallel for schedule(static) num_threads(ns) if (ns > 1)
    for (int i = 0; i < n; ++i) {
      for (std::uint32_t k = start_[i] + 1; k < start_[i + 1]; ++k)
        for (std::uint32_t q = k; q > start_[i] && slot_[q - 1].first > slot_[q].first; --q)
          std::swap(slot_[q - 1], slot_[q]);
      for (std::uint32_t k = start_[i]; k < start_[i + 1]; ++k)
        out[k] = slabs[slot_[k].second >> 32].faces[slot_[k].second & 0xffffffffu].f;
    }
  }

  std::size_t bytes() const {
    return (start_.capacity() + fill_.capacity()) * sizeof(std::uint32_t) + slot_.capacity() * sizeof(slot_[0]);
  }

 private:
  std::vector<std::uint32_t> start_, fill_;
  std::vector<std::pair<long long, std::uint64_t>> slot_;  // (key, slab << 32 | record)
};

}  // namespace hb::voronoi
