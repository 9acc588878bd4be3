// The command line as a user sees it: formats, exit codes, nothing half-written on bad input.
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

Out hb(const std::string& args) { return hydrobench_test::hydrobench_command(args); }

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("hb_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

}  // namespace

TEST(Cli, HelpVersionList) {
  EXPECT_EQ(hb("--help").code, 0);
  EXPECT_NE(hb("--help").text.find("hydrobench run SCENE"), std::string::npos);
  EXPECT_EQ(hb("--version").code, 0);
  const Out l = hb("list");
  EXPECT_EQ(l.code, 0);
  for (auto s : {"gresho_boost", "sedov", "cartesian", "exact", "l1_density", "vphi_peak_retention"})
    EXPECT_NE(l.text.find(s), std::string::npos) << s;
}

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

// The usage block of `--help` is the README's "Command line" block, line for line (indented by two).
TEST(Cli, HelpUsageIsTheReadmeUsage) {
  const std::string readme = read_text(fs::path(HB_SOURCE_DIR) / "README.md");
  const auto sec = readme.find("## Command line");
  ASSERT_NE(sec, std::string::npos);
  const auto open = readme.find("```\n", sec);
  ASSERT_NE(open, std::string::npos);
  const auto close = readme.find("```", open + 4);
  const std::string block = readme.substr(open + 4, close - open - 4);
  const std::string help = hb("--help").text;
  const auto u = help.find("usage:\n");
  ASSERT_NE(u, std::string::npos);
  std::istringstream lines(help.substr(u + 7));
  std::string line, usage;
  while (std::getline(lines, line) && !line.empty()) {
    ASSERT_EQ(line.rfind("  ", 0), 0u) << line;
    usage += line.substr(2) + "\n";
  }
  EXPECT_EQ(usage, block);
}

// `list solvers` is what users read to learn the options and their defaults: it changes only on
// purpose (copy the new output to tests/harness/list_solvers.txt in the commit that changes it).
TEST(Cli, ListSolversIsUnchanged) {
  const auto r = hb("list solvers");
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(r.text, read_text(fs::path(HB_SOURCE_DIR) / "tests/harness/list_solvers.txt"));
}

TEST(Cli, BadInputExitsTwoNamingTheKeyAndWritesNothing) {
  const fs::path d = fresh_dir("bad");
  struct Case {
    std::string args, key;
  };
  for (const Case& c :
       {Case{"run sod --solver cartesian --set gamma=1", "gamma"},
        Case{"run sod --solver cartesian --set initial.left.rho=-1", "initial.left.rho"},
        Case{"run sod --solver cartesian --n 0", "n"}, Case{"run sod --solver cartesian --set gama=1.4", "gama"},
        Case{"run sod --solver cartesian --opt cfl=1.5", "opt.cfl"},
        Case{"run sod --solver cartesian --opt kernal=cubic", "opt.kernal"},
        Case{"run sod --solver athena", "available: cartesian"},
        Case{"run nosuchscene --solver cartesian", "no such scene"},
        Case{"run sod --solver cartesian --walltime 1h", "walltime"},
        Case{"run sod --solver cartesian --bogus", "--bogus"}}) {
    SCOPED_TRACE(c.args);
    const Out o = hb(c.args + " --out " + d.string());
    EXPECT_EQ(o.code, 2) << o.text;
    EXPECT_NE(o.text.find(c.key), std::string::npos) << o.text;
    EXPECT_FALSE(fs::exists(d)) << "bad input must write nothing";
  }
}

TEST(Cli, RunWritesResultsAndSnapshots) {
  const fs::path d = fresh_dir("run");
  const Out o = hb("run sod_toro1 --solver cartesian --n 64 --quiet --out " + d.string());
  ASSERT_EQ(o.code, 0) << o.text;
  std::ifstream in(d / "results.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["scene"], "sod_toro1");
  EXPECT_GT(j["updates_per_cpu_second"].get<double>(), 0);
  EXPECT_GT(j["peak_rss_bytes"].get<double>(), 0);
  EXPECT_TRUE(j["build"].contains("git_commit"));
  EXPECT_TRUE(fs::exists(d / "snapshot_000.h5"));
  for (auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos);
  fs::remove_all(d);
}

TEST(Cli, ReferenceFormats) {
  const Out r = hb("reference riemann --gamma 1.4 --left 1,0,1 --right 0.125,0,0.1 --x0 0.5 --t 0.2 --x 0:1:5");
  ASSERT_EQ(r.code, 0) << r.text;
  std::istringstream in(r.text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x,rho,v,P");
  int rows = 0;
  while (std::getline(in, line)) rows += !line.empty();
  EXPECT_EQ(rows, 5);
  const Out s = hb("reference riemann --gamma 1.4 --left 1,0,1 --right 0.125,0,0.1 --star");
  ASSERT_EQ(s.code, 0) << s.text;
  EXPECT_NE(s.text.find("0.30313"), std::string::npos) << s.text;  // Toro table 4.2, test 1: p* = 0.30313
  const Out sd = hb("reference sedov --dim 3 --gamma 1.6666666666666667 --energy 1 --rho 1 --t 0.05 --r 0:0.5:11");
  ASSERT_EQ(sd.code, 0) << sd.text;
  EXPECT_EQ(sd.text.rfind("# r_shock=", 0), 0u) << sd.text;
  EXPECT_EQ(hb("reference gresho --r 0:0.5:6").code, 0);
  EXPECT_EQ(hb("reference noh --dim 2 --gamma 1.6666666666666667 --t 0.6 --r 0:1:11").code, 0);
  EXPECT_EQ(hb("reference riemann --gamma 0.9 --left 1,0,1 --right 1,0,1 --x0 0 --t 1 --x 0:1:3").code, 2);
}
