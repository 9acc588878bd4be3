// SPH with individual time steps (timestep=individual; solvers/sph/sph_bins.hpp, the timeline of
// solvers/common/time_bins.hpp): what the bins must keep and what they must save.
//  - Sedov 2D at 64^2 to t_end, default reactions=exchanged (solvers/sph/sph_exchange.hpp): mass
//    exact, momentum to round-off (at most 1e-12 of sum m|v|; measured 4e-19), and issue 22's energy
//    bound: at most 2e-3 and 3x the global-step run's (measured 2026-12-25: 6.71e-4 against 6.67e-4,
//    1.006x, since the viscosity switch reads the neighbours' signal speeds; 7.04e-4 before).
//    Without the limiter and wake-up the run breaks down or conserves energy far worse (measured:
//    an energy error of 3.9, 5900x; before the switch's change it failed with P < 0 at t = 0.0047).
//  - The same with reactions=gadget2 (GADGET-2: inactive partners take no share): momentum within 1e-4
//    of sum m|v| (issue 22's bound for SPH without the exchange; measured 0.97e-4), energy 2.008e-3 —
//    the bound it misses, hence the exchange.
//  - The active-update ratio over Sedov 3D at 16^3 (deterministic): at least 3x fewer element
//    updates than global steps (measured 3.73; 3.84 before the switch read its neighbours' signal
//    speeds); global steps are 1x by construction.
//  - A smooth flow forced into mixed bins (option mixed_bins=3: the step limit divided by 1, 2, 4, 8
//    in four slabs along x): sound_wave_2d 32^2, L1(rho) at most 1.2x the global-step run's with the
//    same limits (measured 2026-12-25: 3.7851e-3 against 3.7872e-3; gadget2 3.7864e-3).
//    The 1D sound wave, whose L1 at N = 256 is 2e-10 and so all time-integration error, does not
//    hold it: 2.75e-10 against 2.11e-10 (1.30x, gadget2), 1.28x the plain global run at the coarsest step.
//  - Results do not depend on the thread count; a restart is bit-identical to an uninterrupted run
//    (both reactions).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "harness/runner.hpp"
#include "problems/vocabulary/errors.hpp"
#include "tests/support/snapshot_checks.hpp"
#include "tests/support/solvers.hpp"
#include "tests/support/threads_check.hpp"

