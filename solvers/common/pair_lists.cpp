#include "solvers/common/pair_lists.hpp"

#include <omp.h>

#include <algorithm>
#include <utility>

namespace hb {

void PairLists::build(int nth, const std::vector<std::vector<NeighbourEntry>>& parts, std::vector<std::uint32_t>& goff,
                      bool par) {
  const std::size_t n = goff.size() - 1;
  for (std::size_t i = 0; i < n; ++i) goff[i + 1] += goff[i];
  // the gather list of i, in place in its thread's buffer (threads took contiguous ranges)
  std::vector<const NeighbourEntry*>& gp = gptr;
  gp.resize(n);
  for (int t = 0; t < nth; ++t) {
    const std::size_t ib = n * t / nth, ie = n * (t + 1) / nth;
    for (std::size_t i = ib; i < ie; ++i) gp[i] = parts[t].data() + (goff[i] - goff[ib]);
  }
  join(nth, goff, par);
}

void PairLists::build(int nth, const NeighbourEntry* const* lists, std::vector<std::uint32_t>& goff, bool par) {
  const std::size_t n = goff.size() - 1;
  for (std::size_t i = 0; i < n; ++i) goff[i + 1] += goff[i];
  gptr.assign(lists, lists + n);
  join(nth, goff, par);
}

void PairLists::join(int nth, std::vector<std::uint32_t>& goff, bool par) {
  const std::size_t n = goff.size() - 1;
  const std::vector<const NeighbourEntry*>& gp = gptr;
  // transpose: a counting sort in which every target receives its sources in increasing order. Each
  // thread counts its own (contiguous) block of sources per target; a target's slots are then laid
  // out block after block, so the result is the serial one for any number of threads.
  toff.assign(n + 1, 0);
  std::vector<std::vector<std::uint32_t>>& cnt = tcount;
  if (int(cnt.size()) < nth) cnt.resize(nth);
#pragma omp parallel num_threads(nth)
  {
    const int t = omp_get_thread_num();
    std::vector<std::uint32_t>& c = cnt[t];
    c.assign(n, 0);
    for (std::size_t i = n * t / nth; i < n * (t + 1) / nth; ++i)
      for (const NeighbourEntry* e = gp[i]; e != gp[i] + (goff[i + 1] - goff[i]); ++e) ++c[neighbour_index(*e)];
  }
  for (std::size_t j = 0; j < n; ++j) {
    std::uint32_t s = toff[j];
    for (int t = 0; t < nth; ++t) {
      const std::uint32_t k = cnt[t][j];
      cnt[t][j] = s;  // now the first slot of block t for target j
      s += k;
    }
    toff[j + 1] = s;
  }
  fit(tr, goff[n]);
#pragma omp parallel num_threads(nth)
  {
    const int t = omp_get_thread_num();
    std::vector<std::uint32_t>& fill = cnt[t];
    const std::size_t ib = n * t / nth, ie = n * (t + 1) / nth;
    for (std::size_t i = ib; i < ie; ++i) {
      const NeighbourEntry* g = gp[i];
      const std::uint32_t c = goff[i + 1] - goff[i];
      for (std::uint32_t k = 0; k < c; ++k) {
        const std::uint32_t j = neighbour_index(g[k]);
        tr[fill[j]++] = pack_neighbour(std::uint32_t(i), ParticleDomain::inverse(neighbour_image(g[k])));
      }
    }
  }
  // merge: counts, then entries
  off.assign(n + 1, 0);
  auto merge = [&](std::size_t i, NeighbourEntry* out) {
    NeighbourEntry* t0 = tr.data() + toff[i];
    NeighbourEntry* t1 = tr.data() + toff[i + 1];
    // sources arrive in increasing order; one source's images may be out of order
    for (NeighbourEntry* p = t0 + 1; p < t1; ++p)
      for (NeighbourEntry* q = p; q > t0 && *(q - 1) > *q; --q) std::swap(*(q - 1), *q);
    const NeighbourEntry* a = gp[i];
    const NeighbourEntry* ae = a + (goff[i + 1] - goff[i]);
    const NeighbourEntry* b = t0;
    std::uint32_t c = 0;
    while (a < ae || b < t1) {
      NeighbourEntry v;
      if (b >= t1 || (a < ae && *a < *b))
        v = *a++;
      else if (a >= ae || *b < *a)
        v = *b++;
      else {
        v = *a++;
        ++b;
      }
      if (out) out[c] = v;
      ++c;
    }
    return c;
  };
#pragma omp parallel for schedule(static) if (par)
  for (std::size_t i = 0; i < n; ++i) off[i + 1] = merge(i, nullptr);
  for (std::size_t i = 0; i < n; ++i) off[i + 1] += off[i];
  fit(nb, off[n]);
#pragma omp parallel for schedule(static) if (par)
  for (std::size_t i = 0; i < n; ++i) merge(i, nb.data() + off[i]);
}

std::size_t PairLists::bytes() const {
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t b = cap(off) + cap(nb) + cap(gptr) + cap(toff) + cap(tr);
  for (const auto& c : tcount) b += cap(c);
  return b;
}

}  // namespace hb
