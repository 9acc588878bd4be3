// Where the scene files and reference data live: the source tree this binary was built from, unless
// HYDROBENCH_HOME points elsewhere (an installed copy).
#pragma once
#include <cstdlib>
#include <string>

namespace hb {

inline std::string source_dir() {
  const char* h = std::getenv("HYDROBENCH_HOME");
  return h && *h ? std::string(h) : std::string(HB_SOURCE_DIR);
}
inline std::string problems_dir() { return source_dir() + "/problems"; }
inline std::string reference_data_dir() { return source_dir() + "/reference/data"; }

}  // namespace hb
