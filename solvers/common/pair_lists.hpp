// Symmetric neighbour lists of the particle families (SPH, MFM/MFV), built once per step from the
// gather lists of the smoothing-length pass:
//   nb(i) = { j' : |x_j' - x_i| < max(H_i, H_j) }, sorted, self excluded,
// the union of i's gather list {j' : r < H_i} and the transpose of all gather lists (i' appears in j's
// gather list under the inverse image). This saves a second tree query. The gather pass makes its
// pair test with exactly antisymmetric displacements, so the relation is symmetric bit for bit, and
// the lists are the same for any number of threads.
#pragma once
#include <cstdint>
#include <vector>

#include "solvers/common/neighbours.hpp"

namespace hb {

// Grows a scratch array without shrinking it, and with an eighth to spare: fresh allocations each
// step cost page faults.
template <class V>
void fit(V& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 8);
  v.resize(n);
}

struct PairLists {
  std::vector<std::uint32_t> off;  // nb(i) = nb[off[i] .. off[i+1])
  std::vector<NeighbourEntry> nb;

  // Scratch kept between steps (fresh allocations each step cost page faults); a caller may reuse
  // `toff` and `tr` as scratch of its own after build() (MFM's partner slots do).
  std::vector<const NeighbourEntry*> gptr;
  std::vector<std::uint32_t> toff;
  std::vector<std::vector<std::uint32_t>> tcount;
  std::vector<NeighbourEntry> tr;

  // parts[t] holds, in order, the sorted gather lists of the particles [n t / nth, n (t+1) / nth);
  // glen[i + 1] the length of i's (glen[0] = 0); glen is turned into offsets. `parallel`: OpenMP loops
  // over particles (below a few thousand particles one thread is faster).
  void build(int nth, const std::vector<std::vector<NeighbourEntry>>& parts, std::vector<std::uint32_t>& glen,
             bool parallel);
  // The same from each particle's sorted gather list wherever it is: lists[i], glen[i + 1] long (a caller
  // whose lists are already in one array need not copy them into parts).
  void build(int nth, const NeighbourEntry* const* lists, std::vector<std::uint32_t>& glen, bool parallel);
  std::size_t bytes() const;

 private:
  void join(int nth, std::vector<std::uint32_t>& goff, bool parallel);  // from gptr and the offsets goff
};

}  // namespace hb
