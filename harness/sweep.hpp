// `hydrobench sweep`: runs a SweepPlan (harness/sweep_plan.hpp) as separate `hydrobench run`
// processes (harness/spawn.hpp), up to --jobs at a time, into
//   DIR/<scene>/<label>/n<N>[_seed<k>]/{results.json, log.txt, snapshot_NNN.h5}
// then merges every run into DIR/results.json and points reports/latest at DIR.
// A run that fails numerically, exits with an error or is killed is recorded with its error and
// the sweep goes on: a failure is a finding, not a reason to stop. --resume skips runs whose
// results.json says completed or failed and continues interrupted ones from their checkpoint; into a
// directory with an earlier plan it adds to that plan (a tier can be swept piecewise).
#pragma once
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/sweep_plan.hpp"

namespace hb {

struct SweepSummary {
  std::string out;
  int total = 0, completed = 0, failed = 0, interrupted = 0, resumed = 0;
  double wall_seconds = 0, cpu_seconds = 0;
  int signal = 0;  // the signal that stopped the sweep early (exit 5), 0 if none
};

class RunPool;

// Plans, runs and merges. Throws ConfigError for bad options (nothing is run or written). The runs
// go to `pool` (harness/run_pool.hpp; the MPI ranks under mpirun), or to --jobs local processes.
// A run killed by a signal that was not the sweep's own is started once more (from its checkpoint
// if it has one) and the merge records "retried_after"; a second kill is recorded as failed.
SweepSummary run_sweep(const SweepOptions& opt, std::ostream& progress, RunPool* pool = nullptr);

// DIR/results.json from DIR/plan.json and every run's results.json (the sweep calls this at the end;
// it is also safe to call on a half-finished sweep). Returns what it wrote.
nlohmann::json merge_sweep(const std::string& dir);

// `hydrobench sweep ...` (exit 0 when the sweep ran, whatever the runs' outcome; 2 bad input;
// 4 its directory is another sweep's; 5 stopped by SIGTERM / SIGUSR1 / SIGINT, --resume goes on).
int sweep_cli(const std::vector<std::string>& args);

// `hydrobench sweep ... --dry-run` (harness/sweep_dry_run.cpp): the plan priced by the cost model of
// the calibration at `calibration`; with opt.out an existing sweep, its finished runs measured.
int sweep_dry_run(const SweepOptions& opt, const std::string& calibration);

class CostModel;
// Each planned run's price in the calibration's CPU s, for the sweep's ETA: the cost model's
// prediction where it has one; else the run's elements x N priced at its solver's ratio of
// prediction to elements x N over the plan's predicted runs (the plan's, if the solver has none;
// elements x N itself with no calibration at all). The progress line measures the machine's speed
// against these as runs finish, so the ETA is in this machine's seconds.
std::vector<double> run_prices(const SweepPlan& plan, const CostModel& model);

}  // namespace hb
