// solvers/common/thread_seconds.hpp: the sampled per-thread clock of work done inside other loops.
#include "solvers/common/thread_seconds.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

namespace hb {
namespace {

// A piece of work of about a microsecond that the optimiser cannot drop.
double piece(int k) {
  volatile double s = 0;
  for (int q = 0; q < 400; ++q) s = s + std::sqrt(double(q + k));
  return s;
}

// The sampled seconds of 64 000 alike pieces estimate their whole time (measured around the loop, which
// adds only the loop's own cost): within 25%; take() zeroes the sum.
TEST(ThreadSeconds, SampledSumEstimatesTheWholeTime) {
  ThreadSeconds clock;
  clock.reserve();
  double sink = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 64000; ++k) clock.time([&] { sink += piece(k); });
  const std::chrono::duration<double> whole = std::chrono::steady_clock::now() - t0;
  const double sampled = clock.take();
  ::testing::Test::RecordProperty("sampled_over_whole", std::to_string(sampled / whole.count()));
  EXPECT_GT(sink, 0);
  EXPECT_NEAR(sampled / whole.count(), 1.0, 0.25);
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
