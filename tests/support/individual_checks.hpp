#pragma once
// Checks of the effects with individual time steps, shared by the families' test folders (header only).
//  - occupied_bins: how many time bins the last output's histogram holds particles or cells in;
//  - expect_viscous_decay: PROBLEMS.md `shear_wave`'s bound (within 1% of exp(-nu k^2 t)), that the
//    wave did decay, and that the viscosity's seconds are reported apart from the hydro's;
//  - expect_frozen_layer_held: exactly the frozen wall layer ends where it began;
//  - mixed_bins_tracer_run: kelvin_helmholtz with the scalar in three slabs of bins (mixed_bins=2);
//  - expect_uniform_tracer_stays_uniform: a uniform tracer (0.3) in those bins stays 0.3 to round-off;
//  - expect_tracer_mixes: the KHI tracer conserved to round-off, within [0, 1], its mixed volume grown;
//  - expect_tracer_restarts_bit_identical: a restart of the tracer run, mid-interval and at an output;
//  - expect_far_stop_runs: advance(1e30) with individual steps takes one tick per call (the interval is
//    capped at 2^40 of the smallest step, time_bins.hpp interval_end).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "harness/runner.hpp"
#include "tests/support/snapshot_checks.hpp"
#include "tests/support/solvers.hpp"

namespace hb::testing_support {

inline int occupied_bins(const RunResult& r) {
  int occupied = 0;
  for (const auto& b : r.results["outputs"].back()["time_bins"]) occupied += b.get<std::int64_t>() > 0;
  return occupied;
}

inline void expect_viscous_decay(const RunResult& r) {
  const double e = metric(r, "shear_wave_decay_rel_err");
  ::testing::Test::RecordProperty("decay_rel_err", std::to_string(e));
  EXPECT_LE(std::abs(e), 0.01);
  EXPECT_LT(metric(r, "shear_wave_amplitude"), 0.5e-3);  // it decayed: the bound is not met trivially
  ASSERT_EQ(r.results["effects"].size(), 2u);
  EXPECT_EQ(r.results["effects"][1]["name"], "viscosity");
  EXPECT_GT(r.results["effects"][1]["cpu_seconds"].get<double>(), 0);
}

// `r` must keep its snapshots in memory.
inline void expect_frozen_layer_held(const RunResult& r) {
  ASSERT_FALSE(r.snapshots.empty());
  const Snapshot &a = r.snapshots.front(), &b = r.snapshots.back();
  std::int64_t held = 0;
  for (std::size_t i = 0; i < b.size(); ++i) held += a.x[i][0] == b.x[i][0] && a.x[i][1] == b.x[i][1];
  const std::int64_t frozen = r.results["counters"]["frozen_particles"].get<std::int64_t>();
  EXPECT_GT(frozen, 0);
  EXPECT_EQ(held, frozen);  // exactly the wall layers are held, every other particle moved
}

inline RunResult mixed_bins_tracer_run(const std::string& solver, std::vector<std::string> sets, int n) {
  RunRequest r = request(solver, "kelvin_helmholtz", n, {"timestep=individual", "mixed_bins=2"}, std::move(sets));
  r.keep_snapshots_in_memory = true;
  RunResult res = run(r);
  EXPECT_EQ(res.status, "completed") << res.results["failure"].dump();
  return res;
}

inline void expect_uniform_tracer_stays_uniform(const std::string& solver) {
  const RunResult r = mixed_bins_tracer_run(
      solver, {"effects=[\"hydro\",\"scalar\"]", "effect_parameters={\"scalar\":{\"uniform\":0.3}}", "t_end=0.5"}, 16);
  ASSERT_FALSE(r.snapshots.empty());
  const Snapshot& s = r.snapshots.back();
  ASSERT_EQ(s.scalar.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) ASSERT_NEAR(s.scalar[i], 0.3, 1e-14) << i;
}

// kelvin_helmholtz 32 to t = 2.1; returns the mixed volume at its end.
inline double expect_tracer_mixes(const std::string& solver) {
  const RunResult r = mixed_bins_tracer_run(
      solver, {"effects=[\"hydro\",\"scalar\"]", "metrics=[\"mixed_volume_fraction\"]", "t_end=2.1"}, 32);
  EXPECT_GE(occupied_bins(r), 3);
  EXPECT_FALSE(r.snapshots.empty());
  if (r.snapshots.empty()) return 0;
  expect_tracer_conserved(r.snapshots.front(), r.snapshots.back());
  const double early = metric(r, "mixed_volume_fraction", 0.5), late = metric(r, "mixed_volume_fraction", 2.1);
  ::testing::Test::RecordProperty("mixed_volume_fraction_end", std::to_string(late));
  EXPECT_GT(late, early);
  return late;
}

// kelvin_helmholtz_mixing 16 with its tracer in mixed bins, stopped mid-interval and at its first
// output, then restarted: bit-identical (the accumulated tracer is checkpointed).
inline void expect_tracer_restarts_bit_identical(const std::string& solver) {
  const RunRequest base = request(solver, "kelvin_helmholtz_mixing", 16, {"timestep=individual", "mixed_bins=2"},
                                  {"t_end=0.1", "outputs=[0.05, 0.1]"});
  expect_restarts_bit_identical(base, 30, solver + "_bins_tracer");
}

inline void expect_far_stop_runs(const std::string& solver, const std::string& scene_name, int n) {
  const Scene scene = load(scene_name, n);
  auto s = make(solver, scene, {"timestep=individual"});
  const Snapshot a = s->view();
  for (int k = 0; k < 40; ++k) s->advance(1e30);
  EXPECT_EQ(s->stats().steps, 40) << solver;
  EXPECT_GT(s->time(), 0) << solver;
  EXPECT_LT(s->time(), 1e20) << solver;
  // out of step (no synchronisation point yet) the accumulated fluxes are not in the view: its state
  // is only checked to be a state
  const Snapshot b = s->view();
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < b.size(); ++i) ASSERT_TRUE(b.rho[i] > 0 && b.P[i] > 0 && std::isfinite(b.v[i][0])) << i;
}

}  // namespace hb::testing_support
