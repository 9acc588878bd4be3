// The sweep cost model (harness/cost_model.hpp, issue 25): predictions from measured runs.
//  - A configuration whose CPU time follows a power law in N is predicted exactly between and
//    beyond its measured N, and a run left out is predicted from the others, never from itself.
//  - A configuration never run on a scene is priced by its own updates per CPU s and the steps the
//    scene took with another configuration, scaled by the two configurations' step ratio elsewhere.
//  - The wall time of a sweep: largest first onto the first free job.
//  - `calibrate` writes a calibration that `sweep --dry-run --calibration` reads back.
// The model's accuracy on real runs is measured by every report ("Every run": held-out median error
// and total) rather than here, since CI-sized runs are below the 2 s where timing noise dominates.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "harness/cost_model.hpp"
#include "problems/vocabulary/errors.hpp"

using namespace hb;
namespace fs = std::filesystem;

namespace {

CostSample sample(const std::string& scene, const std::string& label, int n, int dim, double steps_per_n, double rate) {
  CostSample c;
  c.scene = scene;
  c.label = label;
  c.solver = label.substr(0, label.find('['));
  c.n = n;
  c.dim = dim;
  c.elements = std::pow(double(n), dim);
  c.steps = steps_per_n * n;
  c.cpu = c.steps * c.elements / rate;
  c.rss = 1000.0 * c.elements;
  return c;
}

}  // namespace

TEST(CostModel, PowerLawsArePredictedExactlyAndHeldOutRunsAreNotTheirOwnPrediction) {
  std::vector<CostSample> s;
  for (int n : {16, 32, 64}) s.push_back(sample("gresho", "mfm", n, 2, 10, 1e5));
  const CostModel m(s);
  for (int n : {16, 24, 48, 64, 128}) {
    const double exact = 10.0 * n * std::pow(double(n), 2) / 1e5;
    const CostPrediction p = m.predict("gresho", "mfm", 2, n, std::pow(double(n), 2));
    EXPECT_NEAR(p.cpu, exact, 1e-9 * exact) << n;
    EXPECT_EQ(p.how, "scene");
    EXPECT_NEAR(p.rss, 1000.0 * n * n, 1e-6 * n * n);
  }
  // held out: the 64 run predicted from 16 and 32 (still the power law), not copied
  std::vector<CostSample> s2 = s;
  s2.back().cpu *= 3;  // the measured 64 run is 3x off the law: a held-out prediction ignores it
  const CostModel m2(s2);
  const CostPrediction held = m2.predict("gresho", "mfm", 2, 64, 4096, 64);
  EXPECT_NEAR(held.cpu, 10.0 * 64 * 4096 / 1e5, 1e-6);
  EXPECT_NEAR(m2.predict("gresho", "mfm", 2, 64, 4096).cpu, s2.back().cpu, 1e-9);
}

// Timing noise in one run (here the 48 run 10% slow) does not tilt an extrapolation: the steps, which
// follow N without noise, carry the scaling, the nearest run its rate per update.
TEST(CostModel, TimingNoiseDoesNotTiltAnExtrapolation) {
  std::vector<CostSample> s;
  for (int n : {16, 32, 48, 64}) s.push_back(sample("gresho", "sph", n, 2, 90, 7e5));
  s[2].cpu *= 1.1;
  const CostModel m(s);
  const double exact = 90.0 * 256 * std::pow(256.0, 2) / 7e5;
  EXPECT_NEAR(m.predict("gresho", "sph", 2, 256, std::pow(256.0, 2)).cpu, exact, 1e-9 * exact);
}

TEST(CostModel, AConfigurationNewToASceneIsPricedByItsRateAndTheStepRatio) {
  std::vector<CostSample> s;
  // sph takes 3x mfm's steps and runs at half its rate, on gresho; on sod only mfm ran
  for (int n : {16, 32}) {
    s.push_back(sample("gresho", "mfm", n, 2, 10, 1e5));
    s.push_back(sample("gresho", "sph", n, 2, 30, 5e4));
  }
  s.push_back(sample("sod", "mfm", 32, 2, 7, 1e5));
  const CostModel m(s);
  const CostPrediction p = m.predict("sod", "sph", 2, 64, 4096);
  EXPECT_EQ(p.how, "rate");
  const double exact = (3 * 7.0 * 64) * 4096 / 5e4;
  EXPECT_NEAR(p.cpu, exact, 1e-9 * exact);
  EXPECT_EQ(m.predict("sod", "voronoi", 2, 64, 4096).how, "none");
  EXPECT_TRUE(std::isnan(m.predict("sod", "voronoi", 2, 64, 4096).cpu));
}

TEST(CostModel, WallTimeHandsOutTheLargestRunsFirst) {
  EXPECT_DOUBLE_EQ(predicted_wall({5, 3, 3, 1}, 2, 1), 6.0);  // {5, 1} and {3, 3}
  EXPECT_DOUBLE_EQ(predicted_wall({5, 3, 3, 1}, 1, 1), 12.0);
  EXPECT_DOUBLE_EQ(predicted_wall({8}, 1, 2), 8.0 / (2 * 0.8));
}

TEST(CostModel, CalibrationRoundTripsAndBadFilesNameTheKey) {
  std::vector<CostSample> s = {sample("gresho", "mfm", 16, 2, 10, 1e5), sample("sedov", "sph", 12, 3, 4, 2e4)};
  const CostModel m(s);
  const CostModel r = CostModel::from_json(m.to_json(), "calibration.json");
  ASSERT_EQ(r.samples().size(), 2u);
  EXPECT_EQ(r.samples()[1].label, "sph");
  EXPECT_DOUBLE_EQ(r.samples()[1].cpu, s[1].cpu);
  nlohmann::json bad = m.to_json();
  bad["runs"][1]["cpu"] = -1;
  try {
    CostModel::from_json(bad, "calibration.json");
    FAIL() << "accepted a negative CPU time";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "runs.1");
  }
}

TEST(CostModel, DryRunPrintsPredictionsFromTheCalibrationGiven) {
  const fs::path dir = fs::temp_directory_path() / ("hb_cost_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<CostSample> s;
  for (int n : {32, 64, 128, 320}) s.push_back(sample("sod", "cartesian", n, 1, 2, 1e6));
  const fs::path cal = dir / "cal.json";
  std::ofstream(cal) << CostModel(s).to_json().dump();
  const std::string cmd = std::string(HB_BINARY_DIR) +
                          "/hydrobench sweep --tier quick --scenes sod --solvers cartesian "
                          "--jobs 2 --dry-run --calibration " +
                          cal.string() + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  EXPECT_EQ(pclose(p), 0) << out;
  EXPECT_NE(out.find("sod/cartesian/n320  cost"), std::string::npos) << out;
  EXPECT_NE(out.find("predicted 0.20 CPU s"), std::string::npos) << out;  // 2 * 320 steps x 320 cells / 1e6
  EXPECT_NE(out.find("on 2 job(s) x 1 thread(s)"), std::string::npos) << out;
  fs::remove_all(dir);
}
