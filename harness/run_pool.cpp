#include "harness/run_pool.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace hb {

namespace {

class LocalPool final : public RunPool {
 public:
  explicit LocalPool(int jobs) : jobs_(jobs) {}
  int slots() const override { return jobs_; }
  int busy() const override { return int(running_.size()); }

  void start(std::size_t tag, const RunLaunch& l) override {
    auto env = l.env;
    env[kParentPidEnv] = std::to_string(::getpid());
    running_[spawn_process(l.argv, l.log_path, env)] = tag;
  }

  std::optional<RunEnded> wait(const volatile int* stop) override {
    for (;;) {
      const ChildExit e = wait_any_child(stop);
      if (e.pid < 0) return std::nullopt;  // a signal: the caller forwards it
      auto it = running_.find(e.pid);
      if (it == running_.end()) continue;  // not one of ours
      RunEnded r{it->second, e};
      running_.erase(it);
      return r;
    }
  }

  void forward(int sig) override {
    for (auto& [pid, tag] : running_) ::kill(pid, sig);
  }

 private:
  int jobs_;
  std::map<pid_t, std::size_t> running_;
};

}  // namespace

std::unique_ptr<RunPool> local_pool(int jobs) { return std::make_unique<LocalPool>(jobs); }

void die_with_parent() {
  const char* v = std::getenv(kParentPidEnv);
  if (!v || !*v) return;
  const long want = std::strtol(v, nullptr, 10);
  ::unsetenv(kParentPidEnv);           // not for whatever this process starts in turn
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // armed for our actual parent (a wrapper --exe, if any)
  // The sweep may have died between posix_spawn and prctl: then nobody would kill us.
  if (long(::getppid()) != want && ::kill(pid_t(want), 0) != 0) std::_Exit(1);
}

}  // namespace hb
