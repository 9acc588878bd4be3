// The hydrobench command line: run, list, reference (and, as they land, sweep, report, check).
// Exit status: runner.hpp ExitCode (0 ok, 1 check failed, 2 bad input, 3 numerical failure,
// 4 I/O or resource failure, 5 interrupted by a signal).
#include "harness/cli.hpp"

#include <H5Cpp.h>
#include <signal.h>

#include <cmath>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "build_info.hpp"
#include "harness/metrics.hpp"
#include "harness/paths.hpp"
#include "harness/args.hpp"
#include "harness/cost_model.hpp"
#include "harness/reference_cli.hpp"
#include "harness/registry.hpp"
#include "harness/runner.hpp"
#include "harness/sweep_commands.hpp"
#include "harness/export_ics.hpp"
#include "harness/score.hpp"
#include "problems/ic_registry.hpp"
#include "problems/json_text.hpp"
#include "problems/scene_loader.hpp"

namespace hb {

namespace {

const char* kUsage = R"(hydrobench - standard tests of astrophysical hydrodynamics through four method families

usage:
  hydrobench run SCENE --solver NAME [--tier quick|standard|thesis | --n N]
                 [--set key.path=value]... [--opt key=value]... [--out DIR]
                 [--checkpoint-every T] [--restart FILE] [--walltime HH:MM:SS]
                 [--no-snapshots] [--max-steps K] [--quiet] [--dry-run] [--replace]
                 [--threads T] [--log-every K]
  hydrobench list [scenes|solvers|metrics]
  hydrobench reference riemann --gamma G --left RHO,V,P --right RHO,V,P --x0 X0 --t T --x A:B:N [--star]
  hydrobench reference sedov --dim D --gamma G --energy E --rho RHO --t T --r A:B:N
  hydrobench reference noh --dim D --gamma G --t T --r A:B:N
  hydrobench reference gresho --r A:B:N
  hydrobench sweep --tier quick|standard|thesis [--scenes a,b] [--solvers x,y] [--suite accuracy|stability|effects|ci|stability_ci]
                   [--jobs J] [--out DIR] [--resume] [--n N] [--ladder N1,N2,..] [--set key.path=value]...
                   [--walltime HH:MM:SS] [--checkpoints K] [--seeds K1,K2,..] [--threads T]
                   [--dry-run] [--calibration FILE]
  mpirun -n K hydrobench sweep ...                 # one sweep over K MPI ranks (docs/cluster.md)
  hydrobench report DIR                            # DIR/report.md, DIR/index.html, DIR/figures/ (PNG + data + .gp)
  hydrobench calibrate SWEEP_DIR... --out FILE     # the cost model's calibration from finished runs
  hydrobench export SCENE --code swift|gizmo|athena++ [--n N] [--tier T] [--set ..]... [--solver S] [--opt ..]... [--meshblocks B1,B2,B3] --out DIR
  hydrobench score SNAPSHOT... --scene SCENE [--n N] [--tier T] [--set ..]... [--label NAME] --out DIR
  hydrobench check RESULTS --baseline FILE         # exit 1 lists every metric worse than its tolerance
  hydrobench baseline update RESULTS --out FILE    # rewrite a baseline on purpose
  hydrobench --help | --version

SCENE is a name in problems/ (e.g. gresho_boost) or a path to a scene .json file.
--set overrides any scene value (e.g. --set t_end=1, --set gamma=1.4, --set initial.left.rho=2);
--opt sets a solver option (e.g. --opt cfl=0.3 --opt limiter=mc --opt order=1).
--out DIR belongs to one run (locked while it runs); --replace removes another run's files there.
Exit status: 0 done (or interrupted cleanly by --walltime / --max-steps), 1 check failed,
2 bad input, 3 numerical failure, 4 I/O or resource failure (disk full, unwritable or locked
--out, not enough memory), 5 interrupted by SIGTERM, SIGUSR1 or SIGINT (checkpoint written).
)";

// What each command's --help adds to its usage lines.
const std::map<std::string, std::string> kCommandHelp = {
    {"run",
     R"(  --solver NAME        cartesian, voronoi, sph, mfm, mfv or exact (hydrobench list solvers: their options)
  --tier T | --n N     the scene's resolution of tier T (default quick), or N elements along x
  --set key.path=value override a scene value (parsed as JSON, else a string); repeatable
  --opt key=value      a solver option (e.g. cfl=0.3, limiter=mc, order=1, timestep=individual); repeatable
  --out DIR            results.json, snapshot_NNN.h5 at each output, checkpoint.h5 (DIR is locked while it runs)
  --threads T          OpenMP threads (default: OMP_NUM_THREADS, else every core); recorded in results.json
  --log-every K        when stderr is not a terminal: a log line every K steps (there is one every 30 s anyway)
  --checkpoint-every T a checkpoint every T of simulated time; --restart FILE continues from one bit-identically
  --walltime HH:MM:SS  stop cleanly before this wall time (checkpoint written, exit 0, status interrupted)
  --max-steps K        stop after K steps (as --walltime); --no-snapshots: results.json only
  --dry-run            check scene, solver and options and print the plan; nothing is written
  --replace            remove another run's files in --out first; --quiet: no progress output
)"},
    {"sweep", R"(  --tier T             quick (make report), standard or thesis: N, ladders, seeds and solvers per tier
  --scenes a,b         scenes (default: every scene of the suites); --suite S: one suite of suites.json
  --solvers x,y        configuration labels, e.g. mfm,sph[kernel=quintic] (default: the tier's)
  --jobs J             runs side by side; --threads T: OpenMP threads per run (default one each)
                       under mpirun -n K: one run per rank instead of --jobs (docs/cluster.md)
  --out DIR            the sweep's directory (default reports/<tier>-<UTC stamp>); --resume continues it
  --n N / --ladder ..  every run at N / these ladder resolutions (smoke tests)
  --set key=value      passed to every run; --walltime: per-run limit; --checkpoints K: per run
  --seeds K1,K2        IC seeds of the particle runs
  --dry-run            the plan only, nothing runs: each run's predicted CPU s and memory, the total and
                       the wall time on the jobs x threads given, from the cost model's calibration
  --calibration FILE   that calibration (default problems/suites/calibration.json); a sweep's ETA uses it too
)"},
    {"report", "  DIR: a sweep directory (hydrobench sweep); writes DIR/report.md, DIR/index.html, DIR/report.json\n"},
    {"check", "  RESULTS: a sweep's results.json; exit 1 lists every metric worse than the baseline's tolerance\n"},
    {"baseline", "  rewrite a baseline from a sweep's results on purpose (the regression guard reads it)\n"},
    {"calibrate",
     "  SWEEP_DIR...: finished runs (steps, CPU s, peak RSS) that `sweep --dry-run` predicts from; the\n"
     "  committed calibration is problems/suites/calibration.json\n"},
    {"export",
     "  the scene's initial conditions as the harness's solvers start from them (particles as --solver mfm,\n"
     "  mfv or sph; the mesh as cartesian), with the code's parameter file and configure line (docs/external.md)\n"},
    {"score",
     "  SWIFT, GADGET/GIZMO or Athena++ (.athdf) snapshots scored with the scene's metrics as the run\n"
     "  external[NAME]; DIR a sweep directory (one more report column) or a new one (docs/external.md)\n"},
    {"list", "  scenes, solvers (with every option and its default) or metrics; all three without an argument\n"},
    {"reference", "  the exact solutions the metrics use, as columns x rho v P (or r rho v P) on stdout\n"},
};

// The usage lines of one command (its lines of kUsage with their continuations) and its flags.
std::string command_usage(const std::string& cmd, bool flags = true) {
  std::istringstream in(kUsage);
  std::string line, out = "usage:\n";
  bool mine = false;
  while (std::getline(in, line)) {
    if (line.rfind("  hydrobench ", 0) == 0)
      mine = line.rfind("  hydrobench " + cmd + " ", 0) == 0 || line == "  hydrobench " + cmd;
    else if (line.rfind("   ", 0) != 0)
      mine = false;
    if (mine) out += line + "\n";
  }
  const auto it = kCommandHelp.find(cmd);
  if (!flags) return out + "(hydrobench " + cmd + " --help: every flag)\n";
  if (it != kCommandHelp.end()) out += "\n" + it->second;
  return out;
}

int cmd_run(const std::vector<std::string>& a) {
  for (auto& x : a)
    if (!valid_utf8(x)) throw ConfigError("command line", "arguments", "UTF-8 text");
  using K = FlagSpec::Kind;
  const Args args(a,
                  {{"--solver"},
                   {"--tier"},
                   {"--n"},
                   {"--set", K::repeated},
                   {"--opt", K::repeated},
                   {"--out"},
                   {"--checkpoint-every"},
                   {"--restart"},
                   {"--walltime"},
                   {"--no-snapshots", K::boolean},
                   {"--max-steps"},
                   {"--quiet", K::boolean},
                   {"--dry-run", K::boolean},
                   {"--replace", K::boolean},
                   {"--threads"},
                   {"--log-every"}},
                  1, "see hydrobench run --help");
  RunRequest req;
  if (!args.positionals().empty()) req.scene = args.positionals()[0];
  req.solver = args.get("--solver").value_or("");
  req.tier = args.get("--tier").value_or("");
  if (auto v = args.get("--n")) req.n = (int)parse_count("n", *v, 1, 1 << 20);
  req.sets = args.all("--set");
  req.opts = args.all("--opt");
  req.out_dir = args.get("--out").value_or("");
  if (auto v = args.get("--checkpoint-every")) {
    req.checkpoint_every = parse_number("checkpoint-every", *v);
    if (!(req.checkpoint_every > 0)) throw ConfigError("command line", "checkpoint-every", "expected a positive time");
  }
  req.restart = args.get("--restart").value_or("");
  if (auto v = args.get("--walltime")) req.walltime = parse_walltime(*v);
  req.snapshots = !args.has("--no-snapshots");
  if (auto v = args.get("--max-steps")) req.max_steps = parse_count("max-steps", *v, 1, (1LL << 53));
  req.progress = !args.has("--quiet");
  req.dry_run = args.has("--dry-run");
  req.replace = args.has("--replace");
  if (auto v = args.get("--threads")) req.threads = (int)parse_count("threads", *v, 1, 4096);
  if (auto v = args.get("--log-every")) req.log_every = parse_count("log-every", *v, 1, (1LL << 53));
  if (req.solver.empty() && req.restart.empty())
    throw ConfigError("command line", "solver", "--solver NAME (see hydrobench list solvers)");
  if (req.scene.empty() && req.restart.empty())
    throw ConfigError("command line", "scene", "expected a scene name (see hydrobench list scenes)");
  // Batch schedulers send SIGTERM (Slurm, PBS) or SIGUSR1 (--signal=USR1@T) before the wall-clock
  // limit: the run stops after its step, writes its checkpoint and ends "interrupted" (exit 5).
  struct sigaction sa {};
  sa.sa_handler = [](int sig) { request_interrupt(sig); };
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGTERM, SIGUSR1, SIGINT}) sigaction(sig, &sa, nullptr);
  const RunResult r = run(req);
  const auto& R = r.results;
  if (req.dry_run) {
    std::cout << R.dump(1) << "\n";
    return 0;
  }
  std::cout << R["scene"].get<std::string>() << " · " << R["label"].get<std::string>() << " · N=" << R["n"] << " · "
            << r.status << " · " << R["steps"] << " steps · " << R["cpu_seconds"].get<double>() << " CPU s · "
            << R["updates_per_cpu_second"].get<double>() << " updates/CPU s · " << R["threads"] << " thread(s)\n";
  if (r.status == "failed") std::cerr << "error: " << R["error"].get<std::string>() << "\n";
  if (r.status == "interrupted")
    std::cout << "  interrupted by " << R.value("interrupted_by", "") << " after " << R["outputs"].size()
              << " output(s)"
              << (req.out_dir.empty() ? "" : "; continue with --restart " + req.out_dir + "/checkpoint.h5") << "\n";
  if (!R["outputs_beyond_t_end"].empty())
    std::cout << "  outputs after t_end not written: " << R["outputs_beyond_t_end"].dump() << "\n";
  for (auto& [k, v] : R["summary"].items()) std::cout << "  " << k << " = " << v.dump() << "\n";
  if (!req.out_dir.empty()) std::cout << "results: " << req.out_dir << "/results.json\n";
  return r.exit_code();
}

