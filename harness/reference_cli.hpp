// `hydrobench reference ...`: prints the exact and analytic solutions of reference/ as CSV so they can
// be compared with any other code. Formats and flags: reference/cli.hpp (the foundation issue, item 5).
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

namespace hb {

// args: the arguments after `hydrobench reference`. Returns the exit status: 0 ok, 2 bad arguments
// (a message on `err` naming the flag and what was expected; nothing written to `out`).
int reference_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace hb
