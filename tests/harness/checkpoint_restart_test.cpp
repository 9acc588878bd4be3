// A run interrupted (by --max-steps or --walltime) and restarted from its checkpoint ends
// bit-identical to an uninterrupted run, for every solver that is built.
#include <gtest/gtest.h>

#include <filesystem>

#include "harness/registry.hpp"
#include "harness/runner.hpp"

using namespace hb;
namespace fs = std::filesystem;

namespace {

void expect_identical(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.time, b.time);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.rho[i], b.rho[i]) << i;
    ASSERT_EQ(a.P[i], b.P[i]) << i;
    for (int d = 0; d < 3; ++d) {
      ASSERT_EQ(a.v[i][d], b.v[i][d]) << i;
      ASSERT_EQ(a.x[i][d], b.x[i][d]) << i;
    }
  }
}

fs::path fresh(const std::string& n) {
  auto d = fs::temp_directory_path() / ("hb_ckpt_" + n + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

}  // namespace

class RestartBitIdentical : public ::testing::TestWithParam<std::string> {};

TEST_P(RestartBitIdentical, GreshoInterruptedAndRestarted) {
  RunRequest base;
  base.scene = "gresho";
  base.solver = GetParam();
  base.n = 24;
  base.sets = {"t_end=0.3", "outputs=[0.1]"};
  base.keep_snapshots_in_memory = true;
  const RunResult full = run(base);
  ASSERT_EQ(full.status, "completed");

  const fs::path d = fresh(GetParam());
  RunRequest part = base;
  part.out_dir = d.string();
  part.snapshots = false;
  part.max_steps = 7;
  const RunResult first = run(part);
  ASSERT_EQ(first.status, "interrupted");
  ASSERT_TRUE(fs::exists(d / "checkpoint.h5"));

  RunRequest rest;
  rest.restart = (d / "checkpoint.h5").string();
  rest.keep_snapshots_in_memory = true;
  const RunResult second = run(rest);
  ASSERT_EQ(second.status, "completed");
  ASSERT_FALSE(second.snapshots.empty());
  expect_identical(full.snapshots.back(), second.snapshots.back());
  EXPECT_EQ(full.results["steps"], second.results["steps"]);
  // Outputs before the interruption were kept: both runs report every output time.
  EXPECT_EQ(full.results["outputs"].size(), second.results["outputs"].size());
  fs::remove_all(d);
}

TEST_P(RestartBitIdentical, CheckpointEveryDoesNotChangeTheRun) {
  RunRequest base;
  base.scene = "sod_toro1";
  base.solver = GetParam();
  base.n = 64;
  base.keep_snapshots_in_memory = true;
  const RunResult a = run(base);
  const fs::path d = fresh(GetParam() + "_every");
  RunRequest b = base;
  b.out_dir = d.string();
  b.checkpoint_every = 0.03;
  const RunResult rb = run(b);
  expect_identical(a.snapshots.back(), rb.snapshots.back());
  EXPECT_TRUE(fs::exists(d / "checkpoint.h5"));
  fs::remove_all(d);
}

INSTANTIATE_TEST_SUITE_P(Solvers, RestartBitIdentical, ::testing::Values("cartesian"));

TEST(Walltime, InterruptsCleanlyBeforeTheLimit) {
  const fs::path d = fresh("wall");
  RunRequest r;
  r.scene = "sedov";
  r.solver = "cartesian";
  r.n = 48;
  r.walltime = 0.5;
  r.snapshots = false;
  r.out_dir = d.string();
  const RunResult res = run(r);
  EXPECT_EQ(res.status, "interrupted");
  EXPECT_EQ(res.exit_code(), 0);
  EXPECT_LT(res.results["wall_seconds"].get<double>(), 2.0);
  EXPECT_TRUE(fs::exists(d / "checkpoint.h5"));
  EXPECT_TRUE(fs::exists(d / "results.json"));
  fs::remove_all(d);
}
