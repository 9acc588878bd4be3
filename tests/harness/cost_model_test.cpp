// The sweep cost model (harness/cost_model.hpp, issue 25): predictions from measured runs.
//  - A configuration whose CPU time follows a power law in N is predicted exactly between and
//    beyond its measured N, and a run left out is predicted from the others, never from itself.
//  - A configuration never run on a scene is priced by its own updates per CPU s and the steps the
//    scene took with another configuration, scaled by the two configurations' step ratio elsewhere.
//  - The wall time of a sweep: largest first onto the first free job.
//  - `calibrate` writes a calibration that `sweep --dry-run --calibration` reads back.
//  - A sweep's machine speed against the calibration's comes from its other finished runs (median),
//    and `sweep --dry-run --out DIR` shows a part-swept DIR's finished runs measured and held out.
// The model's accuracy on real runs is measured by every report ("Every run": held-out median error
// and total) rather than here, since CI-sized runs are below the 2 s where timing noise dominates.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "harness/cost_model.hpp"
#include "harness/sweep.hpp"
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

// The sweep's ETA prices a run by the model where the calibration has it, and by elements x N on the
// scale of its solver's predicted runs where not: a 3D Voronoi run costs what it measured, not what its
// element count says.
TEST(CostModel, TheSweepsEtaPricesRunsByTheModelAndTheRestOnItsScale) {
  std::vector<CostSample> s;
  for (int n : {16, 32}) s.push_back(sample("gresho", "mfm", n, 2, 10, 1e5));
  const CostModel m(s);
  SweepPlan plan;
  auto run = [&](const std::string& scene, const std::string& label, int n) {
    PlannedRun r;
    r.scene = scene;
    r.config.label = label;
    r.config.solver = label;
    r.n = n;
    r.dim = 2;
    r.elements = double(n) * n;
    r.cost = r.elements * n;
    plan.runs.push_back(r);
  };
  run("gresho", "mfm", 24);
  run("sod_2d", "mfm", 24);  // no calibration for the scene
  run("sod_2d", "sph", 24);  // none for the solver either
  const std::vector<double> price = run_prices(plan, m);
  ASSERT_EQ(price.size(), 3u);
  const double p = m.predict("gresho", "mfm", 2, 24, 576).cpu;
  EXPECT_DOUBLE_EQ(price[0], p);
  EXPECT_DOUBLE_EQ(price[1], p);  // the same elements x N, at mfm's ratio
  EXPECT_DOUBLE_EQ(price[2], p);  // at the plan's ratio
  // no calibration: elements x N, as before the model
  const std::vector<double> crude = run_prices(plan, CostModel());
  for (std::size_t i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(crude[i], plan.runs[i].cost);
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

// A sweep on a machine 1.5x slower than the calibration's: the speed factor from its finished runs
// is 1.5, a run's own held-out factor does not use that run (nor its seeds), and with fewer than three
// runs of 2 CPU s or more the calibration is taken as it is.
TEST(CostModel, TheSpeedOfASweepsMachineComesFromItsOtherFinishedRuns) {
  std::vector<CostSample> cal;
  for (int n : {16, 32, 64})
    for (const char* label : {"mfm", "sph", "voronoi"}) cal.push_back(sample("gresho", label, n, 2, 10, 1e5));
  const CostModel m(cal);
  std::vector<CostSample> finished;
  for (const char* label : {"mfm", "sph", "voronoi"}) {
    CostSample c = sample("gresho", label, 256, 2, 10, 1e5 / 1.5);
    finished.push_back(c);
  }
  EXPECT_NEAR(speed_factor(m, finished), 1.5, 1e-9);
  // the sph run 4x slower still: its own factor leaves it out, the others' median moves
  finished[1].cpu *= 4;
  EXPECT_NEAR(speed_factor(m, finished, &finished[1]), 1.0, 1e-12);  // two others left: too few
  finished.push_back(sample("gresho", "mfm", 128, 2, 10, 1e5 / 1.5));
  EXPECT_NEAR(speed_factor(m, finished, &finished[1]), 1.5, 1e-9);
  EXPECT_NEAR(speed_factor(m, finished), 1.5, 1e-9);  // the median, not the mean: one outlier
  // runs under 2 CPU s carry start-up noise, not the machine's speed
  std::vector<CostSample> tiny;
  for (int k = 0; k < 5; ++k) tiny.push_back(sample("gresho", "mfm", 16, 2, 10, 1e5 / 3));
  ASSERT_LT(tiny[0].cpu, 2);
  EXPECT_EQ(speed_factor(m, tiny), 1.0);
}

// `sweep --dry-run --out DIR` on a sweep that ran in part: its finished runs are shown measured with
// their held-out prediction, the summary says how many, and a run's results.json that is not a
// finished run is priced, not read.
TEST(CostModel, DryRunOnAPartSweepShowsItsFinishedRunsMeasured) {
  const fs::path dir = fs::temp_directory_path() / ("hb_cost_part_" + std::to_string(::getpid()));
  fs::create_directories(dir / "sweep");
  std::vector<CostSample> s;
  for (int n : {32, 64, 128}) s.push_back(sample("sod", "cartesian", n, 1, 2, 1e5));
  const fs::path cal = dir / "cal.json";
  std::ofstream(cal) << CostModel(s).to_json().dump();
  auto write_run = [&](const std::string& run, const std::string& status, double cpu) {
    fs::create_directories(dir / "sweep" / run);
    std::ofstream(dir / "sweep" / run / "results.json")
        << nlohmann::json{{"status", status}, {"dimension", 1}, {"elements", 320}, {"steps", 640}, {"cpu_seconds", cpu}}
               .dump();
  };
  write_run("sod/cartesian/n320", "completed", 4.5);
  write_run("sod/cartesian/n640", "interrupted", 1.0);
  const std::string cmd = std::string(HB_BINARY_DIR) +
                          "/hydrobench sweep --tier quick --scenes sod --solvers cartesian --ladder 320,640 "
                          "--dry-run --calibration " +
                          cal.string() + " --out " + (dir / "sweep").string() + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  EXPECT_EQ(pclose(p), 0) << out;
  // 2 x 320 steps x 320 cells / 1e5 = 2.05 predicted; one finished run: too few for a speed factor
  EXPECT_NE(out.find("sod/cartesian/n320  cost 102400  measured 4.50 CPU s; held out: calibration 2.05 x speed 1"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("sod/cartesian/n640  cost 409600  predicted"), std::string::npos) << out;
  EXPECT_NE(out.find("1 runs finished in"), std::string::npos) << out;
  EXPECT_NE(out.find("held out, over the 1 finished runs of 2 CPU s or more"), std::string::npos) << out;
  fs::remove_all(dir);
}
