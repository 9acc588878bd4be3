#include "harness/mpi_sweep.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "problems/vocabulary/errors.hpp"

#ifdef HB_HAVE_MPI
#include <mpi.h>
#endif

namespace hb {

bool launched_by_mpi() {
  for (const char* k : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(k)) return true;
  return false;
}

int launcher_rank() {
  for (const char* k : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* v = std::getenv(k)) return std::atoi(v);
  return 0;
}

#ifndef HB_HAVE_MPI

MpiSession::MpiSession() {
  throw ConfigError("command line", "mpirun",
                    "this hydrobench was built without MPI (install libopenmpi-dev and rebuild: make build); "
                    "run the sweep without mpirun, or with --jobs");
}
MpiSession::~MpiSession() = default;
std::unique_ptr<RunPool> mpi_pool(const MpiSession&) { return nullptr; }
int mpi_worker(const MpiSession&) { return 2; }

#else

namespace {

using json = nlohmann::json;

// Rank 0 -> worker: a run to start (JSON text), a signal to pass on (int), stop. Worker -> rank 0:
// how its run ended (int[2]: exit code or -1, signal or 0).
enum Tag : int { kRun = 1, kSignal = 2, kStop = 3, kDone = 4 };

constexpr useconds_t kPollMicroseconds = 20000;  // 50 polls a second: nothing next to a run's cost

ChildExit exit_of(pid_t pid, int status) {
  ChildExit e;
  e.pid = pid;
  if (WIFEXITED(status)) e.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  return e;
}

pid_t start_child(const RunLaunch& l) {
  auto env = l.env;
  env[kParentPidEnv] = std::to_string(::getpid());
  return spawn_process(l.argv, l.log_path, env);
}

// The launcher (mpirun's daemon, slurmstepd) is our parent; if it is gone, so is the job.
[[noreturn]] void end_orphaned(pid_t child) {
  if (child > 0) ::kill(child, SIGKILL);
  std::_Exit(1);
}

class MpiPool final : public RunPool {
 public:
  explicit MpiPool(const MpiSession& mpi) : size_(mpi.size()), remote_(mpi.size(), -1), parent_(::getppid()) {}

  ~MpiPool() override {
    for (int r = 1; r < size_; ++r) MPI_Send(nullptr, 0, MPI_CHAR, r, kStop, MPI_COMM_WORLD);
  }

  int slots() const override { return size_; }
  int busy() const override {
    int n = int(local_.size());
    for (int r = 1; r < size_; ++r) n += remote_[r] >= 0;
    return n;
  }

  void start(std::size_t tag, const RunLaunch& l) override {
    for (int r = 1; r < size_; ++r) {
      if (remote_[r] >= 0) continue;
      const std::string msg = json{{"argv", l.argv}, {"log", l.log_path}, {"env", l.env}}.dump();
      MPI_Send(msg.data(), int(msg.size()), MPI_CHAR, r, kRun, MPI_COMM_WORLD);
      remote_[r] = long(tag);
      return;
    }
    local_[start_child(l)] = tag;  // rank 0's own slot
  }

  std::optional<RunEnded> wait(const volatile int* stop) override {
    for (;;) {
      for (auto it = local_.begin(); it != local_.end(); ++it) {
        int status = 0;
        if (::waitpid(it->first, &status, WNOHANG) == it->first) {
          RunEnded e{it->second, exit_of(it->first, status)};
          local_.erase(it);
          return e;
        }
      }
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, kDone, MPI_COMM_WORLD, &flag, &st);
      if (flag) {
        int v[2];
        MPI_Recv(v, 2, MPI_INT, st.MPI_SOURCE, kDone, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        RunEnded e;
        e.tag = std::size_t(remote_[st.MPI_SOURCE]);
        e.exit.pid = 0;
        e.exit.exit_code = v[0];
        e.exit.signal = v[1];
        remote_[st.MPI_SOURCE] = -1;
        return e;
      }
      if (stop && *stop) return std::nullopt;
      if (::getppid() != parent_) end_orphaned(local_.empty() ? -1 : local_.begin()->first);
      ::usleep(kPollMicroseconds);
    }
  }

  void forward(int sig) override {
    for (auto& [pid, tag] : local_) ::kill(pid, sig);
    for (int r = 1; r < size_; ++r)
      if (remote_[r] >= 0) MPI_Send(&sig, int(sizeof sig), MPI_CHAR, r, kSignal, MPI_COMM_WORLD);
  }

 private:
  int size_;
  std::vector<long> remote_;  // by rank: the tag of its run, -1 idle (rank 0's entry unused)
  std::map<pid_t, std::size_t> local_;
  pid_t parent_;
};

volatile sig_atomic_t g_worker_signal = 0;

}  // namespace

MpiSession::MpiSession() {
  int argc = 0;
  char** argv = nullptr;
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

std::unique_ptr<RunPool> mpi_pool(const MpiSession& mpi) { return std::make_unique<MpiPool>(mpi); }

int mpi_worker(const MpiSession&) {
  // A batch scheduler's notice reaches every rank (mpirun forwards SIGUSR1; SLURM signals all tasks):
  // pass it on to the run, which checkpoints and ends "interrupted"; rank 0 records it.
  struct sigaction sa {};
  sa.sa_handler = [](int sig) { g_worker_signal = sig; };
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGTERM, SIGUSR1, SIGINT}) sigaction(s, &sa, nullptr);
  const pid_t parent = ::getppid();
  pid_t child = -1;
  bool forwarded = false;
  for (;;) {
    if (child > 0) {
      int status = 0;
      if (::waitpid(child, &status, WNOHANG) == child) {
        const ChildExit e = exit_of(child, status);
        int v[2] = {e.exit_code, e.signal};
        MPI_Send(v, 2, MPI_INT, 0, kDone, MPI_COMM_WORLD);
        child = -1;
        forwarded = false;
      } else if (g_worker_signal && !forwarded) {
        ::kill(child, g_worker_signal);
        forwarded = true;
      }
    }
    if (::getppid() != parent) end_orphaned(child);
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      ::usleep(kPollMicroseconds);
      continue;
    }
    int count = 0;
    MPI_Get_count(&st, MPI_CHAR, &count);
    std::string msg(std::size_t(std::max(count, 0)), '\0');
    MPI_Recv(msg.data(), count, MPI_CHAR, 0, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (st.MPI_TAG == kStop) {
      if (child > 0) ::kill(child, SIGKILL);  // only on an error path: rank 0 stops when all are done
      return 0;
    }
    if (st.MPI_TAG == kSignal) {
      int sig = 0;
      std::memcpy(&sig, msg.data(), std::min(sizeof sig, msg.size()));
      if (child > 0) ::kill(child, sig);
      continue;
    }
    const json j = json::parse(msg);
    RunLaunch l{j["argv"].get<std::vector<std::string> >(), j["log"].get<std::string>(),
                j["env"].get<std::map<std::string, std::string> >()};
    try {
      child = start_child(l);
    } catch (const std::exception& e) {
      std::ofstream(l.log_path, std::ios::app) << e.what() << "\n";
      int v[2] = {127, 0};
      MPI_Send(v, 2, MPI_INT, 0, kDone, MPI_COMM_WORLD);
    }
  }
}

#endif

}  // namespace hb
