// The sweep: its data file and plan (suites, ladders within the issue's quick-tier limits, the
// solvers that are not built shown as unavailable, exact only where an exact solution exists),
// input errors before anything runs, failures recorded while the sweep goes on, --resume, and
// reports/latest.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "harness/convergence.hpp"
#include "harness/paths.hpp"
#include "harness/sweep.hpp"
#include "harness/sweep_results.hpp"
#include "problems/scene_loader.hpp"
#include "problems/vocabulary/errors.hpp"
#include "test_util.hpp"

using namespace hb;
namespace fs = std::filesystem;

namespace {

const PlanScene* scene(const SweepPlan& p, const std::string& name) {
  for (auto& s : p.scenes)
    if (s.name == name) return &s;
  return nullptr;
}

const PlanConfig* config(const SweepPlan& p, const std::string& label) {
  for (auto& c : p.configs)
    if (c.config.label == label) return &c;
  return nullptr;
}

}  // namespace

TEST(Suites, LabelsParse) {
  const SolverConfig c = parse_solver_config("sph[formulation=tsph,kernel=quintic]");
  EXPECT_EQ(c.solver, "sph");
  EXPECT_EQ(c.opts, (std::vector<std::string>{"formulation=tsph", "kernel=quintic"}));
  EXPECT_EQ(parse_solver_config("cartesian").opts.size(), 0u);
  EXPECT_THROW(parse_solver_config("sph[formulation]"), ConfigError);
  EXPECT_THROW(parse_solver_config("sph[x=1"), ConfigError);
  EXPECT_EQ(split_labels("a,b[c=1,d=2],e"), (std::vector<std::string>{"a", "b[c=1,d=2]", "e"}));
}

TEST(Suites, EverySceneOfAccuracyAndStabilityExists) {
  const SuitesFile f = load_suites();
  const auto all = list_scenes(problems_dir());
  for (const char* name : {"accuracy", "stability", "ci"}) {
    const Suite* s = f.find(name);
    ASSERT_NE(s, nullptr) << name;
    for (const std::string tier : {"quick", "standard", "thesis"})
      for (auto& sc : s->scenes_for(tier)) EXPECT_TRUE(std::count(all.begin(), all.end(), sc)) << name << ": " << sc;
  }
  for (auto& [scene, m] : f.accuracy_metrics) EXPECT_TRUE(std::count(all.begin(), all.end(), scene)) << scene;
}

TEST(SweepPlan, QuickTierAsTheIssueAsks) {
  SweepOptions o;
  const SweepPlan p = plan_sweep(o, load_suites());
  // Every configuration of the tier is a column, built or not.
  for (const std::string label : {"cartesian", "cartesian[order=1]", "exact", "voronoi", "sph", "mfm", "mfv"})
    EXPECT_NE(config(p, label), nullptr) << label;
  for (auto& c : p.configs) EXPECT_EQ(c.available, test::have_solver(c.config.solver)) << c.config.label;
  // Ladders: at least four N per accuracy scene that has an error metric; the quick tier stops at 128^2 and 32^3.
  const SuitesFile f = load_suites();
  for (auto& s : p.scenes) {
    if (s.suite != "accuracy" || !f.accuracy_metrics.count(s.name)) continue;
    std::set<int> ns(s.ladder.begin(), s.ladder.end());
    EXPECT_GE(ns.size(), 4u) << s.name;
    const int cap = s.dim == 1 ? 1 << 20 : s.dim == 2 ? 128 : 32;
    for (int n : ns) EXPECT_LE(n, cap) << s.name;
  }
  EXPECT_NE(scene(p, "blob_2d"), nullptr);
  EXPECT_EQ(scene(p, "blob"), nullptr);  // 3D blob: standard and thesis only
  EXPECT_NE(scene(p, "square"), nullptr);
  EXPECT_EQ(scene(p, "square")->ladder.size(), 0u);  // stability scenes run at the tier's N only
  // exact runs only where an exact solution exists, and scores on every N of the ladder.
  std::set<std::string> dirs;
  for (auto& r : p.runs) {
    EXPECT_TRUE(dirs.insert(r.dir).second) << r.dir;  // one directory per run
    if (r.config.solver == "exact") {
      EXPECT_NE(r.scene, "kelvin_helmholtz");
      EXPECT_NE(r.scene, "blob_2d");
    }
    const bool images = std::count(r.roles.begin(), r.roles.end(), "images") == 1;
    EXPECT_EQ(r.snapshots, std::count(r.roles.begin(), r.roles.end(), "tier") == 1 || images) << r.dir;
  }
  EXPECT_FALSE(p.skipped.empty());
  // Largest first (so --jobs packs well).
  for (std::size_t i = 1; i < p.runs.size(); ++i) EXPECT_GE(p.runs[i - 1].cost, p.runs[i].cost);
}

