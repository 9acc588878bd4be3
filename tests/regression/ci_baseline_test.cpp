// The CI regression guard (label `regression`: this folder's tests): runs the quick CI subset of
// problems/suites/suites.json (suite "ci": sod_toro1 128, sod 320, gresho 32^2, sedov_2d 32^2,
// sound_wave 64, noh_2d 50^2, einfeldt_123 and toro3 128, cold_flow 32^2, with every solver
// configuration of the quick tier: cartesian, cartesian[order=1], exact, voronoi, sph, tsph, mfm, mfv;
// 72 runs, about a minute of CPU; a guard that covers one family does not guard the comparison)
// through the hydrobench binary and checks it against the committed reports/baselines/quick.json,
// so CI fails when accuracy regresses; then proves on those same real results that the guard
// catches a worsened copy.
// After an intended change of the numerics: `hydrobench sweep --suite ci --out DIR` and
// `hydrobench baseline update DIR/results.json --out reports/baselines/quick.json`, and commit it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness/atomic_file.hpp"
#include "harness/paths.hpp"
#include "harness/spawn.hpp"
#include "harness/sweep_results.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

int hydrobench(const std::vector<std::string>& args, std::string* out) {
  std::vector<std::string> argv = {std::string(HB_BINARY_DIR) + "/hydrobench"};
  argv.insert(argv.end(), args.begin(), args.end());
  return hb::run_capture(argv, out);
}

}  // namespace

TEST(RegressionGuard, QuickCiSubsetMatchesTheCommittedBaseline) {
  const fs::path dir = fs::temp_directory_path() / ("hb_ci_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string baseline = hb::source_dir() + "/reports/baselines/quick.json";
  ASSERT_TRUE(fs::exists(baseline)) << baseline;

  std::string out;
  ASSERT_EQ(
      hydrobench({"sweep", "--suite", "ci", "--tier", "quick", "--jobs", "1", "--out", (dir / "ci").string()}, &out), 0)
      << out;
  const std::string results = (dir / "ci" / "results.json").string();
  const int rc = hydrobench({"check", results, "--baseline", baseline}, &out);
  EXPECT_EQ(rc, 0) << "accuracy regressed against " << baseline << ":\n" << out;

  // The same real results, worsened: an L1 error up 20% and a stability pass turned into a failure.
  json doc = hb::read_json_file_or_throw(results);
  bool worsened = false, flipped = false;
  for (auto& run : doc["runs"]) {
    if (!run.contains("results")) continue;
    json& R = run["results"];
    if (!worsened && R["summary"].contains("l1_density") && R["summary"]["l1_density"].get<double>() > 0) {
      R["summary"]["l1_density"] = 1.2 * R["summary"]["l1_density"].get<double>();
      worsened = true;
    } else if (!flipped && run.value("status", "") == "completed") {
      run["status"] = R["status"] = "failed";
      flipped = true;
    }
  }
  ASSERT_TRUE(worsened && flipped);
  const std::string bad = (dir / "worsened.json").string();
  hb::write_file_atomic(bad, doc.dump());
  EXPECT_EQ(hydrobench({"check", bad, "--baseline", baseline}, &out), 1) << out;
  EXPECT_NE(out.find("l1_density"), std::string::npos) << out;
  EXPECT_NE(out.find("passed before, now failed"), std::string::npos) << out;
  fs::remove_all(dir);
}
