// The stability suite in CI (label `stability`): the hard cases of PROBLEMS.md through every solver at the
// small fixed resolutions of suite `stability_ci` (problems/suites/suites.json), checked against
// reports/baselines/stability_ci.json: fails if a (case, solver) that completed there stops completing, or
// its own metric (post-shock density, shock position, spurious pressure...) worsens beyond tolerance.
// `square` (|v| = 146: ~1e5 steps at 32^2, 30 CPU s for the mesh) runs in `make report`, not here.
// After an intended change: rerun the sweep below and `hydrobench baseline update`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "harness/paths.hpp"
#include "harness/spawn.hpp"

namespace fs = std::filesystem;

TEST(StabilitySuite, HardCasesStayStable) {
  const fs::path dir = fs::temp_directory_path() / ("hb_stab_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string hb = std::string(HB_BINARY_DIR) + "/hydrobench";
  const std::string baseline = hb::source_dir() + "/reports/baselines/stability_ci.json";
  std::string out;
  ASSERT_EQ(
      hb::run_capture({hb, "sweep", "--suite", "stability_ci", "--tier", "quick", "--jobs", "2", "--out", dir.string()},
                      &out),
      0)
      << out;
  EXPECT_EQ(hb::run_capture({hb, "check", (dir / "results.json").string(), "--baseline", baseline}, &out), 0)
      << "stability regressed:\n"
      << out;
  fs::remove_all(dir);
}
