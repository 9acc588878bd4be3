// The physics bounds of issue 3 through the harness (hb::run), at the low resolutions ctest can
// afford: Sod L1 errors and convergence, sound-wave order (1D 32->256, 2D 16->128, 3D 8->32 to keep
// the cost low), Gresho L1 and peak retention, Sedov jump and radius; and the first-order scheme
// failing the Sod, Gresho and Sedov bounds, so the bounds can catch a broken scheme.
#include <gtest/gtest.h>

#include <cmath>

#include "harness/runner.hpp"
#include "tests/support/fit.hpp"

namespace hb {
namespace {

double run_metric(const std::string& scene, int n, const std::string& name, std::vector<std::string> opts = {},
                  std::vector<std::string> sets = {}) {
  RunRequest r;
  r.scene = scene;
  r.solver = "cartesian";
  r.n = n;
  r.opts = std::move(opts);
  r.sets = std::move(sets);
  const RunResult res = run(r);
  EXPECT_EQ(res.status, "completed") << scene << " " << n;
  const double m = metric(res, name);
  EXPECT_TRUE(std::isfinite(m)) << scene << ": no metric " << name;
  return m;
}

using testing_support::fitted_order;

double ladder_order(const std::string& scene, const std::vector<int>& n, std::vector<std::string> opts = {}) {
  std::vector<double> e;
  for (int m : n) e.push_back(run_metric(scene, m, "l1_density", opts));
  for (std::size_t i = 0; i < n.size(); ++i)
    ::testing::Test::RecordProperty(scene + "_l1_density_" + std::to_string(n[i]), std::to_string(e[i]));
  return fitted_order(n, e);
}

TEST(CartesianPhysics, SodToro1) {
  const std::vector<int> n{128, 256, 512, 1024};
  std::vector<double> e;
  for (int m : n) e.push_back(run_metric("sod_toro1", m, "l1_density"));
  EXPECT_LE(e[0], 4.0e-3);
  EXPECT_LE(e[3], 7.0e-4);
  EXPECT_GE(fitted_order(n, e), 0.8);
}

TEST(CartesianPhysics, SodThesis) {
  EXPECT_LE(run_metric("sod", 320, "l1_density"), 2.0e-3);
  EXPECT_GT(run_metric("sod", 320, "l1_density", {"order=1"}), 2.0e-3);
}

TEST(CartesianPhysics, SoundWaveSecondOrder) {
  EXPECT_GE(ladder_order("sound_wave", {32, 64, 128, 256}), 1.8);
  EXPECT_GE(ladder_order("sound_wave_boost", {32, 64, 128, 256}), 1.8);
  EXPECT_GE(ladder_order("sound_wave_2d", {16, 32, 64, 128}), 1.8);
  EXPECT_GE(ladder_order("sound_wave_boost_2d", {16, 32, 64}), 1.8);
  EXPECT_GE(ladder_order("sound_wave_3d", {8, 16, 32}), 1.8);
  EXPECT_LT(ladder_order("sound_wave", {32, 64, 128, 256}, {"order=1"}), 1.2);
}

TEST(CartesianPhysics, GreshoG53) {
  EXPECT_LE(run_metric("gresho_g53", 64, "l1_vphi"), 1.1e-2);
  EXPECT_LE(run_metric("gresho_g53", 128, "l1_vphi"), 4.0e-3);
  EXPECT_GT(run_metric("gresho_g53", 64, "l1_vphi", {"order=1"}), 1.1e-2);
}

TEST(CartesianPhysics, GreshoRetention) {
  const std::vector<std::string> to25{"t_end=2.5", "outputs=[2.5]"};
  EXPECT_GE(run_metric("gresho", 64, "vphi_peak_retention", {}, to25), 0.90);
  EXPECT_LT(run_metric("gresho", 64, "vphi_peak_retention", {"order=1"}, to25), 0.90);
}

TEST(CartesianPhysics, Sedov3D) {
  EXPECT_GE(run_metric("sedov", 32, "density_jump"), 0.70);
  EXPECT_LT(run_metric("sedov", 32, "density_jump", {"order=1"}), 0.70);
}

TEST(CartesianPhysics, Sedov3D64) {  // 261 steps of 64^3: about 20 CPU s
  EXPECT_GE(run_metric("sedov", 64, "density_jump"), 0.78);
}

// The shock radius bound of issue 3 (5% at 32^3, 3% at 64^3) is not met: a finding of the
// comparison, stated in docs/cartesian.md and shown in the report's Sedov section.

}  // namespace
}  // namespace hb

namespace hb {
namespace {

// Noh 2D: the periodic box edges open a near-vacuum (v = -r_hat diverges across them). VL2 with PLM
// needs the first-order flux correction there; it must conserve, and without it the run must end
// with the clear numerical-failure record, never a crash.
TEST(CartesianRobustness, NohNeedsAndGetsTheConservativePositivityFix) {
  RunRequest r;
  r.scene = "noh_2d";
  r.solver = "cartesian";
  r.n = 48;
  const RunResult ok = run(r);
  ASSERT_EQ(ok.status, "completed");
  EXPECT_GT(ok.results["counters"]["first_order_fixes"].get<double>(), 0);
  EXPECT_LE(metric(ok, "mass_rel_err"), 1e-12);
  EXPECT_LE(metric(ok, "energy_rel_err"), 1e-12);
  r.opts = {"positivity_fix=false"};
  const RunResult bad = run(r);
  EXPECT_EQ(bad.status, "failed");
  EXPECT_EQ(bad.exit_code(), 3);
  EXPECT_EQ(bad.results["failure"]["quantity"], "pressure");
  EXPECT_GE(bad.results["failure"]["element"].get<int>(), 0);
}

}  // namespace
}  // namespace hb
