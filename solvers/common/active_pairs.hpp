// The symmetric neighbour lists of the active particles of a tick (individual time steps,
// solvers/common/time_bins.hpp), for SPH and the meshless solvers alike.
//
// An active particle's list {j' : r < max(H_i, H_j)} is its own gather list (r < H_i, from the
// family's smoothing-length pass over the active set) joined with the particles whose support H_j
// holds it: one query of every particle's support into a grid of the active particles finds those,
// where a second tree walk per active particle would search the whole set. The join is a counting
// sort by active slot followed by a sort and unique per slot, so the lists are the same for any
// number of threads.
#pragma once
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "solvers/common/neighbours.hpp"
#include "solvers/common/pair_lists.hpp"
#include "solvers/common/thread_part.hpp"

namespace hb {

struct ActivePairs {
  std::vector<std::uint32_t> off;  // the list of active[k] is nb[off[k] .. off[k+1])
  std::vector<NeighbourEntry> nb;
  std::vector<std::uint32_t> slot;  // position of a particle in the active set (valid for active ones)
  CellGrid grid;                    // of the active particles
  std::vector<Vec3> xa;
  std::vector<std::vector<std::pair<std::uint32_t, NeighbourEntry>>> scatter;  // per thread
  std::vector<std::uint32_t> pc;  // the join's per-thread counts and places (build)

  // parts / glen: the gather lists of the smoothing-length pass, thread t's part holding those of slots
  // [na t/nth, na (t+1)/nth) back to back, glen[k + 1] the length of slot k's; support(j): the support
  // radius particle j's own sums use now; threads: for the query of all n particles (1 = serial).
  template <class Support>
  void build(const ParticleDomain& dom, const std::vector<Vec3>& x, const std::vector<std::uint32_t>& active,
             const std::vector<std::vector<NeighbourEntry>>& parts, const std::vector<std::uint32_t>& glen, int nth,
             int threads, bool parallel_sort, Support&& support) {
    const std::size_t n = x.size(), na = active.size();
    std::vector<const NeighbourEntry*> gp(na);
    for (int t = 0; t < nth; ++t) {
      std::size_t pos = 0;
      for (std::size_t k = na * t / nth; k < na * (t + 1) / nth; ++k) {
        gp[k] = parts[t].data() + pos;
        pos += glen[k + 1];
      }
    }
    xa.resize(na);
    double hs = 0;
    for (std::size_t k = 0; k < na; ++k) {
      xa[k] = x[active[k]];
      hs += support(active[k]);
    }
    grid.build(dom, xa, 0.6 * hs / double(na));
    if (int(scatter.size()) < threads) scatter.resize(threads);
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      ThreadPart<std::pair<std::uint32_t, NeighbourEntry>> part(scatter[t]);  // thread_part.hpp
      auto& out = part.get();
      out.clear();
      for (std::size_t j = n * t / nt; j < n * (t + 1) / nt; ++j)
        grid.gather(x[j], support(j), [&](std::uint32_t k, std::uint8_t code) {
          if (active[k] == j && code == 0) return;
          out.push_back({k, pack_neighbour(std::uint32_t(j), ParticleDomain::inverse(code))});
        });
    }
    // slot k's list: its gather list, then what the query found for it, part by part in thread order.
    // Threaded over the parts (counting, placing) and the slots (copying): pc[t na + k] counts part
    // t's entries for slot k, then holds where the next one goes.
    const std::size_t T = std::size_t(threads);
    pc.assign(T * na, 0);
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (threads > 1)
    for (std::size_t t = 0; t < T; ++t)
      for (const auto& e : scatter[t]) ++pc[t * na + e.first];
    off.resize(na + 1);
    off[0] = 0;
    for (std::size_t k = 0; k < na; ++k) {
      std::uint32_t c = glen[k + 1];
      for (std::size_t t = 0; t < T; ++t) c += pc[t * na + k];
      off[k + 1] = off[k] + c;
    }
    nb.resize(off[na]);
#pragma omp parallel for schedule(static) if (parallel_sort)
    for (std::size_t k = 0; k < na; ++k) {
      std::copy(gp[k], gp[k] + glen[k + 1], nb.begin() + off[k]);
      std::uint32_t w = off[k] + glen[k + 1];
      for (std::size_t t = 0; t < T; ++t) {
        const std::uint32_t c = pc[t * na + k];
        pc[t * na + k] = w;
        w += c;
      }
    }
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (threads > 1)
    for (std::size_t t = 0; t < T; ++t)
      for (const auto& e : scatter[t]) nb[pc[t * na + e.first]++] = e.second;
    sort_unique(na, parallel_sort);
  }

