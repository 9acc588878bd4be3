// `hydrobench reference ...`: prints the exact and analytic solutions of reference/ as CSV so they can
// be compared with any other code (the foundation issue, item 5).
//
//   riemann --gamma G --left RHO,V,P --right RHO,V,P [--x0 X0] --t T --x A:B:N   -> CSV x,rho,v,P
//   riemann --gamma G --left RHO,V,P --right RHO,V,P --star                     -> CSV p_star,...
//   sedov   --dim D --gamma G --energy E --rho RHO --t T --r A:B:N   -> "# r_shock=...", CSV r,rho,v,P
//   noh     --dim D --gamma G --t T --r A:B:N                        -> CSV r,rho,v,P
//   gresho  --r A:B:N                                                -> CSV r,vphi,P
// Every flag also takes the form --flag=value (needed for a negative first value such as --x=-1:1:9
// in shells/parsers that would read "-1..." as a flag; a separate "--x -1:1:9" works here too).
// A:B:N = N >= 1 evenly spaced points from A to B inclusive. Numbers are printed with %.10g.
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

namespace hb {

// args: the arguments after `hydrobench reference`. Returns the exit status: 0 ok (also with usage on
// --help), 2 bad arguments (a message on `err` naming the flag and what was expected; nothing written
// to `out`).
int reference_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace hb
