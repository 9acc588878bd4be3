// Every metric scores perfectly on the `exact` pseudo-solver, for every scene that has an exact
// solution; a known perturbation scores its known value.
#include <gtest/gtest.h>

#include <cmath>

#include "harness/metrics.hpp"
#include "harness/paths.hpp"
#include "harness/runner.hpp"
#include "problems/scene_loader.hpp"

using namespace hb;

namespace {

bool is_perfect_zero(const std::string& k) {
  if (k.ends_with("_raw") || k.ends_with("_spacings") || k.ends_with("_width")) return false;
  if (k == "mass_rel_err" || k == "momentum_err" || k == "energy_rel_err" || k == "angular_momentum_err") return false;
  return k.rfind("l1_", 0) == 0 || k.ends_with("_position_err") || k == "shock_radius_rel_err";
}
bool is_perfect_one(const std::string& k) { return k == "vphi_peak_retention" || k == "density_jump"; }

}  // namespace

class ExactScoresPerfectly : public ::testing::TestWithParam<std::string> {};

TEST_P(ExactScoresPerfectly, EveryMetric) {
  RunRequest req;
  req.scene = GetParam();
  req.solver = "exact";
  std::vector<std::string> sets;
  if (GetParam() == "sedov" || GetParam() == "sedov_cold") req.n = 24;
  if (GetParam() == "sedov_thesis") req.n = 48;  // 24 cells put r_s inside 1.5 bins: no flank to read
  if (GetParam() == "noh_3d") req.n = 24;
  const RunResult r = run(req);
  ASSERT_EQ(r.status, "completed") << r.results["error"];
  int checked = 0;
  for (auto& o : r.results["outputs"]) {
    for (auto& [k, v] : o["metrics"].items()) {
      SCOPED_TRACE(GetParam() + " t=" + o["time"].dump() + " " + k);
      if (is_perfect_zero(k)) {
        ASSERT_TRUE(v.is_number()) << v;
        EXPECT_EQ(v.get<double>(), 0.0);
        ++checked;
      } else if (is_perfect_one(k)) {
        ASSERT_TRUE(v.is_number()) << v;
        EXPECT_EQ(v.get<double>(), 1.0);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
}

INSTANTIATE_TEST_SUITE_P(AllScenesWithExactSolutions, ExactScoresPerfectly,
                         ::testing::Values("sod", "sod_toro1", "sod_arepo", "einfeldt_123", "toro3", "leblanc",
                                           "sound_wave", "sound_wave_2d", "sound_wave_3d", "sound_wave_boost",
                                           "yee_vortex", "gresho", "gresho_g53", "gresho_boost", "sedov", "sedov_2d",
                                           "sedov_thesis", "noh_2d", "noh_3d", "cold_flow", "square_slow"));

TEST(Metrics, KnownPerturbationScoresItsValue) {
  RunRequest req;
  req.scene = "sod";
  req.solver = "exact";
  req.keep_snapshots_in_memory = true;
  RunResult r = run(req);
  const Scene scene = load_scene({"sod", problems_dir(), "quick", 0, {}});
  Snapshot s = r.snapshots.back();
  const Snapshot initial = s;  // conservation is not under test here
  for (auto& rho : s.rho) rho *= 1.01;
  for (auto& m : s.mass) m *= 1.01;
  const auto exact = scene.initial->exact(scene);
  MetricContext c{scene, s, initial, exact.get(), s.time};
  const auto m = evaluate_metrics(c);
  EXPECT_NEAR(m["l1_rel_density"].get<double>(), 0.01, 1e-12);
  // Volume-weighted: 0.01 * mean density of the exact profile.
  double num = 0, den = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    num += s.volume[i] * exact->at(s.x[i], s.time).rho;
    den += s.volume[i];
  }
  EXPECT_NEAR(m["l1_density"].get<double>(), 0.01 * num / den, 1e-12);
  EXPECT_NEAR(m["mass_rel_err"].get<double>(), 0.01, 1e-12);
}

TEST(Metrics, ShiftedShockIsMeasured) {
  // Move the whole sampled profile right by 0.05: positions err by 0.05.
  RunRequest req;
  req.scene = "sod_toro1";
  req.solver = "exact";
  req.n = 1000;
  req.keep_snapshots_in_memory = true;
  RunResult r = run(req);
  const Scene scene = load_scene({"sod_toro1", problems_dir(), "quick", 1000, {}});
  Snapshot s = r.snapshots.back();
  const auto exact = scene.initial->exact(scene);
  for (std::size_t i = 0; i < s.size(); ++i) s.rho[i] = exact->at(s.x[i] - Vec3{0.05, 0, 0}, s.time).rho;
  MetricContext c{scene, s, s, exact.get(), s.time};
  const auto m = evaluate_metrics(c);
  EXPECT_NEAR(m["shock_position_err"].get<double>(), 0.05, 2e-3);
  EXPECT_NEAR(m["contact_position_err"].get<double>(), 0.05, 2e-3);
}

TEST(Metrics, GreshoBinnedCuspIsThePublishedFraction) {
  // PROBLEMS.md: binning the exact cusp alone (0.02-wide bins) gives 0.951 of its peak.
  RunRequest req;
  req.scene = "gresho";
  req.solver = "exact";
  req.n = 256;
  const RunResult r = run(req);
  EXPECT_NEAR(metric(r, "vphi_peak_retention_raw", 1.0), 0.951, 0.006);
}

TEST(Metrics, ModeAmplitudeOfTheSeed) {
  // McNally's M of v_y = A sin(4 pi x) (uniform in y) is A.
  RunRequest req;
  req.scene = "kelvin_helmholtz";
  req.solver = "cartesian";
  req.n = 64;
  req.max_steps = 1;
  req.keep_snapshots_in_memory = true;
  req.sets = {"outputs=[]", "t_end=1e-9"};
  const RunResult r = run(req);
  EXPECT_NEAR(metric(r, "mode_amplitude"), 0.01, 2e-4);
}
