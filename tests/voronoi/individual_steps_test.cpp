// The moving mesh with individual time steps (timestep=individual; solvers/voronoi/moving_mesh_bins.hpp,
// the timeline of solvers/common/time_bins.hpp): what the bins must keep and what they must save.
//  - Sedov 2D at 64^2 to t_end: each half of every face's flux enters both cells with opposite signs,
//    so mass, momentum and energy are conserved to round-off whatever the bins; the density jump within
//    0.02 and the shock radius within half a mean spacing of the global-step run's (measured 0.9805 /
//    0.2660 against 0.9983 / 0.2661), with 11.5x fewer cell updates.
//  - Sedov 3D at 16^3 with shaping_sound_speed=coldest (with the default, own, the run fails at t = 0.040
//    with a negative density at the shock, docs/voronoi.md): at least 2.5x fewer cell updates than
//    global steps (measured 7.0x), the jump and radius as above (0.9192 / 0.3804 against 0.9106 / 0.3805).
//  - A smooth flow forced into mixed bins (sound_wave_2d 32^2, mixed_bins=3): L1 at most 1.2x the
//    global-step run's (measured 0.98x).
//  - tick_mesh=local (each tick triangulates the active cells' neighbourhoods only) gives the whole
//    mesh's faces bit for bit, in 2D and 3D: the same run.
//  - Results do not depend on the thread count; a restart is bit-identical to an uninterrupted run
//    (2D, and 3D with the local mesh), also from a checkpoint at an output.
//  - The effects (scalar, gravity, viscosity and conduction): at the tests below.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "harness/runner.hpp"
#include "tests/support/individual_checks.hpp"
#include "tests/support/snapshot_checks.hpp"
#include "tests/support/solvers.hpp"
#include "tests/support/threads_check.hpp"

