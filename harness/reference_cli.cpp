// `hydrobench reference ...`: the exact and analytic solutions of reference/ as CSV (formats in
// reference_cli.hpp), read with the command line's one argument reader (harness/args.hpp).
#include "harness/reference_cli.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "harness/args.hpp"
#include "problems/vocabulary/errors.hpp"
#include "reference/gresho.hpp"
#include "reference/noh.hpp"
#include "reference/riemann_exact.hpp"
#include "reference/sedov.hpp"

namespace hb {
namespace {

using namespace ref;

constexpr const char* kUsage =
    "usage: hydrobench reference <riemann|sedov|noh|gresho> [flags]   (--flag V or --flag=V)\n"
    "  riemann --gamma G --left RHO,V,P --right RHO,V,P [--x0 X0] --t T --x A:B:N\n"
    "          prints CSV x,rho,v,P at N points from A to B inclusive (exact solution, Toro ch. 4)\n"
    "  riemann --gamma G --left RHO,V,P --right RHO,V,P --star\n"
    "          prints CSV p_star,u_star,rho_star_left,rho_star_right\n"
    "  sedov   --dim D --gamma G --energy E --rho RHO --t T --r A:B:N\n"
    "          prints '# r_shock=...' then CSV r,rho,v,P (Kamm & Timmes 2007; D = 1 planar with E\n"
    "          on x >= 0, 2 cylindrical with E per unit length, 3 spherical)\n"
    "  noh     --dim D --gamma G --t T --r A:B:N      prints CSV r,rho,v,P (Noh 1987)\n"
    "  gresho  --r A:B:N                              prints CSV r,vphi,P (rho = 1)\n";

// A bad argument: which flag, what was expected, what was given.
[[noreturn]] void bad(const std::string& flag, const std::string& expected, const std::string& got) {
  throw ConfigError("command line", flag, expected + (got.empty() ? std::string() : ", got '" + got + "'"));
}

using Flags = Args;

Args parse_flags(const std::vector<std::string>& args, const std::vector<std::string>& values,
                 const std::vector<std::string>& booleans = {}) {
  std::vector<FlagSpec> spec;
  for (auto& v : values) spec.push_back({"--" + v});
  for (auto& b : booleans) spec.push_back({"--" + b, FlagSpec::Kind::boolean});
  std::string valid;
  for (auto& s : spec) valid += (valid.empty() ? "" : ", ") + s.name;
  return Args(std::vector<std::string>(args.begin() + 1, args.end()), spec, 0, "valid: " + valid);
}

std::string require(const Flags& f, const std::string& name, const std::string& what) {
  const auto v = f.get("--" + name);
  if (!v) bad("--" + name, "missing; expected " + what, "");
  return *v;
}

bool parse_double(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}

enum class Bound { any, positive, nonnegative, above_one };

double number(const Flags& f, const std::string& name, Bound b) {
  static const char* what[] = {"a number", "a number > 0", "a number >= 0", "a number > 1"};
  const std::string s = require(f, name, what[static_cast<int>(b)]);
  double v;
  const bool ok = parse_double(s, v) && (b == Bound::any || (b == Bound::positive && v > 0) ||
                                         (b == Bound::nonnegative && v >= 0) || (b == Bound::above_one && v > 1));
  if (!ok) bad("--" + name, std::string("expected ") + what[static_cast<int>(b)], s);
  return v;
}

int dimension(const Flags& f) {
  const std::string s = require(f, "dim", "1, 2 or 3");
  if (s != "1" && s != "2" && s != "3") bad("--dim", "expected 1, 2 or 3", s);
  return s[0] - '0';
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == sep) {
      parts.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  return parts;
}

RiemannState state(const Flags& f, const std::string& name) {
  const std::string what = "RHO,V,P with RHO >= 0 and P >= 0 (e.g. 1,0,1)";
  const std::string s = require(f, name, what);
  const auto parts = split(s, ',');
  double v[3];
  if (parts.size() != 3) bad("--" + name, "expected " + what, s);
  for (int i = 0; i < 3; ++i)
    if (!parse_double(parts[i], v[i])) bad("--" + name, "expected " + what, s);
  if (v[0] < 0 || v[2] < 0) bad("--" + name, "expected " + what, s);
  return {v[0], v[1], v[2]};
}

std::vector<double> range(const Flags& f, const std::string& name) {
  const std::string what = "A:B:N (N >= 1 points from A to B inclusive, e.g. 0:1:101)";
  const std::string s = require(f, name, what);
  const auto parts = split(s, ':');
  double a, b;
  long n = 0;
  bool ok = parts.size() == 3 && parse_double(parts[0], a) && parse_double(parts[1], b);
  if (ok) {
    const auto [p, ec] = std::from_chars(parts[2].data(), parts[2].data() + parts[2].size(), n);
    ok = ec == std::errc() && p == parts[2].data() + parts[2].size() && n >= 1 && n <= 100000000;
  }
  if (!ok) bad("--" + name, "expected " + what, s);
  std::vector<double> x(n);
  for (long i = 0; i < n; ++i) x[i] = (n == 1 || i == 0) ? a : (i == n - 1 ? b : a + (b - a) * i / (n - 1));
  return x;
}

// %.10g, with -0 printed as 0.
std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v == 0 ? 0.0 : v);
  return buf;
}

