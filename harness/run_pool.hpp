// Where a sweep's runs execute. The sweep (harness/sweep.cpp) decides what runs, in which order, and
// records what came of each; a pool only starts `hydrobench run` processes and reports how they
// ended. Two pools: the local one (--jobs J child processes of this process) and the MPI one
// (harness/mpi_sweep.hpp: one run at a time on every rank, each a child process of its rank).
#pragma once
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "harness/spawn.hpp"

namespace hb {

struct RunLaunch {
  std::vector<std::string> argv;  // argv[0] is the executable
  std::string log_path;           // stdout and stderr, appended
  std::map<std::string, std::string> env;
};

struct RunEnded {
  std::size_t tag = 0;  // what start() was given
  ChildExit exit;
};

class RunPool {
 public:
  virtual ~RunPool() = default;
  virtual int slots() const = 0;  // runs at once
  virtual int busy() const = 0;
  // Starts a run in a free slot (the caller checks busy() < slots()). Throws std::runtime_error if
  // it cannot start.
  virtual void start(std::size_t tag, const RunLaunch& launch) = 0;
  // Blocks until a run ends. Returns nullopt at once if a signal arrived while `stop` (when given)
  // is non-zero, so the caller can forward it.
  virtual std::optional<RunEnded> wait(const volatile int* stop) = 0;
  // Sends `sig` to every running run (they checkpoint and end "interrupted").
  virtual void forward(int sig) = 0;
};

// --jobs J runs as child processes of this one. Each child is ended (SIGKILL) if this process dies
// (HB_PARENT_PID, see die_with_parent), so a killed sweep leaves no run still writing.
std::unique_ptr<RunPool> local_pool(int jobs);

// The environment entry that makes a spawned `hydrobench` end with its parent: set by the pools.
inline constexpr const char* kParentPidEnv = "HB_PARENT_PID";

// Called first in main(): if HB_PARENT_PID names our parent, ask the kernel to SIGKILL us when it
// dies (prctl PR_SET_PDEATHSIG); if the parent is already gone, exit at once.
void die_with_parent();

}  // namespace hb
