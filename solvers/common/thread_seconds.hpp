#pragma once
// Seconds spent in a piece of work that runs many times inside a threaded loop of other work (an
// effect's pair terms evaluated within the hydro pair loop, as individual time steps do), so that the
// effect's CPU time can be reported apart from the loop's. Sampled: every kEvery-th piece of a thread
// is timed and counts kEvery times. Timing each piece cost more than the piece (SPH's diffusion pairs,
// shear_wave 128: 18.7 -> 30.5 CPU s with two steady-clock reads per pair on this kvm-clock VM); the
// pieces are alike (one pair each), so the sampled sum estimates the total to within its count's
// statistics. A sample's clock reads themselves (~20 ns back to back here, as long as a diffusion pair)
// are measured once (reserve: the median of 1001 back-to-back pairs) and taken off each sample. Each
// thread sums into its own cache line. The clock is a parameter so that tests can drive the sums with a
// clock of their own (tests/common/thread_seconds_test.cpp).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace hb {

template <class Clock>
class BasicThreadSeconds {
 public:
  // Sized for the most threads any parallel region may use; called outside parallel regions.
  void reserve() {
    const std::size_t n = std::size_t(omp_get_max_threads());
    if (slots_.size() < n) slots_.resize(n);
    std::vector<double> d(1001);
    for (double& x : d) {
      const auto a = Clock::now();
      const std::chrono::duration<double> b = Clock::now() - a;
      x = b.count();
    }
    std::nth_element(d.begin(), d.begin() + 500, d.end());
    overhead_ = d[500];
  }
  static constexpr unsigned kEvery = 64;
  template <class Work>
  void time(Work&& work) {
    const std::size_t t = std::size_t(omp_get_thread_num());
    if (t >= slots_.size()) {  // more threads than at reserve (a test that raises the count): untimed
      work();
      return;
    }
    Slot& slot = slots_[t];
    if (++slot.count % kEvery != 0) {
      work();
      return;
    }
    const auto t0 = Clock::now();
    work();
    const std::chrono::duration<double> dt = Clock::now() - t0;
    slot.seconds += kEvery * std::max(0.0, dt.count() - overhead_);
  }
  // The seconds summed since the last take, over all threads; zeroes them.
  double take() {
    double s = 0;
    for (Slot& slot : slots_) {
      s += slot.seconds;
      slot.seconds = 0;
    }
    return s;
  }

 private:
  struct alignas(64) Slot {
    double seconds = 0;
    unsigned count = 0;
  };
  std::vector<Slot> slots_;
  double overhead_ = 0;  // seconds of a sample's two clock reads
};

using ThreadSeconds = BasicThreadSeconds<std::chrono::steady_clock>;

}  // namespace hb