namespace hb {
namespace {

using testing_support::request;

RunResult sedov_2d(std::vector<std::string> opts, bool must_complete = true) {
  RunRequest r = request("sph", "sedov_2d", 64, std::move(opts));
  r.keep_snapshots_in_memory = true;
  RunResult res = run(r);
  if (must_complete) {
    EXPECT_EQ(res.status, "completed") << res.results.dump();
  }
  return res;
}

double sum_m_abs_v(const Snapshot& s) {
  long double t = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    t += (long double)s.mass[i] * std::sqrt(s.v[i][0] * s.v[i][0] + s.v[i][1] * s.v[i][1] + s.v[i][2] * s.v[i][2]);
  return double(t);
}

// the largest |sum m v| over the axes relative to sum m|v|, on the last snapshot (the blast starts at rest)
double momentum_over_scale(const RunResult& r) {
  EXPECT_FALSE(r.snapshots.empty());
  if (r.snapshots.empty()) return 1;
  const Snapshot& b = r.snapshots.back();
  long double P[3] = {0, 0, 0};
  for (std::size_t i = 0; i < b.size(); ++i)
    for (int d = 0; d < 3; ++d) P[d] += (long double)b.mass[i] * b.v[i][d];
  double worst = 0;
  for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(double(P[d])));
  return worst / sum_m_abs_v(b);
}

TEST(SphIndividualSteps, SedovConservationBoundsAndTheLimiterMatters) {
  const RunResult global = sedov_2d({"timestep=global"});
  const RunResult bins = sedov_2d({"timestep=individual"});
  const RunResult loose = sedov_2d({"timestep=individual", "timestep_limiter=false"}, false);
  EXPECT_EQ(bins.results["summary"]["mass_rel_err"].get<double>(), 0.0);
  const double p = momentum_over_scale(bins);
  EXPECT_LE(p, 1e-12);
  const double e_bins = bins.results["summary"]["energy_rel_err"].get<double>();
  const double e_global = global.results["summary"]["energy_rel_err"].get<double>();
  EXPECT_LE(e_bins, 2e-3);
  EXPECT_LE(e_bins, 3 * e_global);
  // the limiter and wake-up matter: without them the blast breaks down or conserves energy far worse
  if (loose.status == "completed")
    EXPECT_GT(loose.results["summary"]["energy_rel_err"].get<double>(), 10 * e_bins);
  else
    EXPECT_EQ(loose.status, "failed") << loose.results.dump();
  EXPECT_GT(bins.results["counters"]["woken"].get<std::int64_t>(), 0);
  EXPECT_GT(bins.results["counters"]["exchanged_pairs"].get<std::int64_t>(), 0);
  ::testing::Test::RecordProperty("momentum_over_sum_m_abs_v", std::to_string(p));
  ::testing::Test::RecordProperty("energy_rel_err_individual", std::to_string(e_bins));
  ::testing::Test::RecordProperty("energy_rel_err_global", std::to_string(e_global));
  ::testing::Test::RecordProperty("no_limiter", loose.status);
}

// GADGET-2's scheme, kept as an option: momentum only within issue 22's 1e-4 of sum m|v|, and a larger
// energy error than the exchange's (2.008e-3 against 6.71e-4 measured)
// A cold particle beside the blast whose hot neighbour is woken: the neighbour's closing half is
// measured from its longer step's midpoint (negative) with its new, far larger heating, so the
// impulses in flight carried the cold particle's predicted u below zero and the run failed with
// P < 0 at step 18 (sedov_2d 128^2; 64^2 to 112^2 do not reach it). The prediction is floored as the
// particle's own rates' is; 30 steps pass the failure.
TEST(SphIndividualSteps, PredictedInternalEnergyStaysPositiveBesideTheBlast) {
  RunRequest r = request("sph", "sedov_2d", 128, {"timestep=individual"});
  r.max_steps = 30;
  const RunResult res = run(r);
  EXPECT_NE(res.status, "failed") << res.results.dump();
  EXPECT_EQ(res.results["steps"].get<std::int64_t>(), 30);
}

TEST(SphIndividualSteps, Gadget2ReactionsKeepMomentumWithinTheBound) {
  const RunResult g2 = sedov_2d({"timestep=individual", "reactions=gadget2"});
  const RunResult ex = sedov_2d({"timestep=individual", "reactions=exchanged"});
  const double p = momentum_over_scale(g2);
  EXPECT_LE(p, 1e-4);
  EXPECT_GT(p, 1e-9);  // not conserved to round-off: the partners take no share
  EXPECT_GT(g2.results["summary"]["energy_rel_err"].get<double>(),
            2 * ex.results["summary"]["energy_rel_err"].get<double>());
  ::testing::Test::RecordProperty("momentum_over_sum_m_abs_v", std::to_string(p));
}

std::int64_t element_updates(const std::string& timestep) {
  const RunResult r = run(request("sph", "sedov", 16, {"timestep=" + timestep}));
  EXPECT_EQ(r.status, "completed");
  return r.results["element_updates"].get<std::int64_t>();
}

TEST(SphIndividualSteps, SedovAt16CubedTakesAtLeastThreeTimesFewerUpdates) {
  const double ratio = double(element_updates("global")) / double(element_updates("individual"));
  EXPECT_GE(ratio, 3.0);
  ::testing::Test::RecordProperty("active_update_ratio", std::to_string(ratio));
}

double l1_density(const std::string& timestep) {
  const RunResult r = run(request("sph", "sound_wave_2d", 32, {"timestep=" + timestep, "mixed_bins=3"}));
  EXPECT_EQ(r.status, "completed");
  if (timestep == "individual") {
    // the device works: the particles sit in several bins
    const auto& bins = r.results["outputs"].back()["time_bins"];
    int occupied = 0;
    for (const auto& b : bins) occupied += b.get<std::int64_t>() > 0;
    EXPECT_GE(occupied, 3);
  }
  return r.results["summary"]["l1_density"].get<double>();
}

TEST(SphIndividualSteps, SoundWaveInMixedBinsKeepsItsAccuracy) {
  const double global = l1_density("global"), bins = l1_density("individual");
  EXPECT_LE(bins, 1.2 * global);
  ::testing::Test::RecordProperty("l1_ratio", std::to_string(bins / global));
}

// 48^2 = 2304 particles: above the size at which the passes over all particles go parallel.
TEST(SphIndividualSteps, ThreadCountDoesNotChangeTheResult) {
  const Scene sc = testing_support::load("sedov_2d", 48);
  for (const char* f : {"psph", "tsph"})
    for (const char* r : {"exchanged", "gadget2"})
      testing_support::expect_thread_independent(
          "sph", sc, {std::string("formulation=") + f, "timestep=individual", std::string("reactions=") + r},
          [](Solver& s) {
            for (int k = 0; k < 12; ++k) s.advance(0.01);
          });
}

// The blast's early ticks hold fewer than 256 active particles, below which the active set's passes
// stay serial; two slabs of bins on the sound wave (mixed_bins=1) make half or all of 48^2 active at
// each tick, with reactions across the slabs' boundary, so the exchange's parallel passes run.
TEST(SphIndividualSteps, ThreadCountDoesNotChangeTheExchangeOverLargeActiveSets) {
  const Scene sc = testing_support::load("sound_wave_2d", 48);
  testing_support::expect_thread_independent("sph", sc, {"timestep=individual", "mixed_bins=1"}, [](Solver& s) {
    for (int k = 0; k < 12; ++k) s.advance(1.0);
    const StepStats st = s.stats();
    EXPECT_GT(st.counters.at("exchanged_pairs"), 0);
  });
}

TEST(SphIndividualSteps, InterruptedAndRestartedIsBitIdentical) {
  for (const char* f : {"psph", "tsph"})
    for (const char* r : {"exchanged", "gadget2"}) {
      RunRequest base = request("sph", "sedov_2d", 24,
                                {std::string("formulation=") + f, "timestep=individual", std::string("reactions=") + r},
                                {"t_end=0.02", "outputs=[0.01, 0.02]"});
      // also at the first output, where the interval ends: the next one's opening kicks read the last
      // density pass's Parts, which the load takes from the checkpoint (before: not bit-identical)
      testing_support::expect_restarts_bit_identical(base, 9, std::string("sph_bins_") + f + "_" + r);
    }
}

// limiter_ratio=2 keeps neighbours' steps within 2x: more particles are woken and more updates taken than
// with the default 4 (sedov_2d 64^2: 210 k against 151 k, docs/sph.md); 3 is no ratio of power-of-two steps
// and is refused.
TEST(SphIndividualSteps, LimiterRatioTightensTheBins) {
  const RunResult r4 = run(request("sph", "sedov_2d", 32, {"timestep=individual"}));
  const RunResult r2 = run(request("sph", "sedov_2d", 32, {"timestep=individual", "limiter_ratio=2"}));
  ASSERT_EQ(r2.status, "completed");
  EXPECT_GT(r2.results["element_updates"].get<std::int64_t>(), r4.results["element_updates"].get<std::int64_t>());
  EXPECT_GT(r2.results["counters"]["woken"].get<std::int64_t>(), r4.results["counters"]["woken"].get<std::int64_t>());
  EXPECT_THROW(run(request("sph", "sedov_2d", 16, {"timestep=individual", "limiter_ratio=3"})), ConfigError);
}

}  // namespace
}  // namespace hb
