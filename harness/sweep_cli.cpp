// `hydrobench sweep ...`: the command line of harness/sweep.hpp, the dry run with the cost model's
// predictions, and the choice between the local pool (--jobs) and MPI ranks (mpirun -n K).
#include <cmath>
#include <iostream>
#include <sstream>

#include "harness/args.hpp"
#include "harness/cost_model.hpp"
#include "harness/mpi_sweep.hpp"
#include "harness/sweep.hpp"
#include "harness/sweep_progress.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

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
  if (auto v = args.get("--calibration")) opt.calibration = *v;
  const bool dry_run = args.has("--dry-run");
  if (dry_run) {
    if (launcher_rank() > 0) return 0;  // under mpirun: rank 0 prints the plan once
    // The plan only, priced by the cost model (harness/sweep_dry_run.cpp).
    return sweep_dry_run(opt, opt.calibration.empty() ? default_calibration_path() : opt.calibration);
  }
  // Under mpirun every rank gets here with the same arguments; rank 0 sweeps, the others run what
  // it hands them (harness/mpi_sweep.hpp).
  std::unique_ptr<MpiSession> mpi;
  std::unique_ptr<RunPool> pool;
  if (launched_by_mpi()) {
    if (args.get("--jobs") && opt.jobs != 1)
      throw ConfigError("command line", "jobs",
                        "under mpirun every rank runs one run at a time: ask mpirun for more ranks (-n) instead");
    mpi = std::make_unique<MpiSession>();
    if (mpi->rank() > 0) return mpi_worker(*mpi);
    if (mpi->size() > 1) pool = mpi_pool(*mpi);
  }
  const SweepSummary s = run_sweep(opt, std::cerr, pool.get());
  std::cout << "sweep: " << s.total << " runs (" << s.completed << " completed, " << s.failed << " failed, "
            << s.interrupted << " interrupted; " << s.resumed << " kept from before) in "
            << SweepProgress::clock(s.wall_seconds) << " wall, " << s.cpu_seconds << " CPU s\n"
            << "results: " << s.out << "/results.json\n";
  return s.signal ? 5 : 0;
}

}  // namespace hb
