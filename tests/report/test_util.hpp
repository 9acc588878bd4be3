// Shared by the report tests: a fresh temporary directory, the hydrobench binary of this build,
// running it, and the solver configurations this build can run (cartesian lands before others).
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "harness/registry.hpp"
#include "harness/spawn.hpp"

namespace hb::test {

inline std::filesystem::path fresh_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("hb_report_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string hydrobench() { return std::string(HB_BINARY_DIR) + "/hydrobench"; }

// Exit code of `hydrobench args...`; its stdout+stderr in *out.
inline int run_hydrobench(const std::vector<std::string>& args, std::string* out) {
  std::vector<std::string> argv = {hydrobench()};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_capture(argv, out);
}

inline bool have_solver(const std::string& name) {
  for (auto& s : solver_registry())
    if (s.name == name) return true;
  return false;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace hb::test
