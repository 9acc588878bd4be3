#include "harness/sweep.hpp"

#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <ctime>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "build_info.hpp"
#include "harness/args.hpp"
#include "harness/atomic_file.hpp"
#include "harness/cost_model.hpp"
#include "problems/json_text.hpp"
#include "harness/run_dir.hpp"
#include "harness/run_pool.hpp"
#include "harness/spawn.hpp"
#include "harness/sweep_progress.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string utc_stamp(const char* fmt) {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, fmt, std::gmtime(&t));
  return buf;
}

json read_json_or_null(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return nullptr;
  try {
    return read_json_file(p.string());
  } catch (const ConfigError&) {
    return nullptr;
  }
}

std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

std::vector<std::string> child_args(const std::string& exe, const PlannedRun& r, const SweepOptions& opt,
                                    const std::string& walltime, const fs::path& dir, bool restart) {
  std::vector<std::string> a = {exe, "run"};
  if (restart) {
    a.insert(a.end(), {"--restart", (dir / "checkpoint.h5").string()});
  } else {
    // The run's directory is the sweep's: a fresh attempt replaces what an earlier one left.
    a.insert(a.end(),
             {r.scene, "--solver", r.config.solver, "--tier", opt.tier, "--n", std::to_string(r.n), "--replace"});
    for (auto& o : r.config.opts) a.insert(a.end(), {"--opt", o});
    for (auto& s : opt.sets) a.insert(a.end(), {"--set", s});
    if (r.seed >= 0) a.insert(a.end(), {"--set", "seed=" + std::to_string(r.seed)});
  }
  a.insert(a.end(), {"--out", dir.string(), "--quiet"});
  if (opt.threads > 0) a.insert(a.end(), {"--threads", std::to_string(opt.threads)});
  if (!r.snapshots) a.push_back("--no-snapshots");
  if (!walltime.empty()) a.insert(a.end(), {"--walltime", walltime});
  if (r.checkpoint_every > 0) {
    std::ostringstream every;
    every.precision(17);
    every << r.checkpoint_every;
    a.insert(a.end(), {"--checkpoint-every", every.str()});
  }
  return a;
}

// A run that left no results.json (bad input, crash, kill) still gets one, so every planned run is
// accounted for in the merge, the report and the regression guard.
json stub_results(const PlannedRun& r, const std::string& tier, const std::string& error) {
  return {{"schema", "hydrobench.results/1"},
          {"scene", r.scene},
          {"solver", r.config.solver},
          {"label", r.config.label},
          {"tier", tier},
          {"n", r.n},
          {"status", "failed"},
          {"error", error},
          {"failure", nullptr},
          {"harness_error", true},
          {"outputs", json::array()},
          {"summary", json::object()}};
}

// reports/latest -> DIR when DIR sits directly in a folder named "reports" (the default place);
// an --out elsewhere (tests, scratch) leaves the user's reports/latest alone.
void point_latest(const fs::path& out) {
  const fs::path abs = fs::absolute(out).lexically_normal();
  fs::path parent = abs.parent_path();
  if (abs.filename().empty()) parent = abs.parent_path().parent_path();
  if (parent.filename() != "reports") return;
  const fs::path link = parent / "latest";
  const fs::path tmp = parent / (".latest.tmp." + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove(tmp, ec);
  fs::create_directory_symlink(abs.filename().empty() ? abs.parent_path().filename() : abs.filename(), tmp, ec);
  if (!ec) fs::rename(tmp, link, ec);  // rename(2) replaces the old link atomically
}

// --resume into a directory that holds an earlier plan keeps that plan's runs, scenes and columns
// and adds the new ones, so a tier can also be swept piecewise (--scenes a,b then --scenes c,d)
// into one directory and one merged results.json.
json union_plans(const json& old, const json& now) {
  json u = old;
  auto add = [&](const char* list, const char* key) {
    if (!u.contains(list)) u[list] = json::array();
    for (auto& x : now[list]) {
      bool have = false;
      for (auto& y : u[list]) have = have || (key ? y.value(key, "") == x.value(key, "") : y == x);
      if (!have) u[list].push_back(x);
    }
  };
  add("configs", "label");
  add("scenes", "name");
  add("runs", "dir");
  add("skipped", nullptr);
  return u;
}

std::string describe(const PlannedRun& r) {
  return r.scene + " · " + r.config.label + " · N=" + std::to_string(r.n) +
         (r.seed >= 0 ? " seed " + std::to_string(r.seed) : "");
}

}  // namespace

