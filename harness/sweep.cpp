#include "harness/sweep.hpp"

#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <ctime>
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

SweepSummary run_sweep(const SweepOptions& opt_in, std::ostream& log) {
  SweepOptions opt = opt_in;
  const SuitesFile suites = load_suites();
  const SweepPlan plan = plan_sweep(opt, suites);
  if (opt.jobs < 1) throw ConfigError("command line", "jobs", "expected an integer >= 1");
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
  for (auto& r : plan.runs) cost_by_solver[r.config.solver] += r.cost;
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

  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  auto account = [&](std::size_t i, const std::string& status, double cpu, bool calibrate) {
    const PlannedRun& r = plan.runs[i];
    if (status == "completed")
      ++sum.completed;
    else if (status == "interrupted")
      ++sum.interrupted;
    else
      ++sum.failed;
    sum.cpu_seconds += cpu;
    progress.finished(r.config.solver, r.cost, cpu, calibrate);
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
    json R = read_json_or_null(dir / "results.json");
    // A results.json from before this attempt (resume of an interrupted run) does not count unless
    // the child wrote it: exit codes 0, 3 and 5 (a signal: checkpoint written) are the runner's own.
    if (R.is_null() || (e.exit_code != 0 && e.exit_code != 3 && e.exit_code != 5)) {
      const std::string why =
          e.describe() + (last_line(dir / "log.txt").empty() ? "" : ": " + last_line(dir / "log.txt"));
      R = stub_results(r, opt.tier, why);
      write_file_atomic((dir / "results.json").string(), R.dump(1) + "\n");
    }
    account(i, R.value("status", "failed"), R.value("cpu_seconds", 0.0), true);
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
  while ((next < plan.runs.size() && !g_sweep_signal) || !running.empty()) {
    if (g_sweep_signal && !forwarded) {
      for (auto& [pid, i] : running) ::kill(pid, g_sweep_signal);
      forwarded = true;
    }
    while (next < plan.runs.size() && int(running.size()) < opt.jobs && !g_sweep_signal) {
      const std::size_t i = next++;
      const PlannedRun& r = plan.runs[i];
      const fs::path dir = out / r.dir;
      fs::create_directories(dir, ec);
      bool restart = false;
      if (opt.resume) {
        const json R = read_json_or_null(dir / "results.json");
        const std::string st = R.is_null() ? "" : R.value("status", "");
        if (st == "completed" || st == "failed") {
          ++sum.resumed;
          account(i, st, R.value("cpu_seconds", 0.0), false);
          continue;
        }
        // "interrupted": the run's wall-time limit; no results.json at all: the sweep itself was
        // killed (machine, session) while the run was going. Either way its checkpoint goes on.
        restart = (st == "interrupted" || st.empty()) && fs::exists(dir / "checkpoint.h5");
      }
      fs::remove(dir / "log.txt", ec);
      try {
        const pid_t pid =
            spawn_process(child_args(exe, r, opt, walltime, dir, restart), (dir / "log.txt").string(), env);
        running[pid] = i;
      } catch (const std::exception& e) {
        const json R = stub_results(r, opt.tier, e.what());
        write_file_atomic((dir / "results.json").string(), R.dump(1) + "\n");
        account(i, "failed", 0, false);
      }
    }
    if (running.empty()) continue;
    const ChildExit e = wait_any_child(&g_sweep_signal);
    if (e.pid < 0) continue;  // a signal: forward it above
    auto it = running.find(e.pid);
    if (it == running.end()) continue;  // not one of ours
    const std::size_t i = it->second;
    running.erase(it);
    finish(i, e);
  }

  sigaction(SIGTERM, &old_term, nullptr);
  sigaction(SIGUSR1, &old_usr1, nullptr);
  sigaction(SIGINT, &old_int, nullptr);
  sum.signal = g_sweep_signal;
  if (sum.signal && !opt.quiet)
    log << "sweep interrupted by signal " << sum.signal << ": " << plan.runs.size() - next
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

namespace {

std::vector<int> parse_int_list(const std::string& flag, const std::string& v) {
  std::vector<int> out;
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    try {
      std::size_t pos = 0;
      const int n = std::stoi(item, &pos);
      if (pos != item.size() || n < 1) throw 1;
      out.push_back(n);
    } catch (...) {
      throw ConfigError("command line", flag, "expected comma-separated integers >= 1, got '" + v + "'");
    }
  }
  return out;
}

int parse_positive(const std::string& flag, const std::string& v) {
  const auto l = parse_int_list(flag, v);
  if (l.size() != 1) throw ConfigError("command line", flag, "expected one integer >= 1, got '" + v + "'");
  return l[0];
}

}  // namespace

namespace {
std::string fmt_seconds(double x) {
  char b[32];
  std::snprintf(b, sizeof b, x < 10 ? "%.2f" : "%.0f", x);
  return b;
}
}  // namespace

int sweep_cli(const std::vector<std::string>& a) {
  using K = FlagSpec::Kind;
  const Args args(a,
                  {{"--tier"},
                   {"--scenes"},
                   {"--solvers"},
                   {"--suite"},
                   {"--jobs", K::value, "-j"},
                   {"--out"},
                   {"--resume", K::boolean},
                   {"--n"},
                   {"--ladder"},
                   {"--set", K::repeated},
                   {"--exe"},
                   {"--walltime"},
                   {"--seeds"},
                   {"--checkpoints"},
                   {"--threads"},
                   {"--quiet", K::boolean},
                   {"--dry-run", K::boolean},
                   {"--calibration"}},
                  0, "see hydrobench sweep --help");
  SweepOptions opt;
  if (auto v = args.get("--tier")) opt.tier = *v;
  if (auto v = args.get("--scenes")) opt.scenes = split_labels(*v);
  if (auto v = args.get("--solvers")) opt.solvers = split_labels(*v);
  if (auto v = args.get("--suite")) opt.suite = *v;
  if (auto v = args.get("--jobs")) opt.jobs = parse_positive("jobs", *v);
  if (auto v = args.get("--out")) opt.out = *v;
  opt.resume = args.has("--resume");
  if (auto v = args.get("--n")) opt.n = parse_positive("n", *v);
  if (auto v = args.get("--ladder")) {
    opt.ladder_override = true;
    opt.ladder = parse_int_list("ladder", *v);
  }
  opt.sets = args.all("--set");
  if (auto v = args.get("--exe")) opt.exe = *v;
  if (auto v = args.get("--walltime")) opt.walltime = *v;
  if (auto v = args.get("--seeds")) {
    opt.seeds.clear();
    for (int k : parse_int_list("seeds", *v)) opt.seeds.push_back(k);
  }
  if (auto v = args.get("--checkpoints")) opt.checkpoints = *v == "0" ? 0 : parse_positive("checkpoints", *v);
  opt.quiet = args.has("--quiet");
  if (auto v = args.get("--threads")) opt.threads = parse_positive("threads", *v);
  const bool dry_run = args.has("--dry-run");
  if (dry_run) {
    // The plan only: what would run (largest first, with its relative cost) and what is skipped.
    // With the cost model's calibration (harness/cost_model.hpp): each run's CPU s and memory, the
    // total, and the wall time on the jobs x threads asked for.
    const SweepPlan plan = plan_sweep(opt, load_suites());
    const std::string cal_path = args.get("--calibration").value_or(default_calibration_path());
    const CostModel model = load_calibration(cal_path);
    std::vector<double> cpu;
    double total = 0, peak = 0;
    int unknown = 0;
    for (auto& r : plan.runs) {
      const CostPrediction p = model.predict(r.scene, r.config.label, r.dim, r.n, r.elements);
      std::cout << r.dir << "  cost " << r.cost;
      if (std::isfinite(p.cpu)) {
        std::cout << "  predicted " << fmt_seconds(p.cpu) << " CPU s";
        if (std::isfinite(p.rss)) std::cout << ", " << fmt_seconds(p.rss / 1048576.0) << " MB";
        std::cout << " (" << p.how << ")";
        cpu.push_back(p.cpu);
        total += p.cpu;
        if (std::isfinite(p.rss)) peak = std::max(peak, p.rss);
      } else {
        ++unknown;
      }
      std::cout << "\n";
    }
    for (auto& x : plan.skipped) std::cout << "skipped: " << x << "\n";
    for (auto& c : plan.configs)
      if (!c.available) std::cout << "not available: " << c.config.label << ": " << c.reason << "\n";
    std::cout << plan.runs.size() << " runs planned\n";
    if (!model.samples().empty()) {
      const int threads = std::max(1, opt.threads);
      std::cout << "predicted (" << cal_path << ", " << model.samples().size()
                << " calibration runs): " << fmt_seconds(total) << " CPU s in all, largest run "
                << fmt_seconds(peak / 1048576.0) << " MB, wall "
                << SweepProgress::clock(predicted_wall(cpu, opt.jobs, threads)) << " on " << opt.jobs << " job(s) x "
                << threads << " thread(s)";
      if (unknown) std::cout << "; " << unknown << " run(s) without a calibration (not counted)";
      std::cout << "\n";
    }
    return 0;
  }
  const SweepSummary s = run_sweep(opt, std::cerr);
  std::cout << "sweep: " << s.total << " runs (" << s.completed << " completed, " << s.failed << " failed, "
            << s.interrupted << " interrupted; " << s.resumed << " kept from before) in "
            << SweepProgress::clock(s.wall_seconds) << " wall, " << s.cpu_seconds << " CPU s\n"
            << "results: " << s.out << "/results.json\n";
  return s.signal ? 5 : 0;
}

}  // namespace hb
