// The physics bounds of issue 5 through the harness (hb::run), at the resolutions ctest can afford;
// the full-resolution numbers are measured by hand and stated in the closing report. One thread (the
// results do not depend on it; CPU time does on a loaded machine).
//  - sod (320 equal-mass particles, t = 5), both formulations: L1(rho) <= 1e-2, contact and shock
//    within 2 local mean spacings of the exact positions; without viscosity the shock runs ahead
//    (the position bound rejects it).
//  - sound_wave 1D (32..256): fitted order; on the 1D lattice SPH has no E0 error and shows 2.
//  - gresho (64^2, t = 2.5): raw v_phi peak retention >= 0.40 (the thesis) with the cubic kernel and
//    the thesis' 32 neighbours; normalised >= 0.6 with the quintic kernel. Both at cfl = 0.2 (the
//    retention hardly depends on it: 32^2 cubic 0.640 at 0.2, 0.623 at 0.1 at t = 1).
//  - sedov 3D at 16^3 (32^3 by hand): normalised jump >= 0.65, shock radius within 5%.
//  - the KHI box at rest on the settled glass (option settle) stays at rest; the KHI mode grows as
//    the converged reference to t = 0.75 at 64^2 with the Wendland C4 kernel (docs/sph.md "KHI").
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>

#include <fstream>
#include <sstream>
#include <string>

#include "harness/paths.hpp"
#include "harness/runner.hpp"
#include "tests/support/fit.hpp"