int cmd_list(const std::vector<std::string>& a) {
  const std::string what = a.empty() ? "all" : a[0];
  if (what == "all" || what == "scenes") {
    std::cout << "scenes (problems/):\n";
    for (auto& s : list_scenes(problems_dir())) {
      nlohmann::json j = load_scene_json(s, problems_dir());
      std::cout << "  " << s
                << (j.contains("parent") && j["parent"].is_string() ? "  [from " + j["parent"].get<std::string>() + "]"
                                                                    : "")
                << "\n      " << j.value("description", "") << "\n";
    }
    std::cout << "initial-condition types:\n";
    for (auto& t : ic_types()) std::cout << "  " << t.name << ": " << t.help << "\n";
  }
  if (what == "all" || what == "solvers") {
    std::cout << "solvers:\n";
    for (auto& s : solver_registry()) {
      std::cout << "  " << s.name << ": " << s.description << "\n";
      for (auto& o : s.options) {
        std::cout << "      --opt " << o.key << "="
                  << (o.default_value.is_string() ? o.default_value.get<std::string>() : o.default_value.dump());
        if (!o.choices.empty()) {
          std::string c;
          for (auto& x : o.choices) c += (c.empty() ? "" : "|") + x;
          std::cout << "  (" << c << ")";
        }
        std::cout << "  " << o.help << "\n";
      }
    }
    std::cout << "  not yet available:";
    for (auto& p : planned_solvers()) {
      bool have = false;
      for (auto& s : solver_registry()) have = have || s.name == p;
      if (!have) std::cout << " " << p;
    }
    std::cout << "\n";
  }
  if (what == "all" || what == "metrics") {
    std::cout << "metrics:\n";
    for (auto& m : metric_registry()) std::cout << "  " << m.name << ": " << m.help << "\n";
    std::cout << "  mass_rel_err, momentum_err, energy_rel_err: conservation, every run\n";
    std::cout << "  series:";
    for (auto& s : series_metric_names()) std::cout << " " << s;
    std::cout << "\n";
  }
  if (what != "all" && what != "scenes" && what != "solvers" && what != "metrics")
    throw ConfigError("command line", "list", "expected scenes, solvers or metrics");
  return 0;
}

