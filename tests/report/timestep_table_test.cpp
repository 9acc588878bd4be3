// The report's "global vs individual time steps" table (issue 22): a run with timestep=individual
// sits beside the same configuration's global-step run, and the numbers in the row are the runs'
// own (a row that paired the wrong runs, or none, fails).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness/report.hpp"
#include "harness/sweep.hpp"
#include "harness/sweep_results.hpp"
#include "harness/timestep_table.hpp"
#include "test_util.hpp"

using namespace hb;
namespace fs = std::filesystem;
using json = nlohmann::json;

TEST(TimestepTable, GlobalLabelDropsOnlyTheTimestepOption) {
  EXPECT_EQ(global_step_label("mfm[timestep=individual]"), "mfm");
  EXPECT_EQ(global_step_label("sph[kernel=quintic,timestep=individual]"), "sph[kernel=quintic]");
  EXPECT_EQ(global_step_label("sph[timestep=individual,neighbours=40]"), "sph[neighbours=40]");
  EXPECT_EQ(global_step_label("mfm"), "");
  EXPECT_EQ(global_step_label("mfm[timestep=global]"), "");
  EXPECT_EQ(global_step_label("mfm[kernel=quintic]"), "");
}

TEST(TimestepTable, PairsIndividualWithGlobalRunOfTheSameScene) {
  const fs::path dir = test::fresh_dir("timestep_table") / "sweep";
  SweepOptions o;
  o.tier = "quick";
  o.scenes = {"sedov_2d"};
  o.solvers = {"mfm", "mfm[timestep=individual]"};
  o.n = 16;
  o.ladder_override = true;
  o.ladder = {16};
  o.out = dir.string();
  o.exe = test::hydrobench();
  o.quiet = true;
  std::ostringstream log;
  const SweepSummary s = run_sweep(o, log);
  ASSERT_EQ(s.completed, 2) << log.str();
  const SweepData d = load_sweep_data(dir.string());
  const RunRef* g = d.find("sedov_2d", "mfm", 16);
  const RunRef* i = d.find("sedov_2d", "mfm[timestep=individual]", 16);
  ASSERT_TRUE(g && g->results && i && i->results);
  EXPECT_EQ(i->results->value("time_stepping", ""), "individual");
  EXPECT_EQ(g->results->value("time_stepping", ""), "global");

  write_report(dir.string());
  std::ifstream in(dir / "report.json");
  const json rep = json::parse(in);
  const json* table = nullptr;
  for (auto& sec : rep["sections"])
    if (sec["title"] == "Global vs individual time steps" && !sec["tables"].empty()) table = &sec["tables"][0];
  ASSERT_NE(table, nullptr);
  ASSERT_EQ((*table)["rows"].size(), 1u);
  const json& row = (*table)["rows"][0];
  const json& header = (*table)["header"];
  auto cell = [&](const std::string& name) {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return row[k].get<std::string>();
    ADD_FAILURE() << "no column " << name;
    return std::string();
  };
  EXPECT_EQ(cell("scene"), "sedov_2d");
  EXPECT_EQ(cell("configuration"), "mfm");
  EXPECT_EQ(cell("steps g/i"),
            std::to_string(g->results->value("steps", 0LL)) + " / " + std::to_string(i->results->value("steps", 0LL)));
  // Individual steps update fewer elements than global ones on a blast (the bins do their job).
  EXPECT_LT(i->results->value("element_updates", 0.0), g->results->value("element_updates", 0.0));
  EXPECT_NE(cell("metrics (global → individual)").find("density_jump"), std::string::npos);
  fs::remove_all(dir.parent_path());
}
