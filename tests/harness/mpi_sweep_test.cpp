// Sweeps over MPI ranks (harness/mpi_sweep.hpp) and how a sweep ends (harness/run_pool.hpp):
//  - the CI subset under `mpirun --allow-run-as-root --oversubscribe -n 3` gives the serial sweep's
//    results (metrics, steps, updates; timings aside), run for run;
//  - an MPI job killed with SIGKILL mid-sweep leaves no run still going, and `--resume` completes it
//    with every run accounted for and equal to the uninterrupted sweep's;
//  - a run killed by a signal is started once more; killed twice it is recorded as failed;
//  - a lock of another host is held while its heartbeat is fresh, and is stale after 2 minutes.
// Open MPI runs as root only with --allow-run-as-root (CI runs as root), as docs/cluster.md says.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "harness/atomic_file.hpp"
#include "harness/run_dir.hpp"
#include "harness/spawn.hpp"
#include "problems/vocabulary/errors.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string hydrobench() { return std::string(HB_BINARY_DIR) + "/hydrobench"; }

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hb_mpi_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> mpirun(int ranks, std::vector<std::string> args) {
  std::vector<std::string> a = {"mpirun", "--allow-run-as-root", "--oversubscribe",
                                "-n",     std::to_string(ranks), hydrobench()};
  a.insert(a.end(), args.begin(), args.end());
  return a;
}

int run(const std::vector<std::string>& argv, std::string* out) {
  std::vector<std::string> a = argv;
  if (a[0] == "mpirun") a[0] = "/usr/bin/mpirun";
  return hb::run_capture(a, out);
}

json read(const fs::path& p) { return json::parse(std::ifstream(p)); }

// What a run computed, without what it cost: the comparison the issue asks for.
json physics(const json& R) {
  json o = {{"status", R.value("status", "")},
            {"steps", R.value("steps", -1)},
            {"element_updates", R.value("element_updates", json())},
            {"summary", R.value("summary", json::object())}};
  for (auto& out : R.value("outputs", json::array())) o["outputs"].push_back({out.value("t", json()), out["metrics"]});
  return o;
}

std::map<std::string, json> runs_of(const fs::path& sweep) {
  std::map<std::string, json> m;
  const json doc = read(sweep / "results.json");
  for (auto& run : doc["runs"])
    m[run["dir"].get<std::string>()] = run.contains("results") ? physics(run["results"]) : json("no results");
  return m;
}

void expect_same_runs(const fs::path& a, const fs::path& b) {
  const auto ra = runs_of(a), rb = runs_of(b);
  ASSERT_EQ(ra.size(), rb.size());
  for (auto& [dir, x] : ra) {
    ASSERT_TRUE(rb.count(dir)) << dir;
    EXPECT_EQ(x, rb.at(dir)) << dir;
  }
}

bool mpirun_available() { return fs::exists("/usr/bin/mpirun"); }

// Processes whose command line names `needle` (a sweep's directory): runs still going.
std::vector<std::string> processes_naming(const std::string& needle) {
  std::vector<std::string> found;
  for (auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos || pid == std::to_string(::getpid())) continue;
    std::ifstream in(e.path() / "cmdline");
    std::string cmd((std::istreambuf_iterator<char>(in)), {});
    if (cmd.find(needle) != std::string::npos) found.push_back(pid + ": " + cmd);
  }
  return found;
}

const std::vector<std::string> kCi = {"sweep", "--suite", "ci", "--tier", "quick", "--quiet"};

}  // namespace

// The serial sweep of the CI subset, then the same under three ranks: run for run the same results.
TEST(MpiSweep, CiSubsetOnThreeRanksEqualsTheSerialSweep) {
  ASSERT_TRUE(mpirun_available()) << "mpirun missing: scripts/install-deps.sh installs openmpi-bin";
  const fs::path d = fresh("ci");
  std::string out;
  auto serial = kCi;
  serial.insert(serial.end(), {"--jobs", "2", "--out", (d / "serial").string()});
  ASSERT_EQ(run(
                [&] {
                  auto a = serial;
                  a.insert(a.begin(), hydrobench());
                  return a;
                }(),
                &out),
            0)
      << out;
  auto mpi = kCi;
  mpi.insert(mpi.end(), {"--out", (d / "mpi").string()});
  ASSERT_EQ(run(mpirun(3, mpi), &out), 0) << out;
  const json sweep = read(d / "mpi" / "sweep.json");
  EXPECT_EQ(sweep["mpi_ranks"], 3);
  EXPECT_EQ(read(d / "mpi" / "results.json")["counts"], read(d / "serial" / "results.json")["counts"]);
  expect_same_runs(d / "serial", d / "mpi");
  // --jobs means nothing under mpirun (ranks are the jobs): refused, not ignored.
  auto jobs = mpi;
  jobs.insert(jobs.end(), {"--jobs", "2", "--out", (d / "jobs").string()});
  EXPECT_EQ(run(mpirun(2, jobs), &out), 2) << out;
  EXPECT_NE(out.find("-n"), std::string::npos) << out;
  fs::remove_all(d);
}

