// solvers/common/thread_seconds.hpp: the sampled per-thread clock of work done inside other loops,
// driven by a clock of the test's own, so that the sums are exact and do not depend on the machine's
// load (a real-clock comparison measured 0.70 to 1.30 of the whole time beside other jobs).
#include "solvers/common/thread_seconds.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>

namespace hb {
namespace {

// A clock that advances only when the test says: each read costs `per_read` ns, each piece of work
// the ns it adds.
struct TestClock {
  using duration = std::chrono::nanoseconds;
  using rep = duration::rep;
  using period = duration::period;
  using time_point = std::chrono::time_point<TestClock>;
  static constexpr bool is_steady = true;
  static inline std::int64_t ns = 0, per_read = 0;
  static time_point now() {
    ns += per_read;
    return time_point(duration(ns));
  }
};

// 64 000 pieces of 1000 ns: every 64th timed and counted 64 times gives the whole 64 ms exactly, with
// the clock's own reads (30 ns each, so 30 ns between two back-to-back ones) taken off each sample;
// take() zeroes the sum. Without the sampling's factor the sum would be 1 ms, without the subtraction
// 64 * 1000 * 1030 ns.
TEST(ThreadSeconds, SampledSumIsTheWholeTimeLessTheClockReads) {
  TestClock::ns = 0;
  TestClock::per_read = 30;
  BasicThreadSeconds<TestClock> clock;
  clock.reserve();
  int done = 0;
  for (int k = 0; k < 64000; ++k)
    clock.time([&] {
      TestClock::ns += 1000;
      ++done;
    });
  EXPECT_EQ(done, 64000);
  EXPECT_NEAR(clock.take(), 64000 * 1000e-9, 1e-12);
  EXPECT_EQ(clock.take(), 0.0);
}

// More threads than at reserve (a run whose thread count was raised after its set-up): the work runs,
// untimed, instead of writing past the slots.
TEST(ThreadSeconds, MoreThreadsThanReservedRunUntimed) {
  ThreadSeconds clock;  // not reserved: no slot at all
  int done = 0;
  clock.time([&] { ++done; });
  EXPECT_EQ(done, 1);
  EXPECT_EQ(clock.take(), 0.0);
}

}  // namespace
}  // namespace hb
