// What a sweep will run: the (scene, solver configuration, N, seed) list of a tier, built from
// problems/suites/suites.json, the scene files' tiers and what solver_registry() holds now.
// Planning validates everything (scene names, solver options) before a single run starts, so a
// typo fails in a second with exit status 2 instead of after an hour of sweeping.
// Configurations whose solver is not built and scenes whose file does not exist yet stay in the
// plan, marked unavailable, so the report shows them as visible "not available" columns and rows.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/suites.hpp"

namespace hb {

struct SweepOptions {
  std::string tier = "quick";
  std::vector<std::string> scenes;   // empty: every scene of the selected suites
  std::vector<std::string> solvers;  // configuration labels; empty: the tier's list
  std::string suite;                 // empty: the file's default suites
  int jobs = 1;
  std::string out;  // empty: reports/<tier>-<UTC stamp>
  bool resume = false;
  int n = 0;                     // > 0: every run at this N, no ladders (smoke tests)
  bool ladder_override = false;  // true: `ladder` replaces every ladder scene's tiers.<tier>.ladder
  std::vector<int> ladder;
  std::vector<std::string> sets;  // --set passed to every run
  std::string exe;                // the hydrobench binary to spawn; empty: /proc/self/exe
  std::string walltime;           // per-run limit "HH:MM:SS"; empty: suites.json's run_walltime
  int checkpoints = -1;           // per run (every t_end / K); -1: suites.json's checkpoints, 0: none
  std::vector<int> seeds;         // IC seeds of the particle solvers' runs; empty: the tier's
  bool quiet = false;
  int threads = 0;  // > 0: every run gets --threads T (OpenMP); 0: one thread each (OMP_NUM_THREADS if set)
  std::string calibration;  // the cost model's calibration for the ETA; empty: the committed one
};

struct PlanConfig {
  SolverConfig config;
  bool available = true;
  std::string reason;                    // why not, e.g. "solver 'sph' is not built yet"
  std::vector<std::string> only_scenes;  // non-empty: run on these scenes only (suites.json scene_solvers)
};

struct PlanScene {
  std::string name, suite;
  bool available = true;
  std::string reason;
  int dim = 0, n = 0;       // the tier's N (or the suite's fixed N)
  std::vector<int> ladder;  // N values run besides n (accuracy suites)
  bool has_exact = false;
};

struct PlannedRun {
  std::string scene, suite;
  SolverConfig config;
  int n = 0;
  int seed = -1;                   // >= 0: --set seed=K (particle solvers on several seeds)
  std::vector<std::string> roles;  // "tier" (the figures/tables run) and/or "ladder"; "images": the
                                   // largest N under the budget when the tier's N is over it
  bool snapshots = false;          // only tier runs keep snapshots (the figures read them)
  std::string dir;                 // relative to the sweep directory: <scene>/<label>/n<N>[_seed<k>]
  double cost = 0;                 // elements x N: relative cost for ordering (and the ETA off-calibration)
  double elements = 0;             // cells or particles at n (the cost model's input)
  int dim = 0;
  double checkpoint_every = 0;  // > 0: --checkpoint-every (simulated time), so --resume can restart
};

struct SweepPlan {
  std::string tier;
  std::vector<PlanConfig> configs;   // the report's columns, available or not
  std::vector<PlanScene> scenes;     // the report's rows
  std::vector<PlannedRun> runs;      // largest first (longest-processing-time order for --jobs)
  std::vector<std::string> skipped;  // (scene, configuration) pairs not run, with the reason
  nlohmann::json to_json() const;
};

// Throws ConfigError for unknown tiers, suites, scenes or solver options.
SweepPlan plan_sweep(const SweepOptions& opt, const SuitesFile& suites);

// Splits "a,b[c=1,d=2],e" at the commas outside brackets.
std::vector<std::string> split_labels(const std::string& s);

}  // namespace hb