namespace hb {
namespace {

using testing_support::request;

double summary(const RunResult& r, const char* key) { return r.results["summary"][key].get<double>(); }
double updates(const RunResult& r) { return double(r.results["element_updates"].get<std::int64_t>()); }

RunResult completed(RunRequest r) {
  r.keep_snapshots_in_memory = true;
  RunResult res = run(r);
  EXPECT_EQ(res.status, "completed") << res.results.dump();
  return res;
}

TEST(VoronoiIndividualSteps, SedovConservesExactlyAndMatchesGlobalSteps) {
  const RunResult global = completed(request("voronoi", "sedov_2d", 64, {"timestep=global"}));
  const RunResult bins = completed(request("voronoi", "sedov_2d", 64, {"timestep=individual"}));
  ASSERT_FALSE(bins.snapshots.empty());
  const Snapshot& b = bins.snapshots.back();
  long double P[3] = {0, 0, 0}, scale = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    for (int d = 0; d < 3; ++d) P[d] += (long double)b.mass[i] * b.v[i][d];  // the blast starts at rest
    scale += (long double)b.mass[i] * std::sqrt(b.v[i][0] * b.v[i][0] + b.v[i][1] * b.v[i][1]);
  }
  for (int d = 0; d < 3; ++d) EXPECT_LE(std::abs(double(P[d])), 1e-12 * double(scale)) << "axis " << d;
  EXPECT_LE(summary(bins, "mass_rel_err"), 1e-14);
  EXPECT_LE(summary(bins, "energy_rel_err"), std::max(summary(global, "energy_rel_err"), 1e-14));
  EXPECT_NEAR(summary(bins, "density_jump"), summary(global, "density_jump"), 0.02);
  EXPECT_NEAR(summary(bins, "shock_radius"), summary(global, "shock_radius"), 0.5 / 64);
  EXPECT_GT(bins.results["counters"]["woken"].get<std::int64_t>(), 0);
  EXPECT_GT(bins.results["outputs"].back()["ideal_speedup"].get<double>(), 2.0);
  EXPECT_GE(updates(global) / updates(bins), 2.5);
  for (const char* k : {"energy_rel_err", "density_jump", "shock_radius"}) {
    ::testing::Test::RecordProperty(std::string(k) + "_global", std::to_string(summary(global, k)));
    ::testing::Test::RecordProperty(std::string(k) + "_individual", std::to_string(summary(bins, k)));
  }
  ::testing::Test::RecordProperty("active_update_ratio", std::to_string(updates(global) / updates(bins)));
}

TEST(VoronoiIndividualSteps, Sedov3DAt16CubedTakesFewerUpdates) {
  const std::vector<std::string> opts{"shaping_sound_speed=coldest"};
  auto with = [&](const char* ts) {
    std::vector<std::string> o = opts;
    o.push_back(std::string("timestep=") + ts);
    return completed(request("voronoi", "sedov", 16, o));
  };
  const RunResult global = with("global"), bins = with("individual");
  const double ratio = updates(global) / updates(bins);
  EXPECT_GE(ratio, 2.5);
  EXPECT_LE(summary(bins, "mass_rel_err"), 1e-14);
  EXPECT_LE(summary(bins, "energy_rel_err"), 1e-14);
  EXPECT_NEAR(summary(bins, "density_jump"), summary(global, "density_jump"), 0.02);
  EXPECT_NEAR(summary(bins, "shock_radius"), summary(global, "shock_radius"), 0.5 / 16);
  ::testing::Test::RecordProperty("active_update_ratio", std::to_string(ratio));
}

// tick_mesh=local (tess3d_local.hpp) builds each tick's mesh from the active cells' neighbourhoods
// only: the faces it gives are the whole mesh's, bit for bit, so the run is too.
TEST(VoronoiIndividualSteps, LocalTickMeshIsTheWholeMeshBitForBit) {
  auto with = [&](const char* mesh) {
    return completed(request("voronoi", "sedov", 16,
                             {"timestep=individual", "shaping_sound_speed=coldest", std::string("tick_mesh=") + mesh}));
  };
  const RunResult local = with("local"), full = with("full");
  ASSERT_FALSE(local.snapshots.empty());
  ASSERT_EQ(local.snapshots.size(), full.snapshots.size());
  for (std::size_t k = 0; k < local.snapshots.size(); ++k)
    testing_support::expect_identical(full.snapshots[k], local.snapshots[k]);
  // what it saves is measured in make bench, not here
  ::testing::Test::RecordProperty("faces_local", local.results["counters"]["faces"].dump());
  ::testing::Test::RecordProperty("faces_full", full.results["counters"]["faces"].dump());
}

// In 2D too (tess2d.cpp: circumcentres from their vertex of least id, each cell's fan from the same
// triangle, faces in key order, in the whole build as in the local one).
TEST(VoronoiIndividualSteps, LocalTickMesh2DIsTheWholeMeshBitForBit) {
  auto with = [&](const char* mesh) {
    return completed(request("voronoi", "sedov_2d", 64, {"timestep=individual", std::string("tick_mesh=") + mesh}));
  };
  const RunResult local = with("local"), full = with("full");
  EXPECT_GT(local.results["counters"]["local_mesh_builds"].get<std::int64_t>(), 100);
  ASSERT_FALSE(local.snapshots.empty());
  ASSERT_EQ(local.snapshots.size(), full.snapshots.size());
  for (std::size_t k = 0; k < local.snapshots.size(); ++k)
    testing_support::expect_identical(full.snapshots[k], local.snapshots[k]);
  EXPECT_EQ(local.results["steps"], full.results["steps"]);
}

TEST(VoronoiIndividualSteps, Sedov3DRestartWithLocalMeshIsBitIdentical) {
  RunRequest base =
      request("voronoi", "sedov", 12, {"timestep=individual", "shaping_sound_speed=coldest"}, {"outputs=[0.02, 0.05]"});
  testing_support::expect_restart_bit_identical(base, 8, "voronoi_bins_3d");
}

// Noh 2D at 48^2: the periodic seams open gaps into vacuum between separating streams, and cold cells
// hold P ~ 1e-4 of their kinetic energy. Both failed with individual steps (t = 0.5, P < 0 next to a
// seam) until the mesh's Courant condition counted generators moving apart as well as closing in and a
// step closing with P <= 0 took its start's entropy (moving_mesh_bins.hpp). Now the run completes, as
// the global one does, with its L1 and central density near the global run's (measured 0.127 / 2.904
// against 0.131 / 2.914).
TEST(VoronoiIndividualSteps, NohWithSeamsCompletes) {
  const RunResult global = completed(request("voronoi", "noh_2d", 48, {"timestep=global"}));
  const RunResult bins = completed(request("voronoi", "noh_2d", 48, {"timestep=individual"}));
  EXPECT_LE(summary(bins, "l1_rel_density"), 1.05 * summary(global, "l1_rel_density"));
  EXPECT_NEAR(summary(bins, "central_density"), summary(global, "central_density"),
              0.05 * summary(global, "central_density"));
  ::testing::Test::RecordProperty("adiabatic_closes", bins.results["counters"]["adiabatic_closes"].dump());
}

// A smooth flow forced into mixed bins (mixed_bins=3: the step limit divided by 1, 2, 4, 8 in four slabs
// along x; global steps take the smallest): sound_wave_2d 32^2, L1(rho) at most 1.2x the global-step
// run's with the same limits (measured 0.98x).
TEST(VoronoiIndividualSteps, SoundWaveInMixedBinsKeepsItsAccuracy) {
  auto l1 = [&](const std::string& ts) {
    const RunResult r = completed(request("voronoi", "sound_wave_2d", 32, {"timestep=" + ts, "mixed_bins=3"}));
    if (ts == "individual") {
      EXPECT_GE(testing_support::occupied_bins(r), 3);
    }
    return summary(r, "l1_density");
  };
  const double global = l1("global"), bins = l1("individual");
  EXPECT_LE(bins, 1.2 * global);
  ::testing::Test::RecordProperty("l1_ratio", std::to_string(bins / global));
}

// sedov_2d at 48^2 to its first interval's end on one and on two threads: the same bits.
TEST(VoronoiIndividualSteps, ThreadCountDoesNotChangeTheResult) {
  testing_support::expect_thread_independent("voronoi", testing_support::load("sedov_2d", 48), {"timestep=individual"},
                                             [](Solver& s) {
                                               while (s.time() < 0.01) s.advance(0.01);
                                             });
}

// sedov 3D at 16^3 to t_end: with two threads the local builds split the active cells into two slabs,
// each triangulated alone (tess3d_local.hpp); the same bits as one.
TEST(VoronoiIndividualSteps, ThreadCountDoesNotChangeThe3DResult) {
  const Scene sc = testing_support::load("sedov", 16);
  testing_support::expect_thread_independent("voronoi", sc, {"timestep=individual", "shaping_sound_speed=coldest"},
                                             [&](Solver& s) {
                                               while (s.time() < sc.t_end) s.advance(sc.t_end);
                                             });
}

TEST(VoronoiIndividualSteps, InterruptedAndRestartedIsBitIdentical) {
  RunRequest base = request("voronoi", "sedov_2d", 24, {"timestep=individual"}, {"t_end=0.05", "outputs=[0.02, 0.05]"});
  testing_support::expect_restarts_bit_identical(base, 15, "voronoi_bins");
}

// Viscosity and conduction with individual steps: each face's Navier-Stokes flux (moving_mesh_effects.hpp
// diffusive_flux) in the same two halves as its hydro flux, from the same states, the centroids of the
// tick and the gradients of the steps' starts, into both cells' accumulators; each cell's bin within
// C dx^2 / D at its own diameter. Unsplit, where the global step splits the operators after the step.
// Measured 2026-12-25: shear_wave 128 (scene's nu, t = 1): +8.5e-6 in two slabs of bins, -2.2e-5 in
// one, -1.3e-4 with global steps; with nu x8 to t = 1/8 (the diffusion limit sets the bins) +8.8e-6,
// and -41 (energy error 109) without the diffusion limit in the bins.
TEST(VoronoiIndividualStepsDiffusion, ShearWaveInMixedBinsDecaysAtTheViscousRate) {
  const RunResult r = run(request(
      "voronoi", "shear_wave", 128, {"timestep=individual", "mixed_bins=1"},
      {"effect_parameters={\"viscosity\":{\"nu\":0.2026423672846756}}", "t_end=0.125", "outputs=[0.0625, 0.125]"}));
  ASSERT_EQ(r.status, "completed") << r.results["failure"].dump();
  EXPECT_GE(testing_support::occupied_bins(r), 2);
  testing_support::expect_viscous_decay(r);
  EXPECT_LT(metric(r, "energy_rel_err"), 1e-13);
}

// Mass, momentum and energy conserved to round-off with both effects in mixed bins (as the global
// step, tests/effects); a restart is bit-identical, also at an output.
TEST(VoronoiIndividualStepsDiffusion, ViscosityAndConductionConserveInMixedBins) {
  const std::vector<std::string> sets = {
      "effect_parameters={\"viscosity\":{\"nu\":1e-3},\"conduction\":{\"chi\":1e-3}}", "initial.delta_rho=1",
      "t_end=0.5"};
  const RunResult r =
      run(request("voronoi", "kelvin_helmholtz_lecoanet", 16, {"timestep=individual", "mixed_bins=2"}, sets));
  ASSERT_EQ(r.status, "completed") << r.results["failure"].dump();
  EXPECT_LT(metric(r, "mass_rel_err"), 1e-13);
  EXPECT_LT(metric(r, "energy_rel_err"), 1e-13);
  EXPECT_LT(metric(r, "momentum_err"), 1e-13);
  ASSERT_EQ(r.results["effects"].size(), 4u);  // hydro, scalar, viscosity, conduction
  std::vector<std::string> short_sets = sets;
  short_sets.back() = "t_end=0.1";
  short_sets.push_back("outputs=[0.05, 0.1]");
  RunRequest base =
      request("voronoi", "kelvin_helmholtz_lecoanet", 16, {"timestep=individual", "mixed_bins=2"}, short_sets);
  testing_support::expect_restarts_bit_identical(base, 30, "voronoi_bins_diffusion");
}

// Uniform gravity with individual steps: each cell's source over its own step, weighed as the global
// step's two passes (the start's m and p, the end's m and predicted v), at its close; the hydrostatic
// images of the wall cells from the scales of the starts of their steps (checkpointed).
//  - A uniform periodic box falls with v = g t to round-off in one bin; in mixed bins its centre of mass
//    does, its cells to second order in the step (below).
//  - hydrostatic_box 32x64 to t = 5: max |v|/c_s 2.27e-5 against 2.27e-5 with global steps (measured
//    2026-12-25; PROBLEMS.md's mesh bound 1e-3), at 1.66x the global run's CPU (5120 ticks in two bins
//    against 2675 global steps: a power-of-two step is up to half the Courant step).
//  - A restart through gravity (rayleigh_taylor) is bit-identical, also at an output.
struct Fall {
  double mean_err = 0, worst = 0;
  int occupied = 0;
};

Fall free_fall(std::vector<std::string> opts) {
  RunRequest r =
      request("voronoi", "kelvin_helmholtz", 16, std::move(opts),
              {"effects=[\"hydro\",\"gravity.uniform\"]", "effect_parameters={\"gravity.uniform\":{\"g\":[0.3,-0.5]}}",
               "initial.rho2=1", "initial.U1=0", "initial.U2=0", "initial.vy_amplitude=0", "t_end=0.5"});
  r.keep_snapshots_in_memory = true;
  const RunResult res = run(r);
  EXPECT_EQ(res.status, "completed") << res.results["failure"].dump();
  Fall f;
  if (res.snapshots.empty()) return f;
  f.occupied = testing_support::occupied_bins(res);
  const Snapshot& s = res.snapshots.back();
  long double p[2] = {0, 0}, M = 0;
  const double exact[2] = {0.3 * 0.5, -0.5 * 0.5};
  for (std::size_t i = 0; i < s.size(); ++i) {
    M += s.mass[i];
    for (int a = 0; a < 2; ++a) {
      p[a] += (long double)s.mass[i] * s.v[i][a];
      f.worst = std::max(f.worst, std::abs(s.v[i][a] - exact[a]));
    }
  }
  for (int a = 0; a < 2; ++a) f.mean_err = std::max(f.mean_err, std::abs(double(p[a] / M) - exact[a]));
  return f;
}

// In one bin the box falls as with global steps (v = g t to the moving mesh's round-off, 2.0e-10; the
// global test's bound 1e-9). In mixed bins a generator drifts along its step's chord, so between a long
// step's ends its cell is off the parabola its short-stepped neighbours follow by up to g dt^2 / 8, and
// the faces' relative motion exchanges some mass: the centre of mass still falls with g t (7.8e-13,
// the Heun weights of the exchanged masses), each cell's velocity is off by 3.3e-6 at cfl 0.3 and
// 8.2e-7 at cfl 0.15 (measured 2026-12-25): a time-integration error of second order.
TEST(VoronoiIndividualStepsGravity, UniformBoxFallsFreelyInMixedBins) {
  const Fall one = free_fall({"timestep=individual"});
  EXPECT_EQ(one.occupied, 1);
  EXPECT_LE(one.worst, 1e-9);
  const Fall a = free_fall({"timestep=individual", "mixed_bins=2"});
  const Fall b = free_fall({"timestep=individual", "mixed_bins=2", "cfl=0.15"});
  ::testing::Test::RecordProperty("free_fall_mixed_worst", std::to_string(a.worst));
  ::testing::Test::RecordProperty("free_fall_mixed_worst_half_cfl", std::to_string(b.worst));
  EXPECT_GE(a.occupied, 3);
  EXPECT_LE(a.mean_err, 1e-11);
  EXPECT_LE(b.mean_err, 1e-11);
  EXPECT_GT(a.worst, 1e-9);  // the test sees the mixed bins
  EXPECT_LE(b.worst, a.worst / 3);
}

TEST(VoronoiIndividualStepsGravity, HydrostaticBoxStaysAtRest) {
  const RunResult r = run(request("voronoi", "hydrostatic_box", 32, {"timestep=individual"}));
  ASSERT_EQ(r.status, "completed") << r.results["failure"].dump();
  double m = 0;
  for (double t : {1, 2, 3, 4, 5}) m = std::max(m, metric(r, "velocity_max_over_cs", t));
  ::testing::Test::RecordProperty("hydrostatic_box_32_vmax_over_cs", std::to_string(m));
  EXPECT_LE(m, 1e-3);
  EXPECT_LT(metric(r, "mass_rel_err"), 1e-14);
  EXPECT_GE(testing_support::occupied_bins(r), 2);  // the bins are mixed: the wall cells' images cross bins
  RunRequest base =
      request("voronoi", "rayleigh_taylor", 16, {"timestep=individual"}, {"t_end=0.2", "outputs=[0.1, 0.2]"});
  testing_support::expect_restarts_bit_identical(base, 20, "voronoi_bins_gravity");
}

// The scalar with individual steps: each face's tracer mass is its integrated mass times the donor's
// concentration (the global step's upwind rule, moving_mesh_bins.hpp tracer_flux), into both cells'
// accumulators. In mixed bins (mixed_bins=2): a uniform tracer stays uniform to round-off; the KHI
// tracer's mass sum m c is conserved to round-off, c stays in [0, 1] and the mixed volume grows
// (measured at 32, t = 2.1: 0.2526 in mixed bins, 0.2522 with the plain bins, 0.2527 with global
// steps); a restart is bit-identical (the accumulated tracer is checkpointed).
TEST(VoronoiIndividualStepsScalar, UniformTracerStaysUniformInMixedBins) {
  testing_support::expect_uniform_tracer_stays_uniform("voronoi");
}

TEST(VoronoiIndividualStepsScalar, TracerConservesAndMixesInMixedBins) {
  testing_support::expect_tracer_mixes("voronoi");
  testing_support::expect_tracer_restarts_bit_identical("voronoi");
}

// A driver that asks for a far stop (advance(1e30), as the global-step conservation tests do): the
// interval is capped at 2^40 of the smallest step (time_bins.hpp interval_end), so every call takes one
// tick; before, the interval's finest step (1e30 / 2^51) was above every Courant step, and the run
// stopped at its first step with dt below the timeline's (found with individual steps as the default).
TEST(VoronoiIndividualStepsFarStop, AdvanceToAFarStopTakesOneTickPerCall) {
  testing_support::expect_far_stop_runs("voronoi", "gresho", 24);
}

}  // namespace
}  // namespace hb
