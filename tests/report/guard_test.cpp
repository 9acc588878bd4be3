// The regression guard can fail: a worsened copy of a result is caught metric by metric, in the
// direction each metric kind improves (lower errors, higher retention and jumps), beyond the
// tolerance stored in the baseline; a run that passed and now fails is a regression; runs and
// metrics that vanish are regressions too. Through the CLI: exit 0 / 1 / 2.
#include <gtest/gtest.h>

#include <filesystem>

#include "harness/atomic_file.hpp"
#include "harness/check.hpp"
#include "harness/sweep_results.hpp"
#include "test_util.hpp"

using namespace hb;
using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

// A merged sweep document with two runs, as harness/sweep.cpp writes it.
json sweep_doc() {
  json sod = {
      {"status", "completed"},
      {"summary", {{"l1_density", 0.01}, {"mass_rel_err", 1e-16}, {"shock_width", 3.0}, {"postshock_density", 15.0}}}};
  json gresho = {{"status", "completed"}, {"summary", {{"vphi_peak_retention", 0.9}, {"l1_vphi", 0.02}}}};
  return {{"schema", "hydrobench.sweep/1"},
          {"tier", "quick"},
          {"runs",
           {{{"scene", "sod"},
             {"label", "cartesian"},
             {"n", 32},
             {"seed", -1},
             {"roles", {"tier"}},
             {"dir", "sod/cartesian/n32"},
             {"status", "completed"},
             {"results", sod}},
            {{"scene", "gresho"},
             {"label", "cartesian"},
             {"n", 16},
             {"seed", -1},
             {"roles", {"tier"}},
             {"dir", "gresho/cartesian/n16"},
             {"status", "completed"},
             {"results", gresho}}}}};
}

std::string write(const fs::path& p, const json& j) {
  write_file_atomic(p.string(), j.dump(1));
  return p.string();
}

json& summary(json& doc, int run) { return doc["runs"][run]["results"]["summary"]; }

bool lists(const CheckResult& r, const std::string& metric) {
  for (auto& f : r.worse)
    if (f.metric == metric) return true;
  return false;
}

}  // namespace

TEST(Guard, GlobMatching) {
  EXPECT_TRUE(glob_match("l1_*", "l1_density"));
  EXPECT_TRUE(glob_match("*_raw", "density_jump_raw"));
  EXPECT_FALSE(glob_match("*_raw", "density_jump"));
  EXPECT_TRUE(glob_match("*_position_err", "shock_position_err"));
  EXPECT_FALSE(glob_match("*_position_err", "shock_position_err_raw"));
  EXPECT_TRUE(glob_match("*", "anything"));
  EXPECT_TRUE(glob_match("a*b*c", "aXXbYYc"));
  EXPECT_FALSE(glob_match("a*b*c", "aXXbYY"));
}

