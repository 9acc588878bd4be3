// Reading a sweep back: DIR/results.json (merged by harness/sweep.cpp), or a single run's
// results.json, as one list of runs with lookups by (scene, configuration label, N, seed).
// Shared by the report and the regression guard so both read results the same way.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hb {

struct RunRef {
  std::string scene, label, solver, suite, status, dir;  // dir: relative to the sweep directory
  int n = 0, seed = -1;
  std::vector<std::string> roles;
  const nlohmann::json* results = nullptr;  // nullptr for runs that never ran
  bool has_role(const std::string& r) const;
};

struct ConfigColumn {
  std::string label, solver;
  bool available = true;
  std::string reason;
  std::vector<std::string> only_scenes;         // non-empty: a scene-specific configuration (suites.json scene_solvers)
  bool covers(const std::string& scene) const;  // runs on this scene by the plan
};

struct SweepData {
  // RunRef::results points into `merged`: moving keeps those addresses (nlohmann::json moves its
  // heap storage), copying would not, so copies are disabled.
  SweepData() = default;
  SweepData(const SweepData&) = delete;
  SweepData& operator=(const SweepData&) = delete;
  SweepData(SweepData&&) = default;
  SweepData& operator=(SweepData&&) = default;

  std::string dir;        // directory holding results.json (and the run folders)
  nlohmann::json merged;  // the whole merged document
  std::vector<RunRef> runs;
  std::vector<ConfigColumn> configs;  // the report's columns, in plan order
  std::string tier;

  // The run at (scene, label, n, seed); n = 0 picks the "tier" run. nullptr if absent.
  const RunRef* find(const std::string& scene, const std::string& label, int n = 0, int seed = -1) const;
  // Runs of the ladder (and the tier run) of (scene, label) with results, one per N, sorted by N: the
  // unseeded run, else the least seed that completed at that N, else the least seed.
  std::vector<const RunRef*> ladder(const std::string& scene, const std::string& label) const;
  const nlohmann::json* scene_info(const std::string& scene) const;  // the plan's entry for a scene
  std::vector<std::string> scene_names() const;                      // in plan order
  // The columns of a table over `scenes`: every configuration but the scene-specific ones that
  // cover none of them (they would be a column of "not run").
  std::vector<const ConfigColumn*> columns_for(const std::vector<std::string>& scenes) const;
  std::string path_of(const RunRef& r, const std::string& file) const;  // DIR/<run dir>/<file>
};

// Accepts a sweep directory, its results.json, or one run's results.json. Throws ConfigError.
SweepData load_sweep_data(const std::string& path);

// A metric of a run: at the output nearest t (t < 0: the summary, i.e. the last output plus
// series metrics). NaN when absent or not a number.
double run_metric(const nlohmann::json& results, const std::string& name, double t = -1);

// Reads a JSON file; throws ConfigError naming the path when it is missing or malformed.
nlohmann::json read_json_file_or_throw(const std::string& path);
// Throws ConfigError(file, where + key, ...) if a field the report reads has the wrong type.
void check_results_object(const nlohmann::json& results, const std::string& file, const std::string& where);

}  // namespace hb