json merge_sweep(const std::string& dir_s) {
  const fs::path dir(dir_s);
  const json plan = read_json_or_null(dir / "plan.json");
  if (plan.is_null()) throw ConfigError(dir_s, "plan.json", "not a sweep directory (no readable plan.json)");
  const json meta = read_json_or_null(dir / "sweep.json");
  json m;
  m["schema"] = "hydrobench.sweep/1";
  m["tier"] = plan["tier"];
  m["merged"] = utc_stamp("%Y-%m-%dT%H:%M:%SZ");
  m["sweep"] = meta.is_null() ? json::object() : meta;
  m["build"] = {{"version", build::version},
                {"git_commit", build::git_commit},
                {"compiler", build::compiler},
                {"flags", build::cxx_flags},
                {"build_type", build::build_type}};
  m["machine"] = json::object();
  m["configs"] = plan["configs"];
  m["scenes"] = plan["scenes"];
  m["skipped"] = plan["skipped"];
  m["runs"] = json::array();
  double cpu = 0;
  std::map<std::string, int> counts;
  for (const json& p : plan["runs"]) {
    json run = p;
    json R = read_json_or_null(dir / p["dir"].get<std::string>() / "results.json");
    if (R.is_null()) {
      run["status"] = "not_run";
    } else {
      R.erase("scene_effective");  // large, and in each run's own results.json for whoever needs it
      run["status"] = R.value("status", "failed");
      if (m["machine"].empty() && R.contains("machine")) m["machine"] = R["machine"];
      if (R.contains("build")) m["build"] = R["build"];  // the binary that ran, not the one merging
      cpu += R.value("cpu_seconds", 0.0);
      run["results"] = std::move(R);
    }
    // A run killed by a signal and started once more says so (see run_sweep).
    const json attempts = read_json_or_null(dir / p["dir"].get<std::string>() / "attempts.json");
    if (attempts.is_object()) run["retried_after"] = attempts.value("retried_after", "");
    ++counts[run["status"].get<std::string>()];
    m["runs"].push_back(std::move(run));
  }
  m["counts"] = counts;
  m["cpu_seconds"] = cpu;
  write_file_atomic((dir / "results.json").string(), m.dump(1) + "\n");
  return m;
}

namespace {
volatile int g_sweep_signal = 0;
}  // namespace

