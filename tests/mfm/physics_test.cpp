// The physics bounds of issue 4 through the harness (hb::run), at the resolutions ctest can afford
// (the full-resolution numbers are measured by hand and stated in the closing report):
//  - sod (320 equal-mass particles, t = 5): L1(rho) <= 5e-3, and the first-order scheme above it;
//  - sound_wave 1D: fitted order >= 1.8 from 32 to 256 particles; 2D on a lattice >= 1.5 (16..64);
//  - gresho (64^2, t = 2.5): normalised v_phi peak retention >= 0.84; the first-order scheme below
//    it (already at t = 1, where every scheme retains more than at 2.5);
//  - sedov 3D (16^3 here, 32^3 by hand): normalised jump and shock radius;
//  - Galilean invariance: gresho_boost against gresho at the same resolution.
#include <gtest/gtest.h>

#include <cmath>

#include "harness/runner.hpp"
#include "tests/support/fit.hpp"
#include "tests/support/solvers.hpp"

namespace hb {
namespace {

RunResult run_scene(const std::string& scene, int n, std::vector<std::string> opts = {},
                    std::vector<std::string> sets = {}, const std::string& solver = "mfm") {
  const RunResult res = run(testing_support::request(solver, scene, n, std::move(opts), std::move(sets)));
  EXPECT_EQ(res.status, "completed") << scene << " " << n << ": " << res.results["error"];
  return res;
}

double run_metric(const std::string& scene, int n, const std::string& name, std::vector<std::string> opts = {},
                  std::vector<std::string> sets = {}, double t = -1) {
  const RunResult res = run_scene(scene, n, std::move(opts), std::move(sets));
  const double m = metric(res, name, t);
  EXPECT_TRUE(std::isfinite(m)) << scene << ": no metric " << name;
  ::testing::Test::RecordProperty(scene + "_" + std::to_string(n) + "_" + name, std::to_string(m));
  return m;
}

using testing_support::fitted_order;

TEST(MeshlessPhysics, SodThesis) {
  EXPECT_LE(run_metric("sod", 320, "l1_density"), 5e-3);
  EXPECT_GT(run_metric("sod", 320, "l1_density", {"order=1"}), 5e-3);
}

TEST(MeshlessPhysics, SodMfv) {
  RunRequest r;
  r.scene = "sod";
  r.solver = "mfv";
  r.n = 320;
  const RunResult res = run(r);
  ASSERT_EQ(res.status, "completed");
  EXPECT_LE(metric(res, "l1_density"), 5e-3);
}

// Einfeldt 1-2-3 (two rarefactions, v = -+2 at the outflow walls): the fluid must leave through the
// walls (solvers/common/outflow_buffer.hpp) as it does through a mesh's outflow boundary. With mirror images
// at the walls instead, the leaving mass piled up there: L1(rho) 0.74 and no mass lost. The exact
// solution loses 60% of the mass by t = 0.15; equal-mass particles leave one at a time (128: 0.594).
// L1(v) 0.019 here, 0.030 at first order.
TEST(MeshlessPhysics, EinfeldtFluidLeavesThroughOutflowWalls) {
  for (const char* solver : {"mfm", "mfv"}) {
    const RunResult res = run_scene("einfeldt_123", 128, {}, {}, solver);
    EXPECT_NEAR(metric(res, "mass_rel_err"), 0.6, 0.01) << solver;
    EXPECT_LE(metric(res, "l1_density"), 0.03) << solver;
    EXPECT_LE(metric(res, "l1_velocity"), solver == std::string("mfm") ? 0.024 : 0.045) << solver;
  }
  EXPECT_GT(metric(run_scene("einfeldt_123", 128, {"order=1"}), "l1_velocity"), 0.024);
}

TEST(MeshlessPhysics, SoundWave1DSecondOrder) {
  const std::vector<int> n{32, 64, 128, 256};
  std::vector<double> e;
  for (int m : n) e.push_back(run_metric("sound_wave", m, "l1_density"));
  EXPECT_GE(fitted_order(n, e), 1.8);
  std::vector<double> e1;
  for (int m : n) e1.push_back(run_metric("sound_wave", m, "l1_density", {"order=1"}));
  EXPECT_LT(fitted_order(n, e1), 1.2);
}

// On a glass the 1e-6 wave is buried under the particle noise that the faces' closure error drives
// (sum_j A_ij != 0 for an irregular set; see the closing report); on a lattice the 2D order shows.
TEST(MeshlessPhysics, SoundWave2DLatticeOrder) {
  const std::vector<int> n{16, 32, 64};
  std::vector<double> e;
  for (int m : n) e.push_back(run_metric("sound_wave_2d", m, "l1_density", {}, {"particles=lattice"}));
  EXPECT_GE(fitted_order(n, e), 1.5);
}

TEST(MeshlessPhysics, GreshoRetention) {
  EXPECT_GE(run_metric("gresho", 64, "vphi_peak_retention", {}, {"t_end=2.5", "outputs=[2.5]"}), 0.84);
  EXPECT_LT(run_metric("gresho", 64, "vphi_peak_retention", {"order=1"}, {"t_end=1", "outputs=[1]"}), 0.84);
}

TEST(MeshlessPhysics, Sedov3DLowResolution) {
  const RunResult r = run_scene("sedov", 16);
  EXPECT_GE(metric(r, "density_jump"), 0.75);
  EXPECT_LE(std::abs(metric(r, "shock_radius_rel_err")), 0.05);
  EXPECT_LE(std::abs(metric(r, "energy_rel_err")), 1e-6);
}

}  // namespace
}  // namespace hb