// Issue 25: the default report compares the four families where the thesis does, so the quick tier
// runs every configuration on every headline scene at the tier's N (the budget skips only others).
TEST(SweepPlan, QuickTierRunsEveryConfigurationOnEveryHeadlineScene) {
  SweepOptions o;
  const SuitesFile f = load_suites();
  const SweepPlan p = plan_sweep(o, f);
  ASSERT_EQ(f.headline_scenes.size(), 8u);
  for (const std::string& sc : f.headline_scenes) {
    ASSERT_NE(scene(p, sc), nullptr) << sc;
    for (auto& c : p.configs) {
      if (!c.available || !c.only_scenes.empty()) continue;
      if (c.config.solver == "exact" && !scene(p, sc)->has_exact) continue;
      bool tier_run = false;
      for (auto& r : p.runs)
        tier_run = tier_run || (r.scene == sc && r.config.label == c.config.label && r.n == scene(p, sc)->n);
      EXPECT_TRUE(tier_run) << sc << " / " << c.config.label;
    }
  }
  // the budget still applies elsewhere
  bool skipped_other = false;
  for (auto& x : p.skipped)
    skipped_other = skipped_other || x.find("over the quick tier's budget") != std::string::npos;
  EXPECT_TRUE(skipped_other);
}

TEST(SweepPlan, StandardTierAddsTheThreeDimensionalBlob) {
  SweepOptions o;
  o.tier = "standard";
  o.suite = "accuracy";
  const SweepPlan p = plan_sweep(o, load_suites());
  EXPECT_NE(scene(p, "blob"), nullptr);
}

TEST(SweepPlan, BadInputIsRejectedBeforeAnythingRuns) {
  const SuitesFile f = load_suites();
  SweepOptions o;
  o.scenes = {"no_such_scene"};
  EXPECT_THROW(plan_sweep(o, f), ConfigError);
  o = SweepOptions{};
  o.suite = "no_such_suite";
  EXPECT_THROW(plan_sweep(o, f), ConfigError);
  o = SweepOptions{};
  o.tier = "huge";
  EXPECT_THROW(plan_sweep(o, f), ConfigError);
  o = SweepOptions{};
  o.solvers = {"exact[no_such_option=1]"};
  EXPECT_THROW(plan_sweep(o, f), ConfigError);
  o = SweepOptions{};
  o.solvers = {"warp_drive"};
  EXPECT_THROW(plan_sweep(o, f), ConfigError);
  std::string out;
  EXPECT_EQ(test::run_hydrobench({"sweep", "--scenes", "no_such_scene", "--out", "/nonexistent/x"}, &out), 2) << out;
  EXPECT_FALSE(fs::exists("/nonexistent/x"));
}

