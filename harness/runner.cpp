#include "harness/runner.hpp"

#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "build_info.hpp"
#include "harness/atomic_file.hpp"
#include "harness/checkpoint_io.hpp"
#include "harness/metrics.hpp"
#include "harness/output_files.hpp"
#include "harness/paths.hpp"
#include "harness/registry.hpp"
#include "harness/run_checks.hpp"
#include "harness/run_dir.hpp"
#include "harness/snapshot_io.hpp"
#include "problems/json_text.hpp"
#include "problems/scene_loader.hpp"
#include "solvers/common/time_bins.hpp"
#include "solvers/cpu_clock.hpp"

namespace hb {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

double cpu_seconds() { return process_cpu_seconds(); }

double wall_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

long peak_rss_bytes() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss * 1024L;
}

std::string iso_now() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

json machine_info() {
  json m;
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  m["hostname"] = host;
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      m["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  m["hardware_threads"] = (long)sysconf(_SC_NPROCESSORS_ONLN);
  const char* omp = std::getenv("OMP_NUM_THREADS");
  m["omp_num_threads"] = omp ? omp : "";
  return m;
}

void put_snapshot(Checkpoint& c, const std::string& p, const Snapshot& s) {
  std::vector<double> x, v;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      x.push_back(s.x[i][a]);
      v.push_back(s.v[i][a]);
    }
  c.put(p + "x", x);
  c.put(p + "v", v);
  c.put(p + "volume", s.volume);
  c.put(p + "mass", s.mass);
  c.put(p + "rho", s.rho);
  c.put(p + "P", s.P);
  c.put(p + "u", s.u);
  c.put(p + "h", s.h);
  c.put_scalar(p + "time", s.time);
  c.put_int(p + "dim", s.dim);
}

Snapshot get_snapshot(const Checkpoint& c, const std::string& p) {
  Snapshot s;
  const auto& x = c.reals(p + "x");
  s.resize(x.size() / 3);
  const auto& v = c.reals(p + "v");
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      s.x[i][a] = x[3 * i + a];
      s.v[i][a] = v[3 * i + a];
    }
    s.id[i] = i;
  }
  s.volume = c.reals(p + "volume");
  s.mass = c.reals(p + "mass");
  s.rho = c.reals(p + "rho");
  s.P = c.reals(p + "P");
  s.u = c.reals(p + "u");
  s.h = c.reals(p + "h");
  s.time = c.scalar(p + "time");
  s.dim = (int)c.integer(p + "dim");
  return s;
}

// On a terminal, one line rewritten in place; elsewhere (a batch job's log, a pipe) a plain line
// every 30 s and, with --log-every K, every K steps, as Athena++'s cycle lines, so a cluster job's
// log shows where the run is without waiting for its end.
class Progress {
 public:
  Progress(bool on, std::int64_t every)
      : tty_(on && isatty(STDERR_FILENO)), log_(on && !tty_), every_(every), last_log_(wall_seconds()) {}
  void update(double t, double t_end, std::int64_t step, double dt, double elapsed, std::int64_t updates) {
    if (!tty_ && !log_) return;
    const double now = wall_seconds();
    const double eta = t > 0 ? elapsed * (t_end - t) / t : 0;
    if (tty_) {
      if (now - last_ < 0.2) return;
      last_ = now;
      std::fprintf(stderr, "\r  t = %-10.5g / %-8.4g  step %-8lld  dt = %-10.3e  ETA %6.0f s   ", t, t_end,
                   (long long)step, dt, eta);
      return;
    }
    if (!((every_ > 0 && step % every_ == 0) || now - last_log_ >= 30)) return;
    last_log_ = now;
    std::fprintf(stderr, "step %lld  t = %.6g / %.6g  dt = %.4e  %.4g updates/s  elapsed %.0f s  ETA %.0f s\n",
                 (long long)step, t, t_end, dt, elapsed > 0 ? updates / elapsed : 0.0, elapsed, eta);
    std::fflush(stderr);
  }
  bool active() const { return tty_ || log_; }
  void done() {
    if (tty_) std::fprintf(stderr, "\r%80s\r", "");
  }