int dispatch(const std::string& cmd, const std::vector<std::string>& rest) {
  if (cmd == "run") return cmd_run(rest);
  if (cmd == "list") return cmd_list(rest);
  if (cmd == "reference") return reference_cli(rest, std::cout, std::cerr);
  if (cmd == "sweep") return sweep_cli(rest);
  if (cmd == "report") return report_cli(rest);
  if (cmd == "check") return check_cli(rest);
  if (cmd == "baseline") return baseline_cli(rest);
  if (cmd == "calibrate") return calibrate_cli(rest);
  if (cmd == "export") return export_cli(rest);
  if (cmd == "score") return score_cli(rest);
  throw ConfigError("command line", cmd,
                    "unknown command; expected run, list, reference, sweep, report, check, baseline, calibrate, export "
                    "or score (see --help)");
}

}  // namespace

int cli_main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  // Messages are the harness' own: HDF5 would print its error stack for every failed call.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  try {
    if (args.empty()) {  // a usage shown for an error goes to stderr
      std::cerr << kUsage;
      return kExitBadInput;
    }
    if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
      std::cout << kUsage;
      return 0;
    }
    if (args[0] == "--version") {
      std::cout << "hydrobench " << build::version << " (" << build::git_commit << ", " << build::compiler << ", "
                << build::build_type << ")\n";
      return 0;
    }
    const std::string cmd = args[0];
    std::vector<std::string> rest(args.begin() + 1, args.end());
    const bool known = kCommandHelp.count(cmd) > 0;
    for (auto& r : rest)
      if (r == "--help" || r == "-h") {
        std::cout << (known ? command_usage(cmd) : std::string(kUsage));
        return 0;
      }
    try {
      return dispatch(cmd, rest);
    } catch (const ConfigError& e) {
      if (e.file() != "command line" || !known) throw;
      std::cerr << "hydrobench: error: " << e.what() << "\n" << command_usage(cmd, false);
      return kExitBadInput;
    }
  } catch (const ConfigError& e) {
    std::cerr << "hydrobench: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const IoError& e) {
    std::cerr << "hydrobench: I/O error: " << e.what() << "\n";
    return kExitIo;
  } catch (const std::bad_alloc&) {
    std::cerr << "hydrobench: out of memory (choose a smaller N or a machine with more memory)\n";
    return kExitIo;
  } catch (const std::exception& e) {
    std::cerr << "hydrobench: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const H5::Exception& e) {  // not a std::exception; an HDF5 file it read was damaged
    std::cerr << "hydrobench: error: HDF5: " << e.getFuncName() << ": " << e.getDetailMsg() << "\n";
    return kExitBadInput;
  }
}

}  // namespace hb