void row(std::ostream& out, std::initializer_list<double> vals) {
  bool first = true;
  for (double v : vals) {
    out << (first ? "" : ",") << fmt(v);
    first = false;
  }
  out << '\n';
}

int riemann(const std::vector<std::string>& args, std::ostream& out) {
  const Flags f = parse_flags(args, {"gamma", "left", "right", "x0", "t", "x"}, {"star"});
  const double g = number(f, "gamma", Bound::above_one);
  const RiemannState l = state(f, "left"), r = state(f, "right");
  if (f.has("--star")) {
    for (const char* n : {"x0", "t", "x"})
      if (f.has(std::string("--") + n))
        bad("--" + std::string(n), "not used with --star", *f.get(std::string("--") + n));
    const RiemannExact rs(g, l, r);
    out << "p_star,u_star,rho_star_left,rho_star_right\n";
    row(out, {rs.p_star(), rs.u_star(), rs.rho_star_left(), rs.rho_star_right()});
    return 0;
  }
  const double x0 = f.has("--x0") ? number(f, "x0", Bound::any) : 0.0;
  const double t = number(f, "t", Bound::nonnegative);
  const std::vector<double> xs = range(f, "x");
  const RiemannExact rs(g, l, r);
  out << "x,rho,v,P\n";
  for (double x : xs) {
    // t = 0: the initial discontinuity, left state for x < x0.
    const RiemannState w = t > 0 ? rs.sample((x - x0) / t) : (x < x0 ? rs.left() : rs.right());
    row(out, {x, w.rho, w.u, w.P});
  }
  return 0;
}

int sedov(const std::vector<std::string>& args, std::ostream& out) {
  const Flags f = parse_flags(args, {"dim", "gamma", "energy", "rho", "t", "r"});
  const int dim = dimension(f);
  const double g = number(f, "gamma", Bound::above_one);
  const double e = number(f, "energy", Bound::positive);
  const double rho = number(f, "rho", Bound::positive);
  const double t = number(f, "t", Bound::positive);
  const std::vector<double> rs = range(f, "r");
  const Sedov sol(dim, g, e, rho);
  out << "# r_shock=" << fmt(sol.shock_radius(t)) << '\n' << "r,rho,v,P\n";
  for (double r : rs) {
    const RiemannState w = sol.at(r, t);
    row(out, {r, w.rho, w.u, w.P});
  }
  return 0;
}

int noh_cmd(const std::vector<std::string>& args, std::ostream& out) {
  const Flags f = parse_flags(args, {"dim", "gamma", "t", "r"});
  const int dim = dimension(f);
  const double g = number(f, "gamma", Bound::above_one);
  const double t = number(f, "t", Bound::nonnegative);
  const std::vector<double> rs = range(f, "r");
  out << "r,rho,v,P\n";
  for (double r : rs) {
    const RiemannState w = noh(dim, g, r, t);
    row(out, {r, w.rho, w.u, w.P});
  }
  return 0;
}

int gresho(const std::vector<std::string>& args, std::ostream& out) {
  const Flags f = parse_flags(args, {"r"});
  const std::vector<double> rs = range(f, "r");
  out << "r,vphi,P\n";
  for (double r : rs) row(out, {r, gresho_vphi(r), gresho_pressure(r)});
  return 0;
}

}  // namespace

int reference_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  bool help = !args.empty() && args[0] == "help";
  for (const auto& a : args) help = help || a == "--help" || a == "-h";
  if (help) {
    out << kUsage;
    return 0;
  }
  if (args.empty()) {
    err << "hydrobench reference: error: expected a solution name (riemann, sedov, noh, gresho)\n" << kUsage;
    return 2;
  }
  const std::string& sub = args[0];
  try {
    // Build the whole output first: a bad argument never leaves half a table on `out`.
    std::ostringstream buf;
    int rc;
    if (sub == "riemann")
      rc = riemann(args, buf);
    else if (sub == "sedov")
      rc = sedov(args, buf);
    else if (sub == "noh")
      rc = noh_cmd(args, buf);
    else if (sub == "gresho")
      rc = gresho(args, buf);
    else {
      err << "hydrobench reference: error: unknown solution '" << sub
          << "', expected one of riemann, sedov, noh, gresho\n"
          << kUsage;
      return 2;
    }
    out << buf.str();
    return rc;
  } catch (const ConfigError& e) {
    err << "hydrobench reference " << sub << ": error: " << e.key() << ": " << e.expected() << "\n"
        << "run 'hydrobench reference --help' for the formats\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    err << "hydrobench reference " << sub << ": error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hb
