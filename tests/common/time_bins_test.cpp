// The integer timeline and time bins of individual time steps (solvers/common/time_bins.hpp): bins
// from step limits, alignment of a growing step, the wake-up's cut, the next active tick, the ideal
// speed-up of a bin histogram, and exact interval ends.
#include "solvers/common/time_bins.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hb {
namespace {

TEST(TimeLine, BinOfTheLargestPowerOfTwoStepNotAboveTheLimit) {
  TimeLine tl;
  tl.start(0.5, 1.5);  // width 1
  EXPECT_EQ(tl.bin_for(2.0), 0);
  EXPECT_EQ(tl.bin_for(1.0), 0);
  EXPECT_EQ(tl.bin_for(0.99), 1);
  EXPECT_EQ(tl.bin_for(0.5), 1);
  EXPECT_EQ(tl.bin_for(0.26), 2);
  EXPECT_EQ(tl.bin_for(std::ldexp(1.0, -20)), 20);
  EXPECT_EQ(tl.bin_for(std::ldexp(1.0, -20) * 0.999), 21);
  EXPECT_EQ(tl.bin_for(1e-300), -1);  // below the smallest step: the caller fails with dt
  EXPECT_EQ(tl.bin_for(0.0), -1);
  EXPECT_EQ(tl.bin_for(std::nan("")), -1);
}

TEST(TimeLine, TicksMapToTimesAndTheEndIsExact) {
  TimeLine tl;
  tl.start(0.1, 0.3);
  EXPECT_EQ(tl.time(0), 0.1);
  EXPECT_EQ(tl.time(TimeLine::kTicks), 0.3);  // not 0.1 + 0.2 * 1, which rounds
  EXPECT_DOUBLE_EQ(tl.time(TimeLine::kTicks / 2), 0.2);
  EXPECT_FALSE(tl.at_end());
  tl.set_now(TimeLine::kTicks);
  EXPECT_TRUE(tl.at_end());
}

TEST(TimeBins, AStepGrowsOnlyAtABoundaryOfTheLargerStep) {
  TimeBins b;
  b.resize(2);
  const Tick s3 = TimeLine::step_ticks(3);
  b.start_step(0, 3 * s3, 1);  // 3 s3 is no boundary of bins 1 or 2: bin 3
  EXPECT_EQ(b.bin(0), 3);
  EXPECT_EQ(b.end(0), 4 * s3);
  b.start_step(1, 4 * s3, 1);  // 4 s3 = half the interval: a boundary of bin 1
  EXPECT_EQ(b.bin(1), 1);
  EXPECT_EQ(b.end(1), TimeLine::kTicks);
  EXPECT_EQ(b.mid(1), 6 * s3);
}

TEST(TimeBins, WakeCutsTheStepToTheNextBoundaryOfTheAllowedBin) {
  TimeBins b;
  b.resize(2);
  b.start_step(0, 0, 0);  // the whole interval
  const Tick s4 = TimeLine::step_ticks(4);
  EXPECT_FALSE(b.wake(0, 5 * s4 + 3, 0));  // already in bin 0: nothing to do
  EXPECT_TRUE(b.wake(0, 5 * s4 + 3, 4));
  EXPECT_EQ(b.bin(0), 4);
  EXPECT_EQ(b.begin(0), 0);
  EXPECT_EQ(b.end(0), 6 * s4);  // the first boundary of bin 4 after the wake-up
  EXPECT_FALSE(b.wake(0, 5 * s4 + 3, 3));
  b.start_step(1, 6 * s4, 1);         // bin 1 does not fit 6 s4 (= 3/8 of the interval): bin 3
  EXPECT_TRUE(b.wake(1, 6 * s4, 4));  // a step that begins now takes the smaller bin
  EXPECT_EQ(b.begin(1), 6 * s4);
  EXPECT_EQ(b.end(1), 7 * s4);
}

TEST(TimeBins, NextTickActiveSetAndIdealSpeedup) {
  TimeBins b;
  b.resize(4);
  for (std::size_t i = 0; i < 3; ++i) b.start_step(i, 0, 0);
  b.start_step(3, 0, 2);
  EXPECT_EQ(b.next_tick(), TimeLine::step_ticks(2));
  std::vector<std::uint32_t> act;
  b.active_set(TimeLine::step_ticks(2), act);
  EXPECT_EQ(act, std::vector<std::uint32_t>{3});
  const auto h = b.histogram();
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0], 3);
  EXPECT_EQ(h[2], 1);
  // all four on bin 2: 16 updates per interval; with bins 3 * 1 + 1 * 4 = 7
  EXPECT_DOUBLE_EQ(ideal_speedup(h), 16.0 / 7.0);
  TimeBins same;
  same.resize(3);
  for (std::size_t i = 0; i < 3; ++i) same.start_step(i, 0, 5);
  EXPECT_DOUBLE_EQ(ideal_speedup(same.histogram()), 1.0);
}

TEST(TimeBins, CheckpointArraysRoundTrip) {
  TimeBins b;
  b.resize(3);
  b.start_step(0, 0, 1);
  b.start_step(1, 0, 7);
  b.start_step(2, 0, TimeLine::kMaxBin);
  TimeBins c;
  c.assign(b.bins_as_reals(), b.begins_as_reals(), b.ends_as_reals());
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(c.bin(i), b.bin(i));
    EXPECT_EQ(c.end(i), b.end(i));
  }
  EXPECT_EQ(c.bin(2), TimeLine::kMaxBin);
}

}  // namespace
}  // namespace hb