namespace hb {
namespace {

RunResult run_scene(const std::string& scene, int n, std::vector<std::string> opts = {},
                    std::vector<std::string> sets = {}) {
  RunRequest r;
  r.scene = scene;
  r.solver = "sph";
  r.n = n;
  r.opts = std::move(opts);
  r.sets = std::move(sets);
  omp_set_num_threads(1);
  const RunResult res = run(r);
  omp_set_num_threads(omp_get_num_procs());
  EXPECT_EQ(res.status, "completed") << scene << " " << n << ": " << res.results["error"];
  return res;
}

double record(const RunResult& res, const std::string& tag, const std::string& name, double t = -1) {
  const double m = metric(res, name, t);
  EXPECT_TRUE(std::isfinite(m)) << tag << ": no metric " << name;
  ::testing::Test::RecordProperty(tag + "_" + name, std::to_string(m));
  return m;
}

using testing_support::fitted_order;

class SphSod : public ::testing::TestWithParam<std::string> {};

TEST_P(SphSod, ThesisShockTube) {
  const std::string f = "formulation=" + GetParam();
  const RunResult r = run_scene("sod", 320, {f});
  EXPECT_LE(record(r, "sod_" + GetParam(), "l1_density"), 1e-2);
  EXPECT_LE(record(r, "sod_" + GetParam(), "contact_position_err_spacings"), 2);
  EXPECT_LE(record(r, "sod_" + GetParam(), "shock_position_err_spacings"), 2);
  const RunResult inviscid = run_scene("sod", 320, {f, "alpha_max=0"});
  EXPECT_GT(record(inviscid, "sod_inviscid_" + GetParam(), "shock_position_err_spacings"), 2);
}

INSTANTIATE_TEST_SUITE_P(Formulations, SphSod, ::testing::Values("psph", "tsph"));

// Einfeldt 1-2-3: the fluid leaves through the outflow walls into buffers of the walls' state
// (solvers/common/outflow_buffer.hpp). With mirror images at the walls the leaving mass piled up there:
// L1(rho) 0.74 and no mass lost. Here 0.015 (psph) / 0.016 (tsph); the exact solution loses 60%
// of the mass, 128 equal-mass particles 0.594.
TEST_P(SphSod, EinfeldtFluidLeavesThroughOutflowWalls) {
  const RunResult r = run_scene("einfeldt_123", 128, {"formulation=" + GetParam()});
  EXPECT_NEAR(record(r, "einfeldt_" + GetParam(), "mass_rel_err"), 0.6, 0.01);
  EXPECT_LE(record(r, "einfeldt_" + GetParam(), "l1_density"), 0.03);
}

TEST(SphPhysics, SoundWave1DOrder) {
  const std::vector<int> n{32, 64, 128, 256};
  std::vector<double> e;
  for (int m : n) e.push_back(record(run_scene("sound_wave", m), "sound_wave_" + std::to_string(m), "l1_density"));
  const double order = fitted_order(n, e);
  ::testing::Test::RecordProperty("sound_wave_1d_order", std::to_string(order));
  EXPECT_GE(order, 1.8);
}

TEST(SphPhysics, GreshoCubicThesisRetention) {
  const RunResult r =
      run_scene("gresho", 64, {"kernel=cubic", "neighbours=32", "cfl=0.2"}, {"t_end=2.5", "outputs=[2.5]"});
  EXPECT_GE(record(r, "gresho_cubic", "vphi_peak_retention_raw"), 0.40);
  record(r, "gresho_cubic", "l1_vphi");
}

TEST(SphPhysics, GreshoQuinticRetention) {
  const RunResult r = run_scene("gresho", 64, {"kernel=quintic", "cfl=0.2"}, {"t_end=2.5", "outputs=[2.5]"});
  EXPECT_GE(record(r, "gresho_quintic", "vphi_peak_retention"), 0.6);
  record(r, "gresho_quintic", "l1_vphi");
}

TEST(SphPhysics, Sedov3DLowResolution) {
  for (const char* f : {"psph", "tsph"}) {
    const RunResult r = run_scene("sedov", 16, {std::string("formulation=") + f});
    EXPECT_GE(record(r, std::string("sedov16_") + f, "density_jump"), 0.65) << f;
    EXPECT_LE(std::abs(record(r, std::string("sedov16_") + f, "shock_radius_rel_err")), 0.05) << f;
  }
}

// The McNally KHI box with U = 0 and no seed is a fluid at rest in uniform pressure: on the settled
// glass it must stay at rest. Bound: max |v| / c_s <= 0.025 at t = 0.05, i.e. the fastest of the 1024
// particles within 5 seed amplitudes (0.01 / c_s = 0.005 in the light gas), so that the rms noise (a
// few times below the maximum) stays under the seed the KHI test grows from. Measured 0.0144 (psph),
// 0.0182 (tsph); the unsettled glass (settle=0) gives 0.134, which must fail the bound.
TEST(SphPhysics, SettledGlassStaysAtRest) {
  const std::vector<std::string> rest{"initial.U1=0", "initial.U2=0",   "initial.vy_amplitude=0",
                                      "t_end=0.05",   "outputs=[0.05]", "metrics=[\"velocity_max_over_cs\"]"};
  for (const char* f : {"psph", "tsph"}) {
    const RunResult r = run_scene("kelvin_helmholtz", 32, {std::string("formulation=") + f}, rest);
    EXPECT_LE(record(r, std::string("khi_rest_") + f, "velocity_max_over_cs"), 0.025) << f;
  }
  const RunResult raw = run_scene("kelvin_helmholtz", 32, {"settle=0"}, rest);
  EXPECT_GT(record(raw, "khi_rest_unsettled", "velocity_max_over_cs"), 0.025);
}

// M(t) of the converged reference curve (reference/data/kelvin_helmholtz_mode_amplitude.csv).
double khi_reference(double t) {
  std::ifstream in(reference_data_dir() + "/kelvin_helmholtz_mode_amplitude.csv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || !std::isdigit(static_cast<unsigned char>(line[0]))) continue;
    std::istringstream ls(line);
    double tt = 0, m = 0;
    char comma = 0;
    if (ls >> tt >> comma >> m && std::abs(tt - t) < 1e-9) return m;
  }
  return std::nan("");
}

// Kelvin-Helmholtz growth (McNally et al. 2012 eqs. 6-9) at 64^2 to t = 0.75, where the mode has grown
// 2.7 times from its minimum (0.0082 at t = 0.2 -> 0.0229) and a mesh at 64^2 is within 17% (cartesian
// -17%). Bound: within 25% of the converged reference (issue 5's tolerance at t = 1.5). The Wendland C4
// kernel (60 neighbours) measures -13%; the default cubic spline with 20 neighbours -64%: its E0 error
// in the shear layer pumps velocity noise of 5% of the shear velocity within t = 0.05 (docs/sph.md),
// and that is what the bound rejects; so does a constant viscosity alpha = 2 (-35%).
TEST(SphPhysics, KelvinHelmholtzEarlyGrowthWendland) {
  const double ref = khi_reference(0.75);
  ASSERT_TRUE(std::isfinite(ref));
  const std::vector<std::string> sets{"t_end=0.75", "outputs=[0.75]"};
  const RunResult w = run_scene("kelvin_helmholtz", 64, {"kernel=wendland_c4"}, sets);
  EXPECT_LE(std::abs(record(w, "khi64_wendland_c4", "mode_amplitude", 0.75) / ref - 1), 0.25);
  const RunResult c = run_scene("kelvin_helmholtz", 64, {}, sets);
  EXPECT_LT(record(c, "khi64_cubic", "mode_amplitude", 0.75) / ref - 1, -0.25);
  const RunResult av = run_scene("kelvin_helmholtz", 64, {"kernel=wendland_c4", "av_switch=none", "alpha_max=2"}, sets);
  EXPECT_LT(record(av, "khi64_wendland_c4_alpha2", "mode_amplitude", 0.75) / ref - 1, -0.25);
}

}  // namespace
}  // namespace hb