 private:
  bool tty_, log_;
  std::int64_t every_;
  double last_ = 0, last_log_ = 0;
};

}  // namespace

json parse_opts(const std::vector<std::string>& opts) {
  json j = json::object();
  for (auto& o : opts) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("command line", "opt", "expected key=value, got '" + o + "'");
    const std::string k = o.substr(0, eq), v = o.substr(eq + 1);
    if (!valid_utf8(o)) throw ConfigError("command line", "opt", "a UTF-8 key=value");
    j[k] = parse_value_text(v, "command line", "opt " + k);
  }
  return j;
}

namespace {

volatile std::sig_atomic_t g_interrupt = 0;

const char* signal_name(int sig) {
  switch (sig) {
    case SIGTERM:
      return "SIGTERM";
    case SIGUSR1:
      return "SIGUSR1";
    case SIGINT:
      return "SIGINT";
    default:
      return "signal";
  }
}

}  // namespace

void request_interrupt(int signal) noexcept { g_interrupt = signal; }

RunResult run(const RunRequest& req) {
  const double wall0 = wall_seconds();
  if (req.threads > 0) omp_set_num_threads(req.threads);
  // ---- everything that can be wrong with the input is checked before anything is written ----
  Scene scene;
  json given_opts = parse_opts(req.opts);
  std::string solver_name = req.solver;
  Checkpoint restart_cp;
  if (!req.restart.empty()) {
    restart_cp = read_checkpoint(req.restart);
    const json ckpt_scene = parse_json_text(restart_cp.string("harness/scene"), req.restart, "harness/scene");
    if (!ckpt_scene.is_object()) throw ConfigError(req.restart, "harness/scene", "a scene object");
    solver_name = restart_cp.string("harness/solver");
    given_opts = parse_json_text(restart_cp.string("harness/options"), req.restart, "harness/options");
    if (!given_opts.is_object()) throw ConfigError(req.restart, "harness/options", "an options object");
    const json eff = checked_restart_scene(req, restart_cp, ckpt_scene, solver_name, given_opts);
    scene = parse_scene(eff, req.restart, restart_cp.string("harness/tier"), (int)restart_cp.integer("harness/n"));
    // The tier the run started in, which its own checkpoints must record again: without it a run
    // restarted twice is re-read as the quick tier (KHI: t_end 2.1 instead of 8.4) and "completes" at
    // once.
    scene.tier = restart_cp.string("harness/tier");
  } else {
    if (solver_name.empty()) {
      std::string names;
      for (auto& s : solver_registry()) names += (names.empty() ? "" : ", ") + s.name;
      throw ConfigError("command line", "solver", "--solver NAME, one of " + names);
    }
    const std::string tier = req.tier.empty() ? "quick" : req.tier;
    SceneRequest sr{req.scene, problems_dir(), tier, req.n, req.sets};
    scene = load_scene(sr);
    scene.tier = tier;
  }
  validate_metrics(scene);
  const SolverInfo& info = find_solver(solver_name);
  // Effects the solver does not implement are a clear error, never a silent skip.
  check_effects_supported(scene, info);
  const SolverOptions opts = SolverOptions::resolve(info.options, given_opts);
  if (req.dry_run) {
    RunResult r;
    r.status = "validated";
    r.results = {{"status", "validated"},
                 {"scene", scene.name},
                 {"solver", info.name},
                 {"label", opts.label(info.name)},
                 {"n", scene.n},
                 {"options", opts.all()},
                 {"scene_effective", scene.effective}};
    return r;
  }
  check_memory(scene);
  // The run directory is this run's alone: locked, and not holding another run's files.
  RunDirLock lock;
  if (!req.out_dir.empty()) {
    lock = RunDirLock(req.out_dir);
    remove_stale_temporaries(req.out_dir);
    std::vector<std::string> theirs = run_files_in(req.out_dir);
    std::error_code ec;
    const bool continues_here =
        !req.restart.empty() &&
        fs::equivalent(fs::path(req.restart).parent_path().empty() ? "." : fs::path(req.restart).parent_path(),
                       req.out_dir, ec);
    if (!theirs.empty() && !continues_here) {
      if (!req.replace) {
        std::string list;
        for (auto& f : theirs) list += (list.empty() ? "" : ", ") + f;
        throw ConfigError("command line", "out",
                          "a directory of this run's own; " + req.out_dir + " holds another run's files (" + list +
                              "): choose another --out, add --replace to remove them, or --restart " +
                              (fs::path(req.out_dir) / "checkpoint.h5").string() + " to continue that run");
      }
      for (auto& f : theirs) {
        const fs::path p = fs::path(req.out_dir) / f;
        if (!req.restart.empty() && fs::equivalent(p, req.restart, ec)) continue;  // the one being continued
        fs::remove(p, ec);
        if (ec) throw IoError("cannot remove " + p.string() + " (--replace): " + ec.message());
      }
    }
  }
  RunResult res;
  json& R = res.results;
  R["schema"] = "hydrobench.results/1";
  R["scene"] = scene.name;
  R["parent"] = scene.parent;
  R["solver"] = info.name;
  R["label"] = opts.label(info.name);
  R["options"] = opts.all();
  R["options_non_default"] = opts.non_default();
  R["tier"] = scene.tier;
  R["n"] = scene.n;
  R["dimension"] = scene.dim;
  R["seed"] = scene.seed;
  R["effects"] = json::array();
  R["scene_effective"] = scene.effective;
  R["started"] = iso_now();
  R["build"] = {{"version", build::version},
                {"git_commit", build::git_commit},
                {"compiler", build::compiler},
                {"flags", build::cxx_flags},
                {"build_type", build::build_type}};
  R["machine"] = machine_info();
  R["outputs"] = json::array();
  R["outputs_beyond_t_end"] = scene.outputs_beyond_t_end;

  auto solver = info.make();
  const auto exact = scene.initial->exact(scene);
  Snapshot initial;
  std::size_t next_out = 0;
  double cpu_solver = 0, cpu_init = 0, cpu_metrics = 0, cpu_io = 0, prior_wall = 0;
  std::string status = "completed", error;
  json failure = nullptr;
  const double cpu0 = cpu_seconds();
  Progress progress(req.progress, req.log_every);
  std::int64_t steps_this_run = 0;
  double next_checkpoint = req.checkpoint_every > 0 ? req.checkpoint_every : 1e300;
  const std::string ckpt_path = req.out_dir.empty() ? "" : (fs::path(req.out_dir) / "checkpoint.h5").string();

  auto write_ckpt = [&]() {
    if (ckpt_path.empty()) return;
    const double c0 = cpu_seconds();
    Checkpoint cp;
    solver->save(cp);
    cp.put_string("harness/scene", scene.effective.dump());
    cp.put_string("harness/tier", scene.tier);
    cp.put_int("harness/n", scene.n);
    cp.put_string("harness/solver", info.name);
    cp.put_string("harness/options", opts.non_default().dump());
    cp.put_int("harness/next_output", (std::int64_t)next_out);
    cp.put_string("harness/outputs", R["outputs"].dump());
    cp.put_scalar("harness/cpu_solver", cpu_solver);
    cp.put_scalar("harness/wall", prior_wall + wall_seconds() - wall0);
    put_snapshot(cp, "harness/initial/", initial);
    write_checkpoint(ckpt_path, cp);
    cpu_io += cpu_seconds() - c0;
  };

  try {
    double c0 = cpu_seconds();
    if (!req.restart.empty()) {
      solver->init_for_restart(scene, opts);
      solver->load(restart_cp);
      initial = get_snapshot(restart_cp, "harness/initial/");
      R["outputs"] = parse_json_text(restart_cp.string("harness/outputs"), req.restart, "harness/outputs");
      if (!R["outputs"].is_array()) throw ConfigError(req.restart, "harness/outputs", "an array of outputs");
      next_out = continued_outputs(scene, R["outputs"], solver->time(), req.restart);
      cpu_solver = restart_cp.scalar("harness/cpu_solver");
      prior_wall = restart_cp.scalar("harness/wall");
      R["restarted_from"] = req.restart;
      while (next_checkpoint <= solver->time()) next_checkpoint += req.checkpoint_every;
    } else {
      solver->init(scene, opts);
      initial = solver->view();
    }
    cpu_init = cpu_seconds() - c0;

    bool stop = false;
    auto stop_reason = [&]() -> std::string {
      if (g_interrupt) return signal_name(g_interrupt);
      return req.max_steps > 0 && steps_this_run >= req.max_steps ? "max_steps" : "walltime";
    };
    while (next_out < scene.outputs.size() && !stop) {
      const double t_out = scene.outputs[next_out];
      // The process CPU clock costs ~1.6 us a call here: read it per output interval and around
      // checkpoints, not per step.
      c0 = cpu_seconds();
      while (solver->time() < t_out) {
        // Checkpoints never shorten a step: a run with checkpoints takes the same steps as one without.
        solver->advance(t_out);
        ++steps_this_run;
        if (progress.active()) {  // stats() builds maps: not for runs that show no progress
          const StepStats ps = solver->stats();
          progress.update(solver->time(), scene.t_end, ps.steps, ps.last_dt, wall_seconds() - wall0,
                          ps.element_updates);
        }
        if (solver->time() >= next_checkpoint && solver->time() < t_out) {
          cpu_solver += cpu_seconds() - c0;
          write_ckpt();
          c0 = cpu_seconds();
          while (next_checkpoint <= solver->time()) next_checkpoint += req.checkpoint_every;
        }
        if ((req.walltime > 0 && wall_seconds() - wall0 > 0.9 * req.walltime) ||
            (req.max_steps > 0 && steps_this_run >= req.max_steps) || g_interrupt) {
          stop = true;
          break;
        }
      }
      cpu_solver += cpu_seconds() - c0;
      if (stop && solver->time() < t_out) {
        status = "interrupted";
        res.signal = g_interrupt;
        R["interrupted_by"] = stop_reason();
        write_ckpt();
        break;
      }

      // ---- output ----
      c0 = cpu_seconds();
      Snapshot snap = solver->view();
      MetricContext ctx{scene, snap, initial, exact.get(), solver->time()};
      json o;
      o["time"] = solver->time();
      {
        const StepStats ost = solver->stats();
        o["step"] = ost.steps;
        // individual time steps: the bins the interval ended with, and the speed-up they imply
        if (!ost.time_bins.empty()) {
          o["time_bins"] = ost.time_bins;
          o["ideal_speedup"] = ideal_speedup(ost.time_bins);
        }
      }
      json metric_errors = json::object();
      o["metrics"] = evaluate_metrics(ctx, &metric_errors);
      if (!metric_errors.empty()) o["metric_errors"] = metric_errors;
      cpu_metrics += cpu_seconds() - c0;
      if (!req.out_dir.empty() && req.snapshots) {
        c0 = cpu_seconds();
        const json params = {{"scene", scene.effective}, {"solver", info.name}, {"options", opts.all()}};
        write_output_files(req.out_dir, next_out, snap, scene, info.name, params, solver->stats().steps, R["outputs"],
                           o);
        cpu_io += cpu_seconds() - c0;
      }
      R["outputs"].push_back(o);
      if (req.keep_snapshots_in_memory) res.snapshots.push_back(std::move(snap));
      ++next_out;
      if (stop && next_out < scene.outputs.size()) {
        // The limit or the signal came in the step that reached this output: it is written, the
        // run stops here, "interrupted" (not "completed" with the later outputs missing).
        status = "interrupted";
        res.signal = g_interrupt;
        R["interrupted_by"] = stop_reason();
        write_ckpt();
        break;
      }
      if (req.checkpoint_every > 0 && next_out < scene.outputs.size()) write_ckpt();
    }
  } catch (const NumericalFailure& f) {
    status = "failed";
    error = f.what();
    const auto& i = f.info();
    failure = {{"step", i.step},         {"time", i.time},         {"element", i.element},
               {"position", i.position}, {"quantity", i.quantity}, {"value", i.value}};
  }
  progress.done();

  const StepStats st = solver->stats();
  R["status"] = status;
  R["error"] = error;
  R["failure"] = failure;
  R["steps"] = st.steps;
  R["element_updates"] = st.element_updates;
  R["elements"] = initial.size();
  R["cpu_seconds"] = cpu_solver;
  R["cpu_seconds_init"] = cpu_init;  // IC sampling and set-up, not counted in updates per CPU second
  R["cpu_seconds_total"] = cpu_seconds() - cpu0;
  R["wall_seconds"] = prior_wall + wall_seconds() - wall0;
  R["updates_per_cpu_second"] = cpu_solver > 0 ? st.element_updates / cpu_solver : 0.0;
  R["peak_rss_bytes"] = peak_rss_bytes();
  R["solver_bytes"] = st.bytes;
  R["bytes_per_element"] = initial.size() ? double(st.bytes) / initial.size() : 0.0;
  json phases = st.phase_seconds;
  phases["metrics"] = cpu_metrics;
  phases["io"] = cpu_io;
  R["phase_seconds"] = phases;
  R["counters"] = st.counters;
  R["time_stepping"] = st.time_bins.empty() ? "global" : "individual";
  R["threads"] = omp_get_max_threads();  // the OpenMP threads the solver ran with (--threads, or OMP_NUM_THREADS)
  // Each effect's CPU seconds as the solver timed it (phase "effect:<name>"); hydro is the rest.
  double cpu_effects = 0;
  for (auto& e : scene.effects)
    if (e != "hydro" && st.phase_seconds.count("effect:" + e)) cpu_effects += st.phase_seconds.at("effect:" + e);
  for (auto& e : scene.effects) {
    const double sec = e == "hydro"
                           ? std::max(0.0, cpu_solver - cpu_effects)
                           : (st.phase_seconds.count("effect:" + e) ? st.phase_seconds.at("effect:" + e) : 0.0);
    R["effects"].push_back({{"name", e}, {"cpu_seconds", sec}});
  }
  json summary = R["outputs"].empty() ? json::object() : R["outputs"].back()["metrics"];
  evaluate_series_metrics(scene, R["outputs"], summary, reference_data_dir());
  R["summary"] = summary;
  res.status = status;
  if (!req.out_dir.empty()) write_file_atomic((fs::path(req.out_dir) / "results.json").string(), R.dump(1) + "\n");
  return res;
}

double metric(const RunResult& r, const std::string& name, double t) {
  const json& R = r.results;
  if (t < 0) {
    if (R.contains("summary") && R["summary"].contains(name) && R["summary"][name].is_number())
      return R["summary"][name].get<double>();
    return std::nan("");
  }
  const json* best = nullptr;
  double bd = 1e300;
  for (auto& o : R["outputs"]) {
    const double d = std::abs(o["time"].get<double>() - t);
    if (d < bd) {
      bd = d;
      best = &o;
    }
  }
  if (!best || !(*best)["metrics"].contains(name) || !(*best)["metrics"][name].is_number()) return std::nan("");
  return (*best)["metrics"][name].get<double>();
}

}  // namespace hb