// SIGKILL to mpirun in the middle of the sweep (a node lost, a job cancelled with -9): no run goes
// on writing, and --resume under MPI finishes every run as the uninterrupted sweep did, going on
// from the runs' checkpoints.
TEST(MpiSweep, AKilledJobLeavesNoRunBehindAndResumesBitIdentical) {
  ASSERT_TRUE(mpirun_available());
  const fs::path d = fresh("kill");
  const std::vector<std::string> sweep = {
      "sweep",         "--suite", "ci",     "--tier", "quick", "--scenes", "gresho,sedov_2d,noh_2d,cold_flow",
      "--checkpoints", "4",       "--quiet"};
  std::string out;
  auto whole = sweep;
  whole.insert(whole.begin(), hydrobench());
  whole.insert(whole.end(), {"--jobs", "2", "--out", (d / "whole").string()});
  ASSERT_EQ(run(whole, &out), 0) << out;

  auto killed = sweep;
  killed.insert(killed.end(), {"--out", (d / "mpi").string()});
  auto argv = mpirun(3, killed);
  argv[0] = "/usr/bin/mpirun";
  const pid_t job = hb::spawn_process(argv, (d / "mpirun.log").string());
  // Kill it once a third of the runs are done and some are stepping (their checkpoints exist).
  const int total = int(read(d / "whole" / "results.json")["runs"].size());
  int done = 0;
  for (int i = 0; i < 30000 && done < total / 3; ++i) {  // up to 10 minutes on a loaded machine
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    done = 0;
    std::error_code ec;
    for (auto& e : fs::recursive_directory_iterator(d / "mpi", ec))
      done += e.path().filename() == "results.json" && e.path().parent_path() != d / "mpi";
  }
  ASSERT_GE(done, total / 3);
  ASSERT_LT(done, total) << "the sweep ended before it could be killed";
  ::kill(job, SIGKILL);
  int status = 0;
  ::waitpid(job, &status, 0);
  std::vector<std::string> left;
  for (int i = 0; i < 1000; ++i) {  // 20 s: the ranks poll their parent 50 times a second
    left = processes_naming((d / "mpi").string());
    if (left.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(left.empty()) << left.size() << " process(es) still running, e.g. " << left.front();

  auto resume = killed;
  resume.push_back("--resume");
  ASSERT_EQ(run(mpirun(3, resume), &out), 0) << out;
  const json merged = read(d / "mpi" / "results.json");
  EXPECT_EQ(merged["counts"], read(d / "whole" / "results.json")["counts"]);
  EXPECT_EQ(read(d / "mpi" / "sweep.json").value("sessions", 1), 2);
  expect_same_runs(d / "whole", d / "mpi");
  fs::remove_all(d);
}

// A run killed by a signal from outside (here a wrapper that kills itself, as the OOM killer would)
// is started once more and its merge entry says why; one killed on both attempts is a failure.
TEST(SweepEnding, ARunKilledByASignalIsRetriedOnce) {
  const fs::path d = fresh("retry");
  const fs::path wrapper = d / "hydrobench-wrapper";
  std::ofstream(wrapper) << "#!/bin/sh\n"
                         << "case \"$*\" in\n"
                         << "  *'sod_toro1 --solver exact'*) [ -e " << (d / "once") << " ] || { : > " << (d / "once")
                         << "; kill -9 $$; } ;;\n"
                         << "  *'noh_2d --solver exact'*) kill -9 $$ ;;\n"
                         << "esac\n"
                         << "exec " << hydrobench() << " \"$@\"\n";
  fs::permissions(wrapper, fs::perms::owner_all);
  std::string out;
  ASSERT_EQ(run({hydrobench(), "sweep", "--scenes", "sod_toro1,noh_2d", "--solvers", "exact", "--n", "16", "--exe",
                 wrapper.string(), "--out", (d / "s").string()},
                &out),
            0)
      << out;
  std::map<std::string, json> by_scene;
  const json doc = read(d / "s" / "results.json");
  for (auto& r : doc["runs"]) by_scene[r["scene"].get<std::string>()] = r;
  EXPECT_EQ(by_scene["sod_toro1"]["status"], "completed");
  EXPECT_NE(by_scene["sod_toro1"].value("retried_after", "").find("signal 9"), std::string::npos)
      << by_scene["sod_toro1"].dump();
  EXPECT_EQ(by_scene["noh_2d"]["status"], "failed");
  const std::string err = by_scene["noh_2d"]["results"].value("error", "");
  EXPECT_NE(err.find("second attempt"), std::string::npos) << err;
  fs::remove_all(d);
}

// The lock of a run on another node of a shared file system: held while its holder's heartbeat
// keeps it fresh, stale (taken over) once it is older than RunDirLock::kStaleAfter.
TEST(SweepEnding, AnotherHostsLockIsStaleOnlyWithoutItsHeartbeat) {
  const fs::path d = fresh("lock");
  const fs::path lock = d / ".hydrobench.lock";
  std::ofstream(lock) << "some-other-node 12345 678\n";
  EXPECT_THROW(hb::RunDirLock l(d.string()), hb::IoError);
  struct timespec old[2];
  old[0].tv_sec = old[1].tv_sec = ::time(nullptr) - 3 * hb::RunDirLock::kStaleAfter.count();
  old[0].tv_nsec = old[1].tv_nsec = 0;
  ASSERT_EQ(::utimensat(AT_FDCWD, lock.c_str(), old, 0), 0);
  {
    hb::RunDirLock l(d.string());
    EXPECT_TRUE(l.held());
  }
  EXPECT_FALSE(fs::exists(lock));
  fs::remove_all(d);
}
