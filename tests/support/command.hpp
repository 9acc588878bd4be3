// Running the hydrobench binary of this build from a test, as a user's shell would: the exit status
// and what it printed (the redirection chooses which streams: "2>&1" both, "2>/dev/null" stdout only,
// "2>&1 >/dev/null" stderr only).
#pragma once
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace hydrobench_test {  // not hb: the CLI tests call their helper hb()

struct CommandOutput {
  int code;
  std::string text;
};

inline CommandOutput hydrobench_command(const std::string& args, const std::string& redirect = "2>&1") {
  const std::string cmd = std::string(HB_BINARY_DIR) + "/hydrobench " + args + " " + redirect;
  FILE* p = popen(cmd.c_str(), "r");
  std::string s;
  std::array<char, 4096> buf;
  while (p && fgets(buf.data(), buf.size(), p)) s += buf.data();
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, s};
}

}  // namespace hydrobench_test
