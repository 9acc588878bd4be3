// The faces of a local build's slabs (tess2d_local.hpp, tess3d_local.hpp) in (cell, key) order, the
// order the whole builds store them in: counted by owner, placed, and each owner's few sorted by key.
// A face's (owner, key) is unique, so how the cells were split into slabs changes nothing.
#pragma once
#include <omp.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "solvers/voronoi/mesh.hpp"

namespace hb::voronoi {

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
