// MFM and MFV with individual time steps (timestep=individual; solvers/mfm/meshless_bins.hpp, the
// timeline of solvers/common/time_bins.hpp): what the bins must keep and what they must save.
//  - Sedov 2D at 64^2 to t_end: every pair's flux is applied to both particles, so mass and momentum
//    are conserved to round-off, and so is energy where the entropy switch (which replaces E by its
//    adiabatic value, a deliberate non-conservation) is off. With the switch (the default) the energy
//    error is no larger than with global steps (issue 22): measured 0 against 1.4e-9 (mfm) and 4.3e-9
//    (mfv). It was 6.8e-8 / 1.5e-7 while the switch's shock test read div v of a long step's start:
//    the particles the shock reached within their step lost their shock heating; the candidates are
//    now decided on their compression over the step (Meshless::decide_entropy_switch).
//  - Sedov 3D at 32^3 (issue 22's cost runs): density jump within 0.02 and shock radius within half a
//    mean spacing of the global-step run's (measured mfm 0.8890 / 0.3630 against 0.8925 / 0.3627, mfv
//    0.9616 / 0.3754 against 0.9513 / 0.3753). At 2D 64^2 the jumps differ more (mfm -0.006, mfv
//    -0.024: the jump of a few particles at that resolution), at 128^2 less (mfm -0.004, mfv +0.004).
//  - Without the limiter and wake-up, cold particles in the coarsest bin take the blast's fluxes at
//    once: the energy error grows from 0 to 0.39 (mfm), the test proves the limiter matters.
//  - The active-update ratio over Sedov 3D at 16^3 (deterministic): at least 2.5x fewer element
//    updates than global steps (measured mfm 4.5).
//  - A smooth flow forced into mixed bins (option mixed_bins=3: the step limit divided by 1, 2, 4, 8 in
//    four slabs along x): sound_wave_2d 32^2, L1(rho) at most 1.2x the global-step run's with the same
//    limits (measured mfm 1.004x).
//  - Noh 2D at 32^2 (cold converging flow) completes, near the global-step run's metrics.
//  - A fast uniform flow across the periodic box (cold_flow 32^2) keeps the global run's accuracy.
//  - Results do not depend on the thread count; a restart is bit-identical to an uninterrupted run.
//  - Viscosity and conduction: the viscous shear wave in mixed bins keeps its decay rate; both effects
//    conserve to round-off in mixed bins. MFV's scalar: uniform stays uniform, the tracer mass is
//    conserved. Gravity: free fall exact in mixed bins, the hydrostatic box at rest.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "harness/runner.hpp"
#include "problems/vocabulary/errors.hpp"
#include "tests/support/individual_checks.hpp"
#include "tests/support/snapshot_checks.hpp"
#include "tests/support/solvers.hpp"
#include "tests/support/threads_check.hpp"

