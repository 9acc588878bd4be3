// SPH with individual time steps and the effects (solvers/sph/sph_bins.hpp, sph_exchange.hpp): gravity
// and the frozen wall layer, viscosity and conduction, as the global step has them (tests/effects).
// Measured 2026-12-25 (psph / tsph):
//  - A uniform lattice falls freely with v = g t to round-off in one bin, and in mixed bins with
//    GADGET-2's reactions (the drift between kicks follows the free fall; with a chord drift 5.7e-6).
//    With the exchanged reactions in mixed bins the centre of mass falls exactly; the particles carry
//    the exchange's second-order integration error (below).
//  - hydrostatic_box 32x64 stays at rest within the particle bound 1e-2 to t = 2 (max |v|/c_s 4.9e-3 /
//    4.8e-3; the global test's max over t = 1..5 is 4.9e-3 / 4.8e-3), Wendland C4 and constant viscosity
//    as there, and exactly the frozen layer is held.
//  - The shear wave decays at the viscous rate within 1% in mixed bins (the diffusion pairs integrated
//    on each pair's step, and each particle's bin within C dx^2 / D).
//  - Viscosity and conduction in mixed bins (kelvin_helmholtz_lecoanet 16, t = 0.5): mass and momentum
//    to round-off; energy 3.9e-5 / 1.1e-5, no worse than the hydro-only run in the same bins (6.3e-5 /
//    1.1e-5; the exchange's energy error in mixed bins, global steps 9.1e-6 / 7.9e-7); without the
//    partners' share of the diffusion heat tsph fails (9.0e-5). A restart through gravity, the layer and
//    the diffusion is bit-identical.
#include <gtest/gtest.h>

#include <cmath>

#include "harness/runner.hpp"
#include "tests/support/individual_checks.hpp"
#include "tests/support/snapshot_checks.hpp"
#include "tests/support/solvers.hpp"

