// Records emitted by a parallel loop over slots (the active particles of a tick), each thread into
// its own part, put together in slot order, a slot's records in the order it emitted them: the same
// sequence for any number of threads and any schedule, without a sort.
//
// The exchange's loops (sph_exchange.hpp) once ran on a dynamic schedule, which leaves the records of
// consecutive slots in different threads' parts; concatenating the parts and stable-sorting by slot
// gave this order, but serially (sph sedov 32^3 with individual steps: 0.06 s of the pairs' reactions
// and 0.2 s of the impulses in flight a run, on one core while the other waited). They run on static
// blocks now; recording each slot's segment (thread, start, length) as it is written keeps their
// order independent of the schedule all the same, and gather() copies the segments in parallel.
#pragma once
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "solvers/common/thread_part.hpp"

namespace hb {

template <class T>
class SlotParts {
 public:
  // before the loop: `slots` slots, up to `threads` threads
  void reset(std::size_t slots, int threads) {
    if (int(parts_.size()) < threads) parts_.resize(std::size_t(threads));
    for (auto& p : parts_) p.clear();
    seg_.assign(slots, Seg{});
  }

  // A thread's writer, made inside the parallel region (its part is taken out of the shared array
  // meanwhile, thread_part.hpp); slot k's records are those pushed between open(k) and close(k).
  class Writer {
   public:
    Writer(SlotParts& s, int thread) : s_(s), thread_(thread), part_(s.parts_[std::size_t(thread)]) {}
    void open(std::size_t k) {
      k_ = k;
      begin_ = part_.get().size();
    }
    void push_back(const T& x) { part_.get().push_back(x); }
    void close() {
      s_.seg_[k_] = Seg{std::uint32_t(thread_), std::uint32_t(begin_), std::uint32_t(part_.get().size() - begin_)};
    }

   private:
    SlotParts& s_;
    int thread_;
    ThreadPart<T> part_;
    std::size_t k_ = 0, begin_ = 0;
  };

  std::size_t size() const {
    std::size_t s = 0;
    for (const auto& p : parts_) s += p.size();
    return s;
  }

  // Every record in slot order into out[at ...] (out is resized to at + size()), op(slot, record) ->
  // out's element type; the copy threads over the slots if `parallel`.
  template <class U, class Op>
  void gather(std::vector<U>& out, std::size_t at, bool parallel, Op&& op) {
    const std::size_t ns = seg_.size();
    off_.resize(ns + 1);
    off_[0] = at;
    for (std::size_t k = 0; k < ns; ++k) off_[k + 1] = off_[k] + seg_[k].count;
    out.resize(off_[ns]);
#pragma omp parallel for schedule(static) if (parallel)
    for (std::size_t k = 0; k < ns; ++k) {
      const T* src = parts_[seg_[k].thread].data() + seg_[k].begin;
      for (std::uint32_t q = 0; q < seg_[k].count; ++q) out[off_[k] + q] = op(k, src[q]);
    }
  }
  void gather(std::vector<T>& out, bool parallel) {
    gather(out, 0, parallel, [](std::size_t, const T& x) { return x; });
  }

  std::size_t bytes() const {
    std::size_t s = seg_.capacity() * sizeof(Seg) + off_.capacity() * sizeof(std::size_t);
    for (const auto& p : parts_) s += p.capacity() * sizeof(T);
    return s;
  }

 private:
  struct Seg {
    std::uint32_t thread = 0, begin = 0, count = 0;
  };
  std::vector<std::vector<T>> parts_;
  std::vector<Seg> seg_;
  std::vector<std::size_t> off_;
};

}  // namespace hb
