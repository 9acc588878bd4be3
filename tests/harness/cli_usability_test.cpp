// What a user of Athena++ or SWIFT expects from the command line (issue 24, items 3-5): each
// command's own --help, usage on stderr after an error, a near-miss flag named, a bad --set value
// blamed on the command line, --threads on run and sweep recorded in results.json, and plain log
// lines when stderr is not a terminal (a batch job's log).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/command.hpp"

namespace fs = std::filesystem;

namespace {

using Out = hydrobench_test::CommandOutput;

// redirect: appended to the command (e.g. "2>&1", "2>/dev/null"); stderr is never a terminal here.
Out hb(const std::string& args, const std::string& redirect = "2>&1") {
  return hydrobench_test::hydrobench_command(args, redirect);
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("hb_cliu_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(CliUsability, EachCommandHasItsOwnHelp) {
  const Out run = hb("run --help");
  EXPECT_EQ(run.code, 0);
  EXPECT_NE(run.text.find("hydrobench run SCENE"), std::string::npos) << run.text;
  EXPECT_NE(run.text.find("--threads T"), std::string::npos) << run.text;
  EXPECT_NE(run.text.find("--log-every K"), std::string::npos) << run.text;
  EXPECT_EQ(run.text.find("hydrobench sweep"), std::string::npos) << run.text;  // only its own
  const Out sweep = hb("sweep --help");
  EXPECT_EQ(sweep.code, 0);
  EXPECT_NE(sweep.text.find("hydrobench sweep --tier"), std::string::npos) << sweep.text;
  EXPECT_NE(sweep.text.find("--jobs J"), std::string::npos) << sweep.text;
  EXPECT_EQ(sweep.text.find("hydrobench run SCENE"), std::string::npos) << sweep.text;
  for (const char* c : {"list", "reference", "report", "check", "baseline"}) {
    const Out h = hb(std::string(c) + " --help");
    EXPECT_EQ(h.code, 0) << c;
    EXPECT_NE(h.text.find(std::string("hydrobench ") + c), std::string::npos) << c << ": " << h.text;
  }
}

TEST(CliUsability, UsageAfterAnErrorGoesToStderr) {
  const Out none_out = hb("", "2>/dev/null");
  EXPECT_EQ(none_out.code, 2);
  EXPECT_TRUE(none_out.text.empty()) << none_out.text;  // nothing on stdout
  const Out none_err = hb("", "2>&1 >/dev/null");
  EXPECT_NE(none_err.text.find("usage:"), std::string::npos) << none_err.text;
  const Out bad_out = hb("run sod --solver exact --bogus", "2>/dev/null");
  EXPECT_EQ(bad_out.code, 2);
  EXPECT_TRUE(bad_out.text.empty()) << bad_out.text;
  const Out bad_err = hb("run sod --solver exact --bogus", "2>&1 >/dev/null");
  EXPECT_NE(bad_err.text.find("--bogus: unknown flag"), std::string::npos) << bad_err.text;
  EXPECT_NE(bad_err.text.find("hydrobench run SCENE"), std::string::npos) << bad_err.text;
}

TEST(CliUsability, NearMissFlagsAreNamed) {
  const Out n = hb("run sod --solver exact -n 32 --dry-run");
  EXPECT_EQ(n.code, 2);
  EXPECT_NE(n.text.find("did you mean --n?"), std::string::npos) << n.text;
  const Out typo = hb("run sod --solvr exact --dry-run");
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.text.find("did you mean --solver?"), std::string::npos) << typo.text;
  const Out far = hb("run sod --solver exact --zzzzzzzz --dry-run");
  EXPECT_EQ(far.code, 2);
  EXPECT_EQ(far.text.find("did you mean"), std::string::npos) << far.text;
  const Out sweep = hb("sweep --tier quick --job 2 --dry-run");
  EXPECT_EQ(sweep.code, 2);
  EXPECT_NE(sweep.text.find("did you mean --jobs?"), std::string::npos) << sweep.text;
}

TEST(CliUsability, BadSetValueIsTheCommandLinesError) {
  const Out g = hb("run sod --solver exact --set gamma=0.5 --dry-run");
  EXPECT_EQ(g.code, 2);
  EXPECT_NE(g.text.find("command line: --set gamma=0.5:"), std::string::npos) << g.text;
  EXPECT_NE(g.text.find("sod.json"), std::string::npos) << g.text;  // where the key lives, after
  const Out deep = hb("run sod --solver exact --set initial.left.rho=-1 --dry-run");
  EXPECT_EQ(deep.code, 2);
  EXPECT_NE(deep.text.find("command line: --set initial.left.rho=-1:"), std::string::npos) << deep.text;
  // An error in a key no --set touched stays the file's.
  const Out other = hb("run sod --solver exact --set initial.left.rho=2 --n 0 --dry-run");
  EXPECT_EQ(other.code, 2);
  EXPECT_EQ(other.text.find("--set initial.left.rho=2:"), std::string::npos) << other.text;
}

TEST(CliUsability, ThreadsAreTakenAndRecorded) {
  const fs::path d = fresh_dir("threads");
  const Out r = hb("run sod --solver exact --n 32 --threads 2 --no-snapshots --out " + d.string());
  ASSERT_EQ(r.code, 0) << r.text;
  EXPECT_NE(r.text.find("2 thread(s)"), std::string::npos) << r.text;
  EXPECT_EQ(read_json(d / "results.json")["threads"], 2);
  const Out one = hb("run sod --solver exact --n 32 --threads 1 --no-snapshots --replace --out " + d.string());
  ASSERT_EQ(one.code, 0) << one.text;
  EXPECT_EQ(read_json(d / "results.json")["threads"], 1);
  EXPECT_EQ(hb("run sod --solver exact --threads 0 --dry-run").code, 2);

  const fs::path s = fresh_dir("sweep_threads");
  const Out sw =
      hb("sweep --tier quick --scenes sod --solvers exact --n 16 --ladder 16 --threads 2 --quiet --out " + s.string());
  ASSERT_EQ(sw.code, 0) << sw.text;
  EXPECT_EQ(read_json(s / "sod" / "exact" / "n16" / "results.json")["threads"], 2);
  fs::remove_all(d);
  fs::remove_all(s);
}

TEST(CliUsability, BatchLogLinesWhenStderrIsNotATerminal) {
  const fs::path d = fresh_dir("log");
  // stdout to /dev/null: what is read is stderr, a pipe, as a batch job's log file would be.
  const Out r =
      hb("run sod --solver exact --n 32 --set t_end=0.05 --set outputs=[0.05] --log-every 1 "
         "--no-snapshots --out " +
             d.string(),
         "2>&1 >/dev/null");
  ASSERT_EQ(r.code, 0) << r.text;
  EXPECT_NE(r.text.find("step 1  t = "), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("updates/s"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("ETA"), std::string::npos) << r.text;
  EXPECT_EQ(r.text.find('\r'), std::string::npos) << "a terminal's carriage returns in a log";
  // --quiet: nothing.
  const Out q =
      hb("run sod --solver exact --n 32 --set t_end=0.05 --set outputs=[0.05] --log-every 1 --quiet "
         "--no-snapshots --replace --out " +
             d.string(),
         "2>&1 >/dev/null");
  ASSERT_EQ(q.code, 0) << q.text;
  EXPECT_TRUE(q.text.empty()) << q.text;
  fs::remove_all(d);
}