TEST(SweepPlan, BudgetSkipsRunsAboveTheSolversElementCap) {
  SuitesFile f = load_suites();
  f.max_elements["quick"]["exact"] = 1000;  // 32^2 = 1024 is over, 16^2 and 1D runs are not
  f.headline_scenes.clear();                // gresho is one, which the budget does not skip
  SweepOptions o;
  o.scenes = {"gresho", "sod_toro1"};
  o.solvers = {"exact"};
  o.ladder_override = true;
  o.ladder = {16, 32};
  o.n = 16;
  const SweepPlan p = plan_sweep(o, f);
  for (auto& r : p.runs) EXPECT_FALSE(r.scene == "gresho" && r.n == 32) << r.dir;
  EXPECT_TRUE(std::any_of(p.skipped.begin(), p.skipped.end(), [](const std::string& s) {
    return s.find("gresho / exact / N=32") != std::string::npos && s.find("budget") != std::string::npos;
  }));
  EXPECT_TRUE(std::any_of(p.runs.begin(), p.runs.end(),
                          [](const PlannedRun& r) { return r.scene == "sod_toro1" && r.n == 32; }));
}

TEST(Sweep, FailuresAreRecordedAndTheSweepGoesOn) {
  const fs::path dir = test::fresh_dir("fail");
  SweepOptions o;
  o.scenes = {"sod_toro1", "gresho"};
  o.solvers = {"exact"};
  o.n = 16;
  o.out = (dir / "sweep").string();
  o.exe = "/nonexistent/hydrobench";  // every run fails to start
  o.quiet = true;
  std::ostringstream log;
  const SweepSummary s = run_sweep(o, log);
  EXPECT_EQ(s.total, 2);
  EXPECT_EQ(s.failed, 2);
  const SweepData d = load_sweep_data(o.out);
  ASSERT_EQ(d.runs.size(), 2u);
  for (auto& r : d.runs) {
    EXPECT_EQ(r.status, "failed");
    ASSERT_NE(r.results, nullptr);
    EXPECT_NE(r.results->value("error", "").find("cannot start"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(Sweep, ResumeKeepsFinishedRunsAndLatestPointsAtTheSweep) {
  const fs::path dir = test::fresh_dir("resume");
  SweepOptions o;
  o.scenes = {"sod_toro1", "noh_2d"};
  o.solvers = {"exact"};
  o.n = 16;
  o.out = (dir / "reports" / "quick-test").string();
  o.exe = test::hydrobench();
  o.quiet = true;
  std::ostringstream log;
  const SweepSummary first = run_sweep(o, log);
  EXPECT_EQ(first.completed, 2);
  EXPECT_EQ(fs::read_symlink(dir / "reports" / "latest"), fs::path("quick-test"));
  EXPECT_TRUE(fs::exists(dir / "reports" / "latest" / "results.json"));
  o.resume = true;
  const SweepSummary again = run_sweep(o, log);
  EXPECT_EQ(again.resumed, 2);
  EXPECT_EQ(again.completed, 2);
  // An --out outside a reports/ folder leaves reports/latest alone.
  o.resume = false;
  o.out = (dir / "elsewhere").string();
  run_sweep(o, log);
  EXPECT_FALSE(fs::exists(dir / "latest"));
  fs::remove_all(dir);
}

// A sweep killed with its machine leaves a run without results.json but with its last checkpoint:
// --resume goes on from there and ends where the uninterrupted run ended.
TEST(Sweep, ResumeAfterAKilledSweepRestartsFromTheCheckpoint) {
  const fs::path dir = test::fresh_dir("killed");
  SweepOptions o;
  o.scenes = {"sod_toro1"};
  o.solvers = {"cartesian"};
  o.n = 64;
  o.checkpoints = 4;
  o.out = (dir / "sweep").string();
  o.exe = test::hydrobench();
  o.quiet = true;
  std::ostringstream log;
  ASSERT_EQ(run_sweep(o, log).completed, 1) << log.str();
  const fs::path run = dir / "sweep" / "sod_toro1" / "cartesian" / "n64";
  ASSERT_TRUE(fs::exists(run / "checkpoint.h5"));
  const nlohmann::json whole = read_json_file_or_throw((run / "results.json").string());
  EXPECT_FALSE(whole.contains("restarted_from"));
  fs::remove(run / "results.json");
  o.resume = true;
  const SweepSummary again = run_sweep(o, log);
  EXPECT_EQ(again.completed, 1);
  EXPECT_EQ(again.resumed, 0);
  const nlohmann::json resumed = read_json_file_or_throw((run / "results.json").string());
  EXPECT_TRUE(resumed.contains("restarted_from"));
  EXPECT_EQ(resumed["steps"], whole["steps"]);
  EXPECT_EQ(resumed["summary"]["l1_density"], whole["summary"]["l1_density"]);
  fs::remove_all(dir);
}

TEST(Convergence, FitsAndCostToReach) {
  std::vector<double> n = {32, 64, 128, 256}, e;
  for (double x : n) e.push_back(3.0 * std::pow(x, -2.0));
  const PowerFit f = fit_power(n, e);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.slope, -2.0, 1e-12);
  std::vector<LadderPoint> pts = {{32, 1e-2, 1}, {64, 2.5e-3, 8}, {128, 6.25e-4, 64}};
  bool extra = false;
  EXPECT_NEAR(cpu_to_reach(pts, 5e-3, &extra), 2.8284271, 1e-6);  // halfway in log error -> halfway in log CPU
  EXPECT_FALSE(extra);
  EXPECT_NEAR(cpu_to_reach(pts, 6.25e-4 / 4, &extra), 512, 1e-6);  // one more doubling beyond the ladder
  EXPECT_TRUE(extra);
  EXPECT_DOUBLE_EQ(cpu_to_reach(pts, 0.1, &extra), 1);  // already there at the cheapest N
  std::vector<LadderPoint> flat = {{32, 0.2, 1}, {64, 0.2, 8}};
  EXPECT_TRUE(std::isnan(cpu_to_reach(flat, 0.01, &extra)));  // a scheme that does not converge never gets there
}

TEST(SweepPlan, LargestRunUnderTheBudgetWritesTheImagesWhenTheTierRunIsSkipped) {
  SuitesFile f = load_suites();
  f.max_elements["quick"]["exact"] = 1000;  // gresho at the tier's 32^2 is over; 16^2 fits
  f.headline_scenes.clear();                // gresho is a headline scene, which the budget does not skip
  SweepOptions o;
  o.scenes = {"gresho", "sod_toro1"};
  o.solvers = {"exact"};
  o.ladder_override = true;
  o.ladder = {8, 16, 32};
  o.n = 32;
  const SweepPlan p = plan_sweep(o, f);
  int images = 0;
  for (auto& r : p.runs) {
    const bool has = std::count(r.roles.begin(), r.roles.end(), "images") == 1;
    images += has;
    EXPECT_EQ(has, r.scene == "gresho" && r.n == 16) << r.dir;
    if (has) {
      EXPECT_TRUE(r.snapshots) << r.dir;
    }
    if (r.scene == "gresho" && r.n == 8) {
      EXPECT_FALSE(r.snapshots) << r.dir;
    }
  }
  EXPECT_EQ(images, 1);  // sod_toro1 keeps its tier run at 32, which writes the snapshots itself
}

// suites.json `scene_solvers`: a configuration the thesis uses on one problem (SPH with the
// Wendland C4 on the KHI) is a column of that scene only, not a run on every scene of the tier.
TEST(SweepPlan, SceneSpecificConfigurationsRunOnTheirScenesOnly) {
  SuitesFile f = load_suites();
  f.tier_solvers["quick"] = {"exact"};
  f.scene_solvers["quick"] = {{"gresho", {"cartesian[limiter=mc]", "exact"}}, {"sod_toro1", {"cartesian[limiter=mc]"}}};
  SweepOptions o;
  o.scenes = {"gresho", "sod_toro1", "sod"};
  o.n = 16;
  const SweepPlan p = plan_sweep(o, f);
  const PlanConfig* mc = nullptr;
  for (auto& c : p.configs)
    if (c.config.solver == "cartesian") mc = &c;
  ASSERT_NE(mc, nullptr);
  EXPECT_EQ(std::set<std::string>(mc->only_scenes.begin(), mc->only_scenes.end()),
            (std::set<std::string>{"gresho", "sod_toro1"}));
  ASSERT_NE(config(p, "exact"), nullptr);
  EXPECT_TRUE(config(p, "exact")->only_scenes.empty());  // already a whole column: stays one
  std::set<std::string> mc_scenes, exact_scenes;
  for (auto& r : p.runs) (r.config.solver == "cartesian" ? mc_scenes : exact_scenes).insert(r.scene);
  EXPECT_EQ(mc_scenes, (std::set<std::string>{"gresho", "sod_toro1"}));
  EXPECT_EQ(exact_scenes, (std::set<std::string>{"gresho", "sod_toro1", "sod"}));
  for (auto& x : p.skipped) EXPECT_EQ(x.find("cartesian"), std::string::npos) << x;  // by design, not a skip
  EXPECT_EQ(p.to_json()["configs"][1]["only_scenes"].size(), 2u);

  // Configurations named on the command line replace the tier's list and its scene additions.
  o.solvers = {"exact"};
  EXPECT_EQ(plan_sweep(o, f).configs.size(), 1u);
  // A scene the problems folder does not have is an error of the suites file, before anything runs.
  o.solvers.clear();
  f.scene_solvers["quick"]["no_such_scene"] = {"exact"};
  try {
    plan_sweep(o, f);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "scene_solvers.quick.no_such_scene");
  }

  // The report's per-configuration tables drop a scene-specific column that covers none of their scenes.
  SweepData d;
  d.configs = {{"exact", "exact", true, "", {}}, {"cartesian[limiter=mc]", "cartesian", true, "", {"gresho"}}};
  EXPECT_EQ(d.columns_for({"gresho", "sod"}).size(), 2u);
  EXPECT_EQ(d.columns_for({"noh_2d"}).size(), 1u);
}

// Every scene-specific configuration of the shipped suites file names a scene that exists, with
// options its solver accepts, in every tier (the plan would stop a sweep with exit 2 otherwise).
TEST(SweepPlan, ShippedSceneSolversAreValid) {
  const SuitesFile f = load_suites();
  EXPECT_FALSE(f.scene_solvers.empty());
  for (const std::string tier : {"quick", "standard", "thesis"}) {
    SweepOptions o;
    o.tier = tier;
    EXPECT_NO_THROW(plan_sweep(o, f)) << tier;
  }
  SweepOptions o;
  o.tier = "standard";
  const SweepPlan p = plan_sweep(o, f);
  int khi = 0;
  for (auto& c : p.configs)
    if (!c.only_scenes.empty() && c.only_scenes[0] == "kelvin_helmholtz" && c.available) ++khi;
  for (auto& r : p.runs) {
    if (r.config.label.find("neighbours=200") != std::string::npos) {
      EXPECT_EQ(r.scene, "kelvin_helmholtz");
    }
  }
  EXPECT_EQ(khi, test::have_solver("sph") ? 4 : 0);
}

// The per-tier keys of the suites file name the file and the key path of a bad value.
TEST(Suites, BadTierEntriesNameTheirKeyPath) {
  const fs::path dir = test::fresh_dir("bad_suites");
  auto key_of = [&](const std::string& extra) {
    const fs::path file = dir / "suites.json";
    std::ofstream(file) << R"({"suites": {"a": {"scenes": ["sod"]}}, "solvers": {"quick": ["exact"]}, )" << extra
                        << "}";
    try {
      load_suites(file.string());
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.file(), file.string());
      return e.key();
    }
    return std::string("no error");
  };
  EXPECT_EQ(key_of(R"("checkpoints": {"thesis": -1})"), "checkpoints.thesis");
  EXPECT_EQ(key_of(R"("checkpoints": {"huge": 3})"), "checkpoints.huge");
  EXPECT_EQ(key_of(R"("scene_solvers": {"standard": {"gresho": ["sph[kernel]"]}})"), "scene_solvers.standard.gresho");
  EXPECT_EQ(key_of(R"("scene_solvers": {"standard": ["sph"]})"), "scene_solvers.standard");
  EXPECT_EQ(key_of(R"("budget": {"quick": {"sph": {"max_elements": 0}}})"), "budget.quick.sph");
  EXPECT_EQ(key_of(R"("checkpoints": {"why": "comments are allowed", "standard": 20})"), "no error");
  fs::remove_all(dir);
}

// --seeds replaces the tier's IC seeds of the particle runs; a single named seed is still named in
// the run (and its directory), so a thesis-tier run of seed 1 can be swept, resumed and reported alone.
TEST(SweepPlan, NamedSeedsReplaceTheTiers) {
  SuitesFile f = load_suites();
  f.particle_solvers = {"exact"};  // built everywhere: stands in for a particle solver here
  SweepOptions o;
  o.tier = "thesis";
  o.scenes = {"sod_toro1"};
  o.solvers = {"exact"};
  o.n = 16;
  EXPECT_EQ(plan_sweep(o, f).runs.size(), f.tier_seeds["thesis"].size());
  o.seeds = {1};
  const SweepPlan p = plan_sweep(o, f);
  ASSERT_EQ(p.runs.size(), 1u);
  EXPECT_EQ(p.runs[0].seed, 1);
  EXPECT_EQ(p.runs[0].dir, "sod_toro1/exact/n16_seed1");
}

// A tier run in pieces leaves some seeds interrupted at their walltime where others of the same N
// completed: the ladder (the cost table, the convergence fits) takes at each N the least seed that
// completed, and shows an interrupted N only where no seed completed.
TEST(SweepResults, LadderTakesTheLeastCompletedSeedAtEachN) {
  const fs::path dir = test::fresh_dir("ladder_seeds");
  nlohmann::json runs = nlohmann::json::array();
  auto run = [&](int n, int seed, const std::string& status, double cpu) {
    const std::string d = "gresho/sph/n" + std::to_string(n) + "_seed" + std::to_string(seed);
    runs.push_back({{"scene", "gresho"},
                    {"label", "sph"},
                    {"solver", "sph"},
                    {"n", n},
                    {"seed", seed},
                    {"dir", d},
                    {"status", status},
                    {"results", {{"status", status}, {"cpu_seconds", cpu}}}});
  };
  run(128, 1, "completed", 10);
  run(128, 2, "completed", 11);
  run(256, 1, "interrupted", 40);
  run(256, 3, "completed", 83);
  run(256, 2, "completed", 82);
  run(512, 2, "interrupted", 90);
  run(512, 1, "interrupted", 91);
  std::ofstream(dir / "results.json") << nlohmann::json{{"tier", "standard"}, {"runs", runs}}.dump();
  const SweepData d = load_sweep_data(dir.string());
  const auto v = d.ladder("gresho", "sph");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0]->n, 128);
  EXPECT_EQ(v[0]->seed, 1);
  EXPECT_EQ(v[1]->n, 256);
  EXPECT_EQ(v[1]->seed, 2);  // seed 1 interrupted there: the least seed that completed
  EXPECT_EQ(v[1]->status, "completed");
  EXPECT_EQ(v[2]->n, 512);
  EXPECT_EQ(v[2]->seed, 1);  // none completed: the least seed, with its status
  EXPECT_EQ(v[2]->status, "interrupted");
}
