// `hydrobench reference` entry point for the main CLI. The parsing and printing live in
// reference/cli.cpp (tested with the reference library alone, tests/reference/cli_test.cpp).
#include "harness/reference_cli.hpp"

#include "reference/cli.hpp"

namespace hb {

int reference_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return ref::run_cli(args, out, err);
}

}  // namespace hb