namespace hb {
namespace {

using testing_support::request;

RunResult sedov_2d(const std::string& solver, std::vector<std::string> opts) {
  RunRequest r = request(solver, "sedov_2d", 64, std::move(opts));
  r.keep_snapshots_in_memory = true;
  RunResult res = run(r);
  EXPECT_EQ(res.status, "completed") << res.results.dump();
  return res;
}

double summary(const RunResult& r, const char* key) { return r.results["summary"][key].get<double>(); }

class MeshlessIndividualSteps : public ::testing::TestWithParam<const char*> {};

TEST_P(MeshlessIndividualSteps, SedovConservesExactlyAndMatchesGlobalSteps) {
  const std::string solver = GetParam();
  const RunResult global = sedov_2d(solver, {"timestep=global"});
  const RunResult bins = sedov_2d(solver, {"timestep=individual"});
  const RunResult exact = sedov_2d(solver, {"timestep=individual", "entropy_switch=false"});
  for (const RunResult* r : {&bins, &exact}) {
    ASSERT_FALSE(r->snapshots.empty());
    const Snapshot& b = r->snapshots.back();
    long double P[3] = {0, 0, 0}, scale = 0, M = 0;
    for (std::size_t i = 0; i < b.size(); ++i) {
      for (int d = 0; d < 3; ++d) P[d] += (long double)b.mass[i] * b.v[i][d];  // the blast starts at rest
      scale += (long double)b.mass[i] * std::sqrt(b.v[i][0] * b.v[i][0] + b.v[i][1] * b.v[i][1]);
      M += b.mass[i];
    }
    for (int d = 0; d < 3; ++d) EXPECT_LE(std::abs(double(P[d])), 1e-12 * double(scale)) << "axis " << d;
    EXPECT_LE(summary(*r, "mass_rel_err"), 1e-14);
  }
  EXPECT_LE(summary(exact, "energy_rel_err"), 1e-13);
  EXPECT_LE(summary(bins, "energy_rel_err"), std::max(summary(global, "energy_rel_err"), 1e-13));
  EXPECT_GT(bins.results["counters"]["woken"].get<std::int64_t>(), 0);
  EXPECT_GT(bins.results["outputs"].back()["ideal_speedup"].get<double>(), 2.0);
  for (const char* k : {"energy_rel_err", "density_jump", "shock_radius"}) {
    ::testing::Test::RecordProperty(std::string(k) + "_global", std::to_string(summary(global, k)));
    ::testing::Test::RecordProperty(std::string(k) + "_individual", std::to_string(summary(bins, k)));
  }
}

// Issue 22's accuracy bounds for the cost runs: Sedov 3D at 32^3, the density jump within 0.02 and the
// shock radius within half a mean spacing of the global-step run's.
TEST_P(MeshlessIndividualSteps, Sedov32CubedMatchesGlobalSteps) {
  const RunResult global = run(request(GetParam(), "sedov", 32, {"timestep=global"}));
  const RunResult bins = run(request(GetParam(), "sedov", 32, {"timestep=individual"}));
  ASSERT_EQ(global.status, "completed");
  ASSERT_EQ(bins.status, "completed");
  EXPECT_NEAR(summary(bins, "density_jump"), summary(global, "density_jump"), 0.02);
  EXPECT_NEAR(summary(bins, "shock_radius"), summary(global, "shock_radius"), 0.5 / 32);
  for (const char* k : {"density_jump", "shock_radius"}) {
    ::testing::Test::RecordProperty(std::string(k) + "_global", std::to_string(summary(global, k)));
    ::testing::Test::RecordProperty(std::string(k) + "_individual", std::to_string(summary(bins, k)));
  }
}

TEST_P(MeshlessIndividualSteps, SedovAt16CubedTakesFewerUpdates) {
  auto updates = [&](const std::string& ts) {
    const RunResult r = run(request(GetParam(), "sedov", 16, {"timestep=" + ts}));
    EXPECT_EQ(r.status, "completed");
    return double(r.results["element_updates"].get<std::int64_t>());
  };
  const double ratio = updates("global") / updates("individual");
  EXPECT_GE(ratio, 2.5);
  ::testing::Test::RecordProperty("active_update_ratio", std::to_string(ratio));
}

// Noh 2D at 32^2, a cold converging flow: where a long step's summed fluxes would leave u <= 0 the
// particle takes the entropy switch's adiabatic value (meshless_bins.hpp); the run completes and its
// central density and L1 stay near the global-step run's (measured mfm 13.40 / 0.455 against 13.48 /
// 0.452, mfv 11.56 / 0.602 against 11.71 / 0.594; mfv failed at t = 0.125 before).
TEST_P(MeshlessIndividualSteps, ColdConvergingFlowCompletes) {
  const RunResult global = run(request(GetParam(), "noh_2d", 32, {"timestep=global"}));
  const RunResult bins = run(request(GetParam(), "noh_2d", 32, {"timestep=individual"}));
  ASSERT_EQ(global.status, "completed");
  ASSERT_EQ(bins.status, "completed") << bins.results["failure"].dump();
  EXPECT_NEAR(summary(bins, "central_density"), summary(global, "central_density"),
              0.03 * summary(global, "central_density"));
  EXPECT_LE(summary(bins, "l1_rel_density"), 1.05 * summary(global, "l1_rel_density"));
}

// cold_flow at 32^2, a fast uniform flow across the periodic box: the faces of particles that cross a
// side within a step were lost until the gather lists' image codes were taken to the tick's frame
// (Meshless::tick_frame): l1_density 0.0214 and pressure deviation 0.136 against the global run's
// 0.00106 and 0.0060; now 0.00099 and 0.0061.
TEST_P(MeshlessIndividualSteps, FastUniformFlowAcrossThePeriodicBoxMatchesGlobalSteps) {
  const RunResult global = run(request(GetParam(), "cold_flow", 32, {"timestep=global"}));
  const RunResult bins = run(request(GetParam(), "cold_flow", 32, {"timestep=individual"}));
  ASSERT_EQ(global.status, "completed");
  ASSERT_EQ(bins.status, "completed");
  for (const char* k : {"l1_density", "pressure_deviation_max"})
    EXPECT_LE(summary(bins, k), 1.2 * summary(global, k)) << k;
}

// einfeldt_123 at 128: mfv failed with negative mass at t = 0.0082 at the far edge of the left outflow
// buffer, drained over its long step by its neighbours' shorter ones, until each pair's mass exchange
// was capped at a tenth of the donor's mass (Meshless::cap_mass_exchange, GIZMO's MFV limiter); the
// cap fired 43 times, all in the buffers. Measured l1_density mfv 0.0284 against 0.0276 with global
// steps, mfm 0.0177 against 0.0188.
TEST_P(MeshlessIndividualSteps, NearVacuumCompletes) {
  const RunResult global = run(request(GetParam(), "einfeldt_123", 128, {"timestep=global"}));
  const RunResult bins = run(request(GetParam(), "einfeldt_123", 128, {"timestep=individual"}));
  ASSERT_EQ(global.status, "completed");
  ASSERT_EQ(bins.status, "completed") << bins.results["failure"].dump();
  for (const char* k : {"l1_density", "l1_velocity", "l1_pressure"})
    EXPECT_LE(summary(bins, k), 1.1 * summary(global, k)) << k;
}

TEST_P(MeshlessIndividualSteps, SoundWaveInMixedBinsKeepsItsAccuracy) {
  auto l1 = [&](const std::string& ts) {
    const RunResult r = run(request(GetParam(), "sound_wave_2d", 32, {"timestep=" + ts, "mixed_bins=3"}));
    EXPECT_EQ(r.status, "completed");
    if (ts == "individual") {
      EXPECT_GE(testing_support::occupied_bins(r), 3);
    }
    return summary(r, "l1_density");
  };
  const double global = l1("global"), bins = l1("individual");
  EXPECT_LE(bins, 1.2 * global);
  ::testing::Test::RecordProperty("l1_ratio", std::to_string(bins / global));
}

// sedov_2d at 48^2 = 2304 particles (above the size at which the passes over all particles go
// parallel), 12 intervals on one and on two threads: the same bits.
void expect_thread_independent(const std::string& solver, const std::vector<std::string>& opts) {
  testing_support::expect_thread_independent(solver, testing_support::load("sedov_2d", 48), opts, [](Solver& s) {
    for (int k = 0; k < 12; ++k) s.advance(0.01);
  });
}

TEST_P(MeshlessIndividualSteps, ThreadCountDoesNotChangeTheResult) {
  expect_thread_independent(GetParam(), {"timestep=individual"});
}

// An interval's first tick adds the pairs within a thread's block of particles at once and stores
// only those into later blocks, which the later blocks' threads add first (all_active_fluxes). With
// eight threads on 16^2 particles (blocks of two rows) a particle takes stored pairs from two earlier
// blocks, in their order (taking them in the other order fails this). The first interval (to t =
// 0.01: its first tick and the ticks after) must give one thread's bits.
TEST_P(MeshlessIndividualSteps, FirstTickAcrossManyThreadBlocksIsTheSerialSum) {
  const Scene sc = testing_support::load("sedov_2d", 16);
  Snapshot ref;
  for (int threads : {1, 8}) {
    omp_set_num_threads(threads);
    auto s = testing_support::make(GetParam(), sc, {"timestep=individual"});
    s->advance(0.01);
    if (threads == 1)
      ref = s->view();
    else
      testing_support::expect_identical(ref, s->view());
  }
  omp_set_num_threads(omp_get_num_procs());
}

// An interval's first tick without stored pair amounts (pair_fluxes=recomputed; auto does this above
// 1 GiB of them, e.g. sedov_thesis 128^3): each pair evaluated from both sides in its owner's
// orientation. Conservation as with stored amounts and the same result: each accumulator sums in its
// list's order either way (measured bit-identical here; a particle's pairs with its own periodic
// images may sum in another order), and no dependence on the thread count.
TEST_P(MeshlessIndividualSteps, FirstTickWithoutStoredAmountsConservesAndAgrees) {
  const RunResult stored = sedov_2d(GetParam(), {"timestep=individual", "entropy_switch=false", "pair_fluxes=stored"});
  const RunResult again =
      sedov_2d(GetParam(), {"timestep=individual", "entropy_switch=false", "pair_fluxes=recomputed"});
  EXPECT_LE(summary(again, "mass_rel_err"), 1e-14);
  EXPECT_LE(summary(again, "energy_rel_err"), 1e-13);
  EXPECT_LE(summary(again, "momentum_err"), 1e-12);
  for (const char* k : {"density_jump", "shock_radius", "l1_density_profile"}) {
    EXPECT_NEAR(summary(again, k), summary(stored, k), 1e-9 * std::abs(summary(stored, k))) << k;
    ::testing::Test::RecordProperty(std::string(k) + "_difference",
                                    std::to_string(summary(again, k) - summary(stored, k)));
  }
  expect_thread_independent(GetParam(), {"timestep=individual", "pair_fluxes=recomputed"});
}

TEST_P(MeshlessIndividualSteps, InterruptedAndRestartedIsBitIdentical) {
  RunRequest base =
      request(GetParam(), "sedov_2d", 24, {"timestep=individual"}, {"t_end=0.05", "outputs=[0.02, 0.05]"});
  // also at the first output, where the interval ends: the next one's bins read the last geometry's
  // signal speeds, which the checkpoint carries there too (before: not bit-identical)
  testing_support::expect_restarts_bit_identical(base, 15, std::string("meshless_bins_") + GetParam());
}

// Uniform gravity with individual steps: each particle's kick over its own step at its close (the
// global step's kick and work), the face states and the predicted neighbours kicked by g over the time
// since their step began, the frozen wall layer held. A uniform box falls freely, v = g t, in one bin
// and in mixed bins; the hydrostatic box with its frozen walls stays at rest within the particle bound
// 1e-2 (tests/effects: measured 2.5e-5 with global steps, 2.6e-5 with individual ones for mfm).
TEST_P(MeshlessIndividualSteps, UniformBoxFallsFreelyInMixedBins) {
  for (const char* mixed : {"mixed_bins=0", "mixed_bins=2"}) {
    RunRequest r = request(
        GetParam(), "kelvin_helmholtz", 16, {"timestep=individual", mixed},
        {"effects=[\"hydro\",\"gravity.uniform\"]", "effect_parameters={\"gravity.uniform\":{\"g\":[0.3,-0.5]}}",
         "initial.rho2=1", "initial.U1=0", "initial.U2=0", "initial.vy_amplitude=0", "particles=lattice", "t_end=0.5"});
    r.keep_snapshots_in_memory = true;
    const RunResult res = run(r);
    ASSERT_EQ(res.status, "completed") << res.results["failure"].dump();
    const Snapshot& s = res.snapshots.back();
    double worst = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      worst = std::max({worst, std::abs(s.v[i][0] - 0.3 * 0.5), std::abs(s.v[i][1] + 0.5 * 0.5)});
    ::testing::Test::RecordProperty(std::string("free_fall_worst_") + mixed, std::to_string(worst));
    EXPECT_LE(worst, 1e-12) << mixed;
  }
}

TEST_P(MeshlessIndividualSteps, HydrostaticBoxStaysAtRest) {
  const RunResult r = run(request(GetParam(), "hydrostatic_box", 16, {"timestep=individual", "kernel=wendland_c4"}));
  ASSERT_EQ(r.status, "completed") << r.results["failure"].dump();
  const double m = summary(r, "velocity_max_over_cs");
  ::testing::Test::RecordProperty("hydrostatic_box_16_vmax_over_cs", std::to_string(m));
  EXPECT_LE(m, 1e-2);
  // gravity and the frozen layer through a checkpoint: bit-identical (the layer's flags come from the
  // set-up's list, the free fall's drift velocity from the checkpoint)
  RunRequest base =
      request(GetParam(), "rayleigh_taylor", 16, {"timestep=individual"}, {"t_end=0.2", "outputs=[0.1, 0.2]"});
  testing_support::expect_restarts_bit_identical(base, 20, std::string("meshless_bins_gravity_") + GetParam());
}

// Viscosity with individual steps: each pair's viscous flux goes with its hydro flux, once, over the
// smaller step, and each particle's step limit includes the diffusion limit at its own spacing. The
// shear wave (PROBLEMS.md `shear_wave`, the viscosity issue's bound: within 1% of exp(-nu k^2 t)) in
// three slabs of step limits 1, 1/2, 1/4 (mixed_bins=2; the diffusion limit binds in the first two):
// the rate kept, mass, momentum and energy to round-off. Measured at 64 (mfm): decay error -8.5e-4
// (global steps, same limits: -1.13e-3). Without the diffusion limit in the bins (the CFL limit
// alone, about 6x the explicit one) it is +5.5% (mfm) and +4.0% (mfv), and at 128 without mixed bins
// the energy error reaches 5.2: the test fails without it.
TEST_P(MeshlessIndividualSteps, ViscousShearWaveInMixedBinsDecaysAtTheViscousRate) {
  const RunResult r = run(request(GetParam(), "shear_wave", 64, {"timestep=individual", "mixed_bins=2"}));
  ASSERT_EQ(r.status, "completed") << r.results["failure"].dump();
  EXPECT_GE(testing_support::occupied_bins(r), 2);
  // the decay, and the diffusion's seconds (evaluated within the pairs' Riemann fluxes) reported apart
  testing_support::expect_viscous_decay(r);
  EXPECT_LE(summary(r, "mass_rel_err"), 1e-14);
  EXPECT_LE(summary(r, "energy_rel_err"), 1e-13);
  EXPECT_LE(summary(r, "momentum_err"), 1e-13);
}

// Viscosity and conduction on a sheared, stratified flow (kelvin_helmholtz_lecoanet with a density
// jump, as tests/effects' global-step check) in mixed bins: conserved to round-off; and a restart is
// bit-identical (the diffusion limit reads only the checkpointed state).
TEST_P(MeshlessIndividualSteps, ViscosityAndConductionConserveInMixedBins) {
  const std::vector<std::string> sets = {
      "effects=[\"hydro\",\"viscosity\",\"conduction\"]",
      "effect_parameters={\"viscosity\":{\"nu\":1e-3},\"conduction\":{\"chi\":1e-3}}", "initial.delta_rho=1",
      "t_end=0.5"};
  const RunResult r =
      run(request(GetParam(), "kelvin_helmholtz_lecoanet", 16, {"timestep=individual", "mixed_bins=2"}, sets));
  ASSERT_EQ(r.status, "completed") << r.results["failure"].dump();
  EXPECT_LE(summary(r, "mass_rel_err"), 1e-14);
  EXPECT_LE(summary(r, "energy_rel_err"), 1e-13);
  EXPECT_LE(summary(r, "momentum_err"), 1e-13);
  std::vector<std::string> short_sets = sets;
  short_sets.back() = "t_end=0.1";
  short_sets.push_back("outputs=[0.05, 0.1]");
  RunRequest base =
      request(GetParam(), "kelvin_helmholtz_lecoanet", 16, {"timestep=individual", "mixed_bins=2"}, short_sets);
  testing_support::expect_restarts_bit_identical(base, 30, std::string("meshless_bins_diffusion_") + GetParam());
}

// MFV's scalar with individual steps: each pair's tracer amount is its mass amount times the donor's
// concentration (the global step's upwind rule), added to both particles with the accumulators and
// applied when their steps close. In mixed bins (mixed_bins=2): a uniform tracer stays uniform to
// round-off; the KHI tracer's mass sum m c is conserved to round-off, c stays in [0, 1] and the mixed
// volume grows; a restart is bit-identical (the accumulated tracer is checkpointed).
TEST(MeshlessIndividualStepsScalar, MfvUniformTracerStaysUniformInMixedBins) {
  testing_support::expect_uniform_tracer_stays_uniform("mfv");
}

TEST(MeshlessIndividualStepsScalar, MfvTracerConservesAndMixesInMixedBins) {
  testing_support::expect_tracer_mixes("mfv");
  testing_support::expect_tracer_restarts_bit_identical("mfv");
}

INSTANTIATE_TEST_SUITE_P(Both, MeshlessIndividualSteps, ::testing::Values("mfm", "mfv"));

TEST(MeshlessIndividualStepsLimiter, WithoutItColdParticlesTakeTheBlastAtOnce) {
  const RunResult bins = sedov_2d("mfm", {"timestep=individual"});
  RunRequest r = request("mfm", "sedov_2d", 64, {"timestep=individual", "timestep_limiter=false"});
  const RunResult loose = run(r);
  // either the run fails (negative thermal energy) or its energy error is far larger
  if (loose.status == "completed") {
    EXPECT_GT(summary(loose, "energy_rel_err"), std::max(1e3 * summary(bins, "energy_rel_err"), 1e-3));
  }
  ::testing::Test::RecordProperty("status_no_limiter", loose.status);
}

// A driver that asks for a far stop (advance(1e30), as the global-step conservation tests do): the
// interval is capped at 2^40 of the smallest step (time_bins.hpp interval_end), so every call takes one
// tick; before, the interval's finest step (1e30 / 2^51) was above every Courant step, and the run
// stopped at its first step with dt below the timeline's (found with individual steps as the default).
TEST(MeshlessIndividualStepsFarStop, AdvanceToAFarStopTakesOneTickPerCall) {
  testing_support::expect_far_stop_runs("mfm", "gresho", 24);
  testing_support::expect_far_stop_runs("mfv", "gresho", 24);
}

}  // namespace
}  // namespace hb