SweepSummary run_sweep(const SweepOptions& opt_in, std::ostream& log, RunPool* pool_in) {
  SweepOptions opt = opt_in;
  const SuitesFile suites = load_suites();
  const SweepPlan plan = plan_sweep(opt, suites);
  // the ETA's prices (a bad calibration file is refused here, before anything is written)
  const std::vector<double> price =
      run_prices(plan, load_calibration(opt.calibration.empty() ? default_calibration_path() : opt.calibration));
  if (opt.jobs < 1) throw ConfigError("command line", "jobs", "expected an integer >= 1");
  std::unique_ptr<RunPool> own_pool;
  if (!pool_in) own_pool = local_pool(opt.jobs);
  RunPool& pool = pool_in ? *pool_in : *own_pool;
  opt.jobs = pool.slots();  // MPI: one run per rank
  if (opt.out.empty()) opt.out = "reports/" + opt.tier + "-" + utc_stamp("%Y%m%d-%H%M%S");
  const std::string exe = opt.exe.empty() ? self_executable() : opt.exe;
  std::string walltime = opt.walltime;
  if (walltime.empty())
    if (auto it = suites.run_walltime.find(opt.tier); it != suites.run_walltime.end()) walltime = it->second;

  const fs::path out(opt.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError("cannot create " + opt.out + ": " + ec.message());
  // One sweep a directory: a second one would write stub results into runs the first is making.
  const RunDirLock lock(opt.out);
  json plan_json = plan.to_json();
  if (opt.resume) {
    const json old = read_json_or_null(out / "plan.json");
    if (old.is_object() && old.value("tier", "") == opt.tier) plan_json = union_plans(old, plan_json);
  }
  write_file_atomic((out / "plan.json").string(), plan_json.dump(1) + "\n");
  json meta = {{"tier", opt.tier},
               {"suite", opt.suite},
               {"scenes", opt.scenes},
               {"solvers", opt.solvers},
               {"jobs", opt.jobs},
               {"mpi_ranks", pool_in ? pool.slots() : 0},
               {"n", opt.n},
               {"sets", opt.sets},
               {"resume", opt.resume},
               {"run_walltime", walltime},
               {"suites_file", suites.path},
               {"started", utc_stamp("%Y-%m-%dT%H:%M:%SZ")}};
  // A resumed sweep keeps its first start time and adds up the wall time of its sessions.
  double earlier_wall = 0;
  if (opt.resume) {
    const json old = read_json_or_null(out / "sweep.json");
    if (old.is_object()) {
      meta["started"] = old.value("started", meta["started"].get<std::string>());
      earlier_wall = old.value("wall_seconds", 0.0);
      meta["sessions"] = old.value("sessions", 1) + 1;
    }
  }
  write_file_atomic((out / "sweep.json").string(), meta.dump(1) + "\n");

  SweepSummary sum;
  sum.out = opt.out;
  sum.total = int(plan.runs.size());
  std::map<std::string, double> cost_by_solver;
  for (std::size_t i = 0; i < plan.runs.size(); ++i) cost_by_solver[plan.runs[i].config.solver] += price[i];
  SweepProgress progress(sum.total, cost_by_solver, opt.jobs);
  if (!opt.quiet) {
    int unavailable = 0;
    for (auto& c : plan.configs) unavailable += !c.available;
    log << "sweep " << opt.tier << ": " << plan.runs.size() << " runs, " << plan.scenes.size() << " scenes x "
        << plan.configs.size() - unavailable << " configurations (" << unavailable << " not available), " << opt.jobs
        << " job(s)" << (opt.threads > 0 ? " x " + std::to_string(opt.threads) + " thread(s)" : "") << " -> " << opt.out
        << "\n";
  }

  // OpenMP solvers get one thread each unless the user says otherwise: CPU seconds then compare
  // across solvers, and J jobs on J cores do not oversubscribe.
  std::map<std::string, std::string> env;
  if (!std::getenv("OMP_NUM_THREADS")) env["OMP_NUM_THREADS"] = "1";

  std::size_t next = 0;
  std::deque<std::size_t> retry;   // runs killed by a signal, to start once more before new ones
  std::map<std::size_t, std::string> first_attempt;  // run -> how its first attempt ended
  auto account = [&](std::size_t i, const std::string& status, double cpu, bool calibrate) {
    const PlannedRun& r = plan.runs[i];
    if (status == "completed")
      ++sum.completed;
    else if (status == "interrupted")
      ++sum.interrupted;
    else
      ++sum.failed;
    sum.cpu_seconds += cpu;
    progress.finished(r.config.solver, price[i], cpu, calibrate);
    if (!opt.quiet) {
      char cpus[32];
      std::snprintf(cpus, sizeof cpus, "%.3g CPU s", cpu);
      log << progress.line(describe(r) + ": " + status +
                           (calibrate ? std::string(", ") + cpus : std::string(" (resumed)")))
          << std::endl;
    }
  };
  auto finish = [&](std::size_t i, const ChildExit& e) {
    const PlannedRun& r = plan.runs[i];
    const fs::path dir = out / r.dir;
    // Killed by a signal (the OOM killer, a node's trouble, an operator) and not by the sweep's own
    // notice: the run is not at fault, so it gets one more attempt, from its checkpoint if it has
    // one. A numerical failure (exit 3) is a result and is not retried.
    if (e.signal != 0 && !g_sweep_signal && !first_attempt.count(i)) {
      first_attempt[i] = e.describe();
      write_file_atomic((dir / "attempts.json").string(),
                        json{{"retried_after", e.describe()}, {"log", last_line(dir / "log.txt")}}.dump(1) + "\n");
      retry.push_back(i);
      if (!opt.quiet) log << describe(r) << ": " << e.describe() << "; starting it once more" << std::endl;
      return;
    }
    json R = read_json_or_null(dir / "results.json");
    // A results.json from before this attempt (resume of an interrupted run) does not count unless
    // the child wrote it: exit codes 0, 3 and 5 (a signal: checkpoint written) are the runner's own.
    if (R.is_null() || (e.exit_code != 0 && e.exit_code != 3 && e.exit_code != 5)) {
      std::string why =
          e.describe() + (last_line(dir / "log.txt").empty() ? "" : ": " + last_line(dir / "log.txt"));
      if (first_attempt.count(i)) why += " (second attempt; the first: " + first_attempt[i] + ")";
      R = stub_results(r, opt.tier, why);
      write_file_atomic((dir / "results.json").string(), R.dump(1) + "\n");
    }
    account(i, R.value("status", "failed"), R.value("cpu_seconds", 0.0), true);
  };
  // Starts run i: from its checkpoint when resuming an unfinished run (or retrying a killed one).
  auto launch = [&](std::size_t i, bool retrying) {
    const PlannedRun& r = plan.runs[i];
    const fs::path dir = out / r.dir;
    fs::create_directories(dir, ec);
    bool restart = false;
    if (opt.resume && !retrying) {
      const json R = read_json_or_null(dir / "results.json");
      const std::string st = R.is_null() ? "" : R.value("status", "");
      if (st == "completed" || st == "failed") {
        ++sum.resumed;
        account(i, st, R.value("cpu_seconds", 0.0), false);
        return;
      }
      // "interrupted": the run's wall-time limit; no results.json at all: the sweep itself was
      // killed (machine, session) while the run was going. Either way its checkpoint goes on.
      restart = (st == "interrupted" || st.empty()) && fs::exists(dir / "checkpoint.h5");
    }
    if (retrying) restart = fs::exists(dir / "checkpoint.h5");
    if (!retrying) fs::remove(dir / "attempts.json", ec);
    fs::remove(dir / "log.txt", ec);
    try {
      pool.start(i, {child_args(exe, r, opt, walltime, dir, restart), (dir / "log.txt").string(), env});
    } catch (const std::exception& e) {
      const json R = stub_results(r, opt.tier, e.what());
      write_file_atomic((dir / "results.json").string(), R.dump(1) + "\n");
      account(i, "failed", 0, false);
    }
  };

  // SIGTERM / SIGUSR1 / SIGINT (a batch scheduler's notice): no new runs; the signal goes on to
  // the running ones, which checkpoint and end "interrupted"; the sweep then merges what it has
  // and ends with exit 5, for `--resume` to carry on.
  g_sweep_signal = 0;
  struct sigaction sa {
  }, old_term{}, old_usr1{}, old_int{};
  sa.sa_handler = [](int sig) { g_sweep_signal = sig; };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, &old_term);
  sigaction(SIGUSR1, &sa, &old_usr1);
  sigaction(SIGINT, &sa, &old_int);
  bool forwarded = false;
  auto more = [&] { return (next < plan.runs.size() || !retry.empty()) && !g_sweep_signal; };
  while (more() || pool.busy() > 0) {
    if (g_sweep_signal && !forwarded) {
      pool.forward(g_sweep_signal);
      forwarded = true;
    }
    while (more() && pool.busy() < pool.slots()) {
      if (!retry.empty()) {
        const std::size_t i = retry.front();
        retry.pop_front();
        launch(i, true);
      } else {
        launch(next++, false);
      }
    }
    if (pool.busy() == 0) continue;
    const auto ended = pool.wait(forwarded ? nullptr : &g_sweep_signal);
    if (ended) finish(ended->tag, ended->exit);
  }

  sigaction(SIGTERM, &old_term, nullptr);
  sigaction(SIGUSR1, &old_usr1, nullptr);
  sigaction(SIGINT, &old_int, nullptr);
  sum.signal = g_sweep_signal;
  if (sum.signal && !opt.quiet)
    log << "sweep interrupted by signal " << sum.signal << ": " << plan.runs.size() - next + retry.size()
        << " run(s) not started; continue with --resume\n";
  sum.wall_seconds = progress.elapsed();
  meta["finished"] = utc_stamp("%Y-%m-%dT%H:%M:%SZ");
  meta["wall_seconds"] = earlier_wall + sum.wall_seconds;
  write_file_atomic((out / "sweep.json").string(), meta.dump(1) + "\n");
  const json merged = merge_sweep(opt.out);
  // The cost model refreshed from this sweep's finished runs: `sweep --dry-run --calibration
  // DIR/calibration.json` predicts from them (harness/cost_model.hpp).
  write_file_atomic((out / "calibration.json").string(), CostModel::from_results(merged).to_json().dump(1) + "\n");
  point_latest(out);
  return sum;
}

}  // namespace hb
