// Runs one (scene, solver, options) to its end time: the one-way data flow of DESIGN.md.
// Used by the CLI (`hydrobench run`), by the sweep, and directly by the tests.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "problems/scene.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

struct RunRequest {
  std::string scene;              // name in problems/ or a path to a .json file
  std::string solver;             // required for a new run; with `restart`, "" or the checkpoint's
  std::string tier;               // "" = quick (a new run) or the checkpoint's (a restart)
  int n = 0;                      // > 0 overrides the tier's resolution
  std::vector<std::string> sets;  // "key.path=value" scene overrides
  std::vector<std::string> opts;  // "key=value" solver options
  std::string out_dir;            // "" = write nothing to disk
  bool snapshots = true;          // HDF5 snapshot at each output time (when out_dir is set)
  double checkpoint_every = 0;    // simulated time between checkpoints; 0 = none
  std::string restart;            // checkpoint file to continue from
  bool replace = false;           // out_dir may hold another run's files: remove them first
  double walltime = 0;            // seconds; before the limit: clean checkpoint, status "interrupted"
  bool progress = false;          // a progress line on a terminal; plain log lines otherwise
  std::int64_t log_every = 0;     // > 0: a log line every this many steps (besides every 30 s), off a terminal
  int threads = 0;                // OpenMP threads; 0 = OpenMP's default (OMP_NUM_THREADS or every core)
  bool keep_snapshots_in_memory = false;
  std::int64_t max_steps = 0;  // > 0: stop after this many steps (tests: "500 steps")
  bool dry_run = false;        // validate scene, solver and options, then stop (nothing written)
};

// Exit status of `hydrobench` (README "Exit status").
enum ExitCode : int {
  kExitOk = 0,           // done, or interrupted by --walltime / --max-steps with a checkpoint
  kExitCheckFailed = 1,  // `check`: a metric worse than its tolerance
  kExitBadInput = 2,     // ConfigError: file, key path, what was expected; nothing written
  kExitNumerical = 3,    // NumericalFailure: recorded in results.json as "failed"
  kExitIo = 4,           // IoError: disk full, unwritable or locked directory, not enough memory
  kExitSignal = 5,       // SIGTERM / SIGUSR1 / SIGINT: checkpoint written, status "interrupted"
};

struct RunResult {
  nlohmann::json results;           // exactly what results.json holds
  std::string status;               // "completed", "failed", "interrupted"
  std::vector<Snapshot> snapshots;  // at output times, if keep_snapshots_in_memory
  int signal = 0;                   // the signal that interrupted the run, 0 if none
  int exit_code() const { return status == "failed" ? kExitNumerical : signal ? kExitSignal : kExitOk; }
};

// Asks a running run() to stop after its current step, write its checkpoint and end as
// "interrupted" (what batch schedulers' SIGTERM / SIGUSR1 before the wall-clock limit mean).
// Async-signal-safe: the CLI calls it from its signal handler.
void request_interrupt(int signal) noexcept;

// Throws ConfigError for bad input (before anything is written). Numerical failures are caught and
// recorded (status "failed", exit code 3).
RunResult run(const RunRequest& req);

// "key=value" solver options (RunRequest::opts, the CLI's --opt) as the JSON object SolverOptions
// resolves: a value that parses as JSON keeps its type, anything else is a string.
nlohmann::json parse_opts(const std::vector<std::string>& opts);

// Metric value at the output nearest `t` (or the last output if t < 0); NaN if absent.
double metric(const RunResult& r, const std::string& name, double t = -1);

}  // namespace hb