namespace hb {
namespace {

using testing_support::request;

class SphIndividualEffects : public ::testing::TestWithParam<const char*> {
 protected:
  std::string formulation() const { return std::string("formulation=") + GetParam(); }
};

// The free-falling lattice's velocities: their mean against g t, and the largest deviation of one.
struct Fall {
  double mean_err = 0, worst = 0, dP = 0;
};

Fall free_fall(std::vector<std::string> opts) {
  RunRequest r = request(
      "sph", "kelvin_helmholtz", 16, std::move(opts),
      {"effects=[\"hydro\",\"gravity.uniform\"]", "effect_parameters={\"gravity.uniform\":{\"g\":[0.3,-0.5]}}",
       "initial.rho2=1", "initial.U1=0", "initial.U2=0", "initial.vy_amplitude=0", "particles=lattice", "t_end=0.5"});
  r.keep_snapshots_in_memory = true;
  const RunResult res = run(r);
  EXPECT_EQ(res.status, "completed") << res.results["failure"].dump();
  Fall f;
  if (res.snapshots.empty()) return f;
  const Snapshot &s0 = res.snapshots.front(), &s = res.snapshots.back();
  long double mean[2] = {0, 0};
  const double exact[2] = {0.3 * 0.5, -0.5 * 0.5};
  for (std::size_t i = 0; i < s.size(); ++i)
    for (int a = 0; a < 2; ++a) {
      mean[a] += s.v[i][a];
      f.worst = std::max(f.worst, std::abs(s.v[i][a] - exact[a]));
      f.dP = std::max(f.dP, std::abs(s.P[i] - s0.P[i]));
    }
  for (int a = 0; a < 2; ++a) f.mean_err = std::max(f.mean_err, std::abs(double(mean[a] / s.size()) - exact[a]));
  return f;
}

// In one bin, and in mixed bins with GADGET-2's reactions, every particle falls with v = g t to round-off
// and the lattice's SPH sums do not change: the drift between a particle's kicks follows its parabola.
// With the exchanged reactions in mixed bins the centre of mass falls exactly, but the lattice does not
// stay one: a pair's impulses reach its longer-stepped particle in the shorter one's pieces, so its
// velocity between its own kicks is off by up to one pair's impulse over the short step. That is the
// exchange's time-integration error, at rest as in the fall (measured: the lattice at rest in mixed bins
// 1.0e-4, falling 2.4e-4, at cfl = 0.1; 2.5e-5 at rest with cfl = 0.05), so it converges at second order.
TEST_P(SphIndividualEffects, UniformLatticeFallsFreelyInMixedBins) {
  for (const char* opt : {"mixed_bins=0", "reactions=gadget2"}) {
    const std::string mixed = std::string(opt) == "mixed_bins=0" ? opt : "mixed_bins=2";
    const Fall f = free_fall({formulation(), "timestep=individual", mixed, opt});
    ::testing::Test::RecordProperty(std::string("free_fall_worst_") + opt, std::to_string(f.worst));
    EXPECT_LE(f.worst, 1e-12) << opt;
    EXPECT_LE(f.dP, 1e-12) << opt;
  }
  const Fall a = free_fall({formulation(), "timestep=individual", "mixed_bins=2"});
  const Fall b = free_fall({formulation(), "timestep=individual", "mixed_bins=2", "cfl=0.05"});
  ::testing::Test::RecordProperty("free_fall_exchanged_worst", std::to_string(a.worst));
  ::testing::Test::RecordProperty("free_fall_exchanged_worst_half_cfl", std::to_string(b.worst));
  EXPECT_LE(a.mean_err, 1e-14);
  EXPECT_LE(b.mean_err, 1e-14);
  EXPECT_GT(a.worst, 1e-12);  // the bins are mixed: the test sees the exchange
  EXPECT_LE(b.worst, a.worst / 3);
}

TEST_P(SphIndividualEffects, HydrostaticBoxStaysAtRest) {
  RunRequest q = request("sph", "hydrostatic_box", 32,
                         {formulation(), "timestep=individual", "kernel=wendland_c4", "av_switch=none"},
                         {"t_end=2", "outputs=[1, 2]"});
  q.keep_snapshots_in_memory = true;
  const RunResult r = run(q);
  ASSERT_EQ(r.status, "completed") << r.results["failure"].dump();
  double m = 0;
  for (double t : {1, 2}) m = std::max(m, metric(r, "velocity_max_over_cs", t));
  ::testing::Test::RecordProperty("hydrostatic_box_32_vmax_over_cs", std::to_string(m));
  EXPECT_LE(m, 1e-2);
  EXPECT_LT(metric(r, "mass_rel_err"), 1e-14);
  testing_support::expect_frozen_layer_held(r);
}

// At 128 particles per wavelength with Wendland C4, as the global test (tests/effects; at 64 the SPH
// shear wave fails with any steps, global -9.5), with nu 8 times the scene's and t_end 1/8 (the same
// e-folding), so that C dx^2 / nu, not the CFL step, sets the bins: measured +0.13% (psph, two slabs of
// bins); without the diffusion limit in the bins the error is +157% and the energy error 20. tsph
// shares the pairs' code (the conservation test below runs both).
TEST(SphIndividualViscosity, ShearWaveInMixedBinsDecaysAtTheViscousRate) {
  const RunResult r = run(request(
      "sph", "shear_wave", 128, {"timestep=individual", "mixed_bins=1", "kernel=wendland_c4"},
      {"effect_parameters={\"viscosity\":{\"nu\":0.2026423672846756}}", "t_end=0.125", "outputs=[0.0625, 0.125]"}));
  ASSERT_EQ(r.status, "completed") << r.results["failure"].dump();
  EXPECT_GE(testing_support::occupied_bins(r), 2);
  // the decay, and the diffusion pairs' seconds (evaluated within the hydro pairs) reported apart
  testing_support::expect_viscous_decay(r);
  EXPECT_LE(metric(r, "momentum_err"), 1e-13);
  EXPECT_LE(metric(r, "energy_rel_err"), 1e-9);
}

TEST_P(SphIndividualEffects, ViscosityAndConductionConserveInMixedBins) {
  std::vector<std::string> sets = {"initial.delta_rho=1", "t_end=0.5"};
  std::vector<std::string> fx = sets, hydro = sets;
  fx.push_back("effect_parameters={\"viscosity\":{\"nu\":1e-3},\"conduction\":{\"chi\":1e-3}}");
  hydro.push_back("effects=[\"hydro\"]");
  hydro.push_back("effect_parameters={}");
  const std::vector<std::string> opts = {formulation(), "timestep=individual", "mixed_bins=2"};
  const RunResult r = run(request("sph", "kelvin_helmholtz_lecoanet", 16, opts, fx));
  const RunResult h = run(request("sph", "kelvin_helmholtz_lecoanet", 16, opts, hydro));
  ASSERT_EQ(r.status, "completed") << r.results["failure"].dump();
  ASSERT_EQ(h.status, "completed") << h.results["failure"].dump();
  EXPECT_LE(metric(r, "mass_rel_err"), 1e-14);
  EXPECT_LE(metric(r, "momentum_err"), 1e-13);
  ::testing::Test::RecordProperty("energy_rel_err", std::to_string(metric(r, "energy_rel_err")));
  ::testing::Test::RecordProperty("energy_rel_err_hydro", std::to_string(metric(h, "energy_rel_err")));
  EXPECT_LT(metric(r, "energy_rel_err"), 2 * metric(h, "energy_rel_err") + 1e-6);
  ASSERT_EQ(r.results["effects"].size(), 4u);  // hydro, scalar, viscosity, conduction
}

TEST_P(SphIndividualEffects, RestartThroughTheEffectsIsBitIdentical) {
  std::vector<std::string> sets = {"initial.delta_rho=1",
                                   "effect_parameters={\"viscosity\":{\"nu\":1e-3},\"conduction\":{\"chi\":1e-3}}",
                                   "t_end=0.1", "outputs=[0.05, 0.1]"};
  const RunRequest diffusion =
      request("sph", "kelvin_helmholtz_lecoanet", 16, {formulation(), "timestep=individual", "mixed_bins=2"}, sets);
  testing_support::expect_restarts_bit_identical(diffusion, 30, std::string("sph_bins_diffusion_") + GetParam());
  // gravity and the frozen layer (its list comes from the set-up, its state from the checkpoint)
  const RunRequest gravity = request("sph", "rayleigh_taylor", 16, {formulation(), "timestep=individual"},
                                     {"t_end=0.2", "outputs=[0.1, 0.2]"});
  testing_support::expect_restarts_bit_identical(gravity, 20, std::string("sph_bins_gravity_") + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Formulations, SphIndividualEffects, ::testing::Values("psph", "tsph"));

// A driver that asks for a far stop (advance(1e30), as the global-step conservation tests do): the
// interval is capped at 2^40 of the smallest step (time_bins.hpp interval_end), so every call takes one
// tick; before, the interval's finest step (1e30 / 2^51) was above every Courant step, and the run
// stopped at its first step with dt below the timeline's (found with individual steps as the default).
TEST(SphIndividualStepsFarStop, AdvanceToAFarStopTakesOneTickPerCall) {
  testing_support::expect_far_stop_runs("sph", "gresho", 24);
}

}  // namespace
}  // namespace hb
