// Child processes for the sweep: each run is a separate `hydrobench run` process, so a solver that
// crashes or leaks takes only its own run down, peak RSS in results.json is that run's alone
// (getrusage(RUSAGE_SELF) would otherwise report the sweep's maximum), and --jobs J is J processes.
#pragma once
#include <sys/types.h>

#include <map>
#include <string>
#include <vector>

namespace hb {

// The running executable (/proc/self/exe resolved), for spawning ourselves.
std::string self_executable();

// Starts argv[0] with argv, stdout and stderr appended to `log_path`, `env` entries added to (or
// replacing in) the inherited environment. Throws std::runtime_error if the process cannot start.
pid_t spawn_process(const std::vector<std::string>& argv, const std::string& log_path,
                    const std::map<std::string, std::string>& env = {});

struct ChildExit {
  pid_t pid = -1;
  int exit_code = -1;  // exit status, or -1 if killed by a signal
  int signal = 0;      // the signal that killed it, 0 if it exited
  std::string describe() const;
};

// Blocks until any child exits (EINTR retried). If `stop` is given and non-zero after a signal
// interrupted the wait, returns at once with pid -1 (the caller then forwards the signal).
ChildExit wait_any_child(const volatile int* stop = nullptr);

// Runs a command (looked up on PATH) to completion, stdin from /dev/null, stdout+stderr captured
// (for gnuplot); returns the exit code (-1 if it could not start or was killed).
int run_capture(const std::vector<std::string>& argv, std::string* output);

}  // namespace hb