  // The same lists when every particle is active (the first tick of an interval): each gather list
  // joined with its transpose (j in k's gather list puts k, through the inverse image, in j's), so the
  // query of all n particles into a grid of all n, a second neighbour search, is not needed. The
  // lists then hold the pairs within max(H_i, H_j) at the positions the gather lists were built at.
  // lists[k], glen[k + 1] long: slot k's gather list; `scratch` builds them (its own lists and ours are
  // swapped after: a caller can lend lists it does not need now, whose memory is in use already).
  void build_all_active(std::size_t n, const NeighbourEntry* const* lists, const std::vector<std::uint32_t>& glen,
                        int nth, bool parallel, PairLists& scratch) {
    // the global step's merge of sorted lists (pair_lists.hpp): the same sorted, repeat-free lists as
    // a sort per list, for less (sedov_thesis 64^3 mfm, a first tick's lists: 0.18 -> 0.12 CPU s)
    std::vector<std::uint32_t> len(glen);
    scratch.build(nth, lists, len, parallel);
    off.swap(scratch.off);
    nb.swap(scratch.nb);
    slot.resize(n);
    for (std::size_t k = 0; k < n; ++k) slot[k] = std::uint32_t(k);
  }

  std::size_t bytes() const {
    std::size_t s = 0;
    for (const auto& p : scatter) s += p.capacity() * sizeof(p[0]);
    return s + grid.bytes() + pc.capacity() * 4 + off.capacity() * 4 + nb.capacity() * sizeof(NeighbourEntry) +
           slot.capacity() * 4 +
           xa.capacity() * sizeof(Vec3);
  }

 private:
  // Each list sorted, its repeats removed, the lists packed back to back: the same lists for any
  // number of threads.
  void sort_unique(std::size_t na, bool parallel_sort) {
    std::vector<std::uint32_t> len(na);
#pragma omp parallel for schedule(dynamic, 64) if (parallel_sort)
    for (std::size_t k = 0; k < na; ++k) {
      auto b = nb.begin() + off[k], e = nb.begin() + off[k + 1];
      std::sort(b, e);
      len[k] = std::uint32_t(std::unique(b, e) - b);
    }
    // packed back to back in two passes: each block of slots within its own range (threaded), then the
    // blocks to their places in order (each a single move; a destination never lies after its source)
    const std::size_t B = parallel_sort ? std::size_t(omp_get_max_threads()) : 1;
    std::vector<std::uint32_t> kept(B);
#pragma omp parallel for schedule(static, 1) num_threads(int(B)) if (B > 1)
    for (std::size_t b = 0; b < B; ++b) {
      const std::size_t k0 = na * b / B, k1 = na * (b + 1) / B;
      const std::uint32_t start = off[k0];
      std::uint32_t w = start;
      for (std::size_t k = k0; k < k1; ++k) {
        const std::uint32_t src = off[k];
        off[k] = w;
        std::copy(nb.begin() + src, nb.begin() + src + len[k], nb.begin() + w);
        w += len[k];
      }
      kept[b] = w - start;
    }
    std::uint32_t w = 0;
    for (std::size_t b = 0; b < B; ++b) {
      const std::size_t k0 = na * b / B, k1 = na * (b + 1) / B;
      if (k0 == k1) continue;
      const std::uint32_t start = off[k0];
      if (start != w) {
        std::copy(nb.begin() + start, nb.begin() + start + kept[b], nb.begin() + w);
        for (std::size_t k = k0; k < k1; ++k) off[k] -= start - w;
      }
      w += kept[b];
    }
    off[na] = w;
    nb.resize(w);
  }
};

}  // namespace hb
