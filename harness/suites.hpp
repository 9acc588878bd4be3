// The sweep's data file, problems/suites/suites.json: named suites of scenes, the solver
// configurations each tier runs, IC seeds for particle solvers, per-run wall-time limits, the CI
// subset behind the regression baseline, and the error metric the accuracy-against-cost section
// plots per scene. Kept as data so that adding a scene to a suite or a configuration to a tier is a
// one-line edit, not a code change. (It lives in a subfolder so list_scenes() does not see it.)
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hb {

// "sph[formulation=tsph,kernel=quintic]" -> solver "sph", options {formulation: tsph, kernel: quintic}.
struct SolverConfig {
  std::string label;  // as written in suites.json (the runner's label format)
  std::string solver;
  std::vector<std::string> opts;  // "key=value", passed as --opt
};
// Throws ConfigError(origin, key, ...) for a malformed label.
SolverConfig parse_solver_config(const std::string& label, const std::string& origin = "command line");

struct SuiteRun {  // an explicit (scene, N) of a fixed-resolution suite such as "ci"
  std::string scene;
  int n = 0;  // 0: the tier's N
};

struct Suite {
  std::string name, description;
  bool ladder = false;                                          // run each scene's tiers.<tier>.ladder as well
  bool in_default = true;                                       // part of a sweep without --suite
  std::vector<std::string> scenes;                              // every tier
  std::map<std::string, std::vector<std::string>> tier_scenes;  // extra scenes for one tier
  std::vector<SuiteRun> runs;                                   // fixed (scene, N) pairs
  std::vector<std::string> solvers;  // non-empty: this suite's own solver list (overrides the tier's)
  std::vector<std::string> scenes_for(const std::string& tier) const;
};

struct AccuracyMetric {
  std::string metric;     // e.g. "l1_density"
  double target = 0;      // the error the "CPU seconds to reach" column asks for
  bool absolute = false;  // take |value| (signed relative errors)
};

struct SuitesFile {
  std::string path;
  std::vector<Suite> suites;  // in file order
  std::vector<std::string> default_suites;
  std::map<std::string, std::vector<std::string>> tier_solvers;  // tier -> configuration labels
  // tier -> scene -> configuration labels run on that scene only, besides the tier's list: the
  // kernels and neighbour numbers the thesis (or an issue's bound) uses on one problem, e.g. SPH
  // with the Wendland C4 on the KHI, without running them on every scene of the tier.
  std::map<std::string, std::map<std::string, std::vector<std::string>>> scene_solvers;
  std::vector<std::string> particle_solvers;  // solvers that get several IC seeds
  std::map<std::string, std::vector<int>> tier_seeds;
  std::map<std::string, std::string> run_walltime;  // tier -> "HH:MM:SS"
  // tier -> checkpoints per run (every t_end / K): a sweep killed with its machine resumes the runs
  // it was in from their last checkpoint (--resume) instead of from t = 0.
  std::map<std::string, int> checkpoints;
  std::map<std::string, AccuracyMetric> accuracy_metrics;  // scene -> metric
  // tier -> solver -> largest element count a run may have: keeps a tier within its time budget
  // as slow solvers land (runs above it are skipped with the reason, visible in the report).
  std::map<std::string, std::map<std::string, double>> max_elements;
  // The thesis table's headline scenes (issue 25): every configuration of a tier runs them whatever
  // its budget, so the default report compares the four families where the thesis does.
  std::vector<std::string> headline_scenes;
  bool headline(const std::string& scene) const;
  const Suite* find(const std::string& name) const;
  std::string suite_of(const std::string& scene) const;  // first suite listing the scene, "" if none
};

// problems/suites/suites.json of the source tree (or HYDROBENCH_HOME).
std::string default_suites_path();
// Throws ConfigError naming the file and key path for anything malformed.
SuitesFile load_suites(const std::string& path = default_suites_path());

}  // namespace hb