TEST(Guard, UnchangedPassesWorsenedFailsInTheMetricsDirection) {
  const fs::path dir = test::fresh_dir("guard");
  const std::string base_path = write(dir / "base_results.json", sweep_doc());
  const json baseline = make_baseline(base_path, nullptr);
  ASSERT_EQ(baseline["entries"].size(), 2u);
  ASSERT_TRUE(baseline.contains("tolerances"));

  EXPECT_TRUE(check_against_baseline(base_path, baseline).ok());

  // Within tolerance: L1 +4% (5% allowed), conservation at round-off, an unguarded peak far off.
  json small = sweep_doc();
  summary(small, 0)["l1_density"] = 0.0104;
  summary(small, 0)["mass_rel_err"] = 5e-16;
  summary(small, 0)["postshock_density"] = 10.0;
  summary(small, 1)["vphi_peak_retention"] = 0.895;
  EXPECT_TRUE(check_against_baseline(write(dir / "small.json", small), baseline).ok());

  // Beyond tolerance, each in its own direction.
  json worse = sweep_doc();
  summary(worse, 0)["l1_density"] = 0.0107;          // lower is better: +7%
  summary(worse, 1)["vphi_peak_retention"] = 0.885;  // higher is better: -0.015 > 0.01
  summary(worse, 0)["shock_width"] = 3.5;            // wider discontinuity
  const CheckResult w = check_against_baseline(write(dir / "worse.json", worse), baseline);
  EXPECT_FALSE(w.ok());
  EXPECT_TRUE(lists(w, "l1_density"));
  EXPECT_TRUE(lists(w, "vphi_peak_retention"));
  EXPECT_TRUE(lists(w, "shock_width"));
  EXPECT_EQ(w.worse.size(), 3u);

  // Improvements are not regressions (they are reported as such).
  json better = sweep_doc();
  summary(better, 0)["l1_density"] = 0.005;
  summary(better, 1)["vphi_peak_retention"] = 0.95;
  const CheckResult b = check_against_baseline(write(dir / "better.json", better), baseline);
  EXPECT_TRUE(b.ok());
  EXPECT_EQ(b.better.size(), 2u);

  // A stability regression, a vanished metric, a vanished run.
  json failed = sweep_doc();
  failed["runs"][0]["status"] = "failed";
  failed["runs"][0]["results"]["status"] = "failed";
  failed["runs"][0]["results"]["error"] = "numerical failure at step 3: pressure = -1";
  summary(failed, 1).erase("l1_vphi");
  const CheckResult f = check_against_baseline(write(dir / "failed.json", failed), baseline);
  ASSERT_EQ(f.worse.size(), 2u);
  EXPECT_NE(f.worse[0].what.find("passed before, now failed"), std::string::npos) << f.worse[0].what;
  EXPECT_TRUE(lists(f, "l1_vphi"));
  json gone = sweep_doc();
  gone["runs"].erase(1);
  EXPECT_FALSE(check_against_baseline(write(dir / "gone.json", gone), baseline).ok());

  // Tolerances live in the baseline file: loosening them there is how one accepts a change.
  json loose = baseline;
  for (auto& r : loose["tolerances"])
    if (r["match"] == "l1_*") r["relative"] = 0.10;
  json l1_only = sweep_doc();
  summary(l1_only, 0)["l1_density"] = 0.0107;
  EXPECT_TRUE(check_against_baseline(write(dir / "l1_only.json", l1_only), loose).ok());
  fs::remove_all(dir);
}

TEST(Guard, CommandLineExitStatus) {
  const fs::path dir = test::fresh_dir("guard_cli");
  const std::string results = write(dir / "results.json", sweep_doc());
  const std::string base = (dir / "baseline.json").string();
  std::string out;
  ASSERT_EQ(test::run_hydrobench({"baseline", "update", results, "--out", base}, &out), 0) << out;
  EXPECT_EQ(test::run_hydrobench({"check", results, "--baseline", base}, &out), 0) << out;
  EXPECT_NE(out.find("no regressions"), std::string::npos) << out;

  json worse = sweep_doc();
  summary(worse, 0)["l1_density"] = 0.02;
  const std::string worse_path = write(dir / "worse.json", worse);
  EXPECT_EQ(test::run_hydrobench({"check", worse_path, "--baseline", base}, &out), 1) << out;
  EXPECT_NE(out.find("WORSE"), std::string::npos) << out;
  EXPECT_NE(out.find("sod · cartesian · N=32: l1_density 0.01 -> 0.02"), std::string::npos) << out;

  // `baseline update` keeps the tolerances of the file it rewrites.
  json b = read_json_file_or_throw(base);
  b["tolerances"][0]["why"] = "edited by hand";
  write(base, b);
  ASSERT_EQ(test::run_hydrobench({"baseline", "update", results, "--out", base}, &out), 0) << out;
  EXPECT_NE(test::slurp(base).find("edited by hand"), std::string::npos);

  EXPECT_EQ(test::run_hydrobench({"check", results, "--baseline", (dir / "missing.json").string()}, &out), 2) << out;
  EXPECT_EQ(test::run_hydrobench({"check", results}, &out), 2) << out;
  fs::remove_all(dir);
}
