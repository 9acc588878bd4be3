// `hydrobench reference` command line; see cli.hpp for the formats.
#include "reference/cli.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "reference/gresho.hpp"
#include "reference/noh.hpp"
#include "reference/riemann_exact.hpp"
#include "reference/sedov.hpp"

namespace hb::ref {
namespace {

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
struct ArgError : std::runtime_error {
  ArgError(const std::string& flag, const std::string& expected, const std::string& got)
      : std::runtime_error((flag.empty() ? std::string() : flag + ": ") + expected +
                           (got.empty() ? std::string() : ", got '" + got + "'")) {}
};

struct FlagSpec {
  std::string_view name;  // without the leading "--"
  bool takes_value;
};

using Flags = std::map<std::string, std::string>;

Flags parse_flags(const std::vector<std::string>& args, const std::vector<FlagSpec>& spec) {
  Flags flags;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() < 3 || a.compare(0, 2, "--") != 0) throw ArgError("", "expected a --flag", a);
    const std::size_t eq = a.find('=');
    const std::string name = a.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    const FlagSpec* f = nullptr;
    for (const auto& s : spec)
      if (s.name == name) f = &s;
    if (!f) {
      std::string valid;
      for (const auto& s : spec) valid += (valid.empty() ? "--" : ", --") + std::string(s.name);
      throw ArgError("--" + name, "unknown flag (valid: " + valid + ")", "");
    }
    if (flags.count(name)) throw ArgError("--" + name, "given more than once", "");
    if (!f->takes_value) {
      if (eq != std::string::npos) throw ArgError("--" + name, "takes no value", a.substr(eq + 1));
      flags[name] = "";
    } else if (eq != std::string::npos) {
      flags[name] = a.substr(eq + 1);
    } else {
      if (i + 1 >= args.size()) throw ArgError("--" + name, "expected a value after it", "");
      flags[name] = args[++i];
    }
  }
  return flags;
}

const std::string& require(const Flags& f, const std::string& name, const std::string& what) {
  const auto it = f.find(name);
  if (it == f.end()) throw ArgError("--" + name, "missing; expected " + what, "");
  return it->second;
}

bool parse_double(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}

enum class Bound { any, positive, nonnegative, above_one };

double number(const Flags& f, const std::string& name, Bound b) {
  static const char* what[] = {"a number", "a number > 0", "a number >= 0", "a number > 1"};
  const std::string& s = require(f, name, what[static_cast<int>(b)]);
  double v;
  const bool ok =
      parse_double(s, v) && (b == Bound::any || (b == Bound::positive && v > 0) ||
                             (b == Bound::nonnegative && v >= 0) || (b == Bound::above_one && v > 1));
  if (!ok) throw ArgError("--" + name, std::string("expected ") + what[static_cast<int>(b)], s);
  return v;
}

int dimension(const Flags& f) {
  const std::string& s = require(f, "dim", "1, 2 or 3");
  if (s != "1" && s != "2" && s != "3") throw ArgError("--dim", "expected 1, 2 or 3", s);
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
  const std::string& s = require(f, name, what);
  const auto parts = split(s, ',');
  double v[3];
  if (parts.size() != 3) throw ArgError("--" + name, "expected " + what, s);
  for (int i = 0; i < 3; ++i)
    if (!parse_double(parts[i], v[i])) throw ArgError("--" + name, "expected " + what, s);
  if (v[0] < 0 || v[2] < 0) throw ArgError("--" + name, "expected " + what, s);
  return {v[0], v[1], v[2]};
}

std::vector<double> range(const Flags& f, const std::string& name) {
  const std::string what = "A:B:N (N >= 1 points from A to B inclusive, e.g. 0:1:101)";
  const std::string& s = require(f, name, what);
  const auto parts = split(s, ':');
  double a, b;
  long n = 0;
  bool ok = parts.size() == 3 && parse_double(parts[0], a) && parse_double(parts[1], b);
  if (ok) {
    const auto [p, ec] = std::from_chars(parts[2].data(), parts[2].data() + parts[2].size(), n);
    ok = ec == std::errc() && p == parts[2].data() + parts[2].size() && n >= 1 && n <= 100000000;
  }
  if (!ok) throw ArgError("--" + name, "expected " + what, s);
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
  const Flags f = parse_flags(args, {{"gamma", true},
                                     {"left", true},
                                     {"right", true},
                                     {"x0", true},
                                     {"t", true},
                                     {"x", true},
                                     {"star", false}});
  const double g = number(f, "gamma", Bound::above_one);
  const RiemannState l = state(f, "left"), r = state(f, "right");
  if (f.count("star")) {
    for (const char* n : {"x0", "t", "x"})
      if (f.count(n)) throw ArgError("--" + std::string(n), "not used with --star", f.at(n));
    const RiemannExact rs(g, l, r);
    out << "p_star,u_star,rho_star_left,rho_star_right\n";
    row(out, {rs.p_star(), rs.u_star(), rs.rho_star_left(), rs.rho_star_right()});
    return 0;
  }
  const double x0 = f.count("x0") ? number(f, "x0", Bound::any) : 0.0;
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
  const Flags f = parse_flags(
      args, {{"dim", true}, {"gamma", true}, {"energy", true}, {"rho", true}, {"t", true}, {"r", true}});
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
  const Flags f = parse_flags(args, {{"dim", true}, {"gamma", true}, {"t", true}, {"r", true}});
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
  const Flags f = parse_flags(args, {{"r", true}});
  const std::vector<double> rs = range(f, "r");
  out << "r,vphi,P\n";
  for (double r : rs) row(out, {r, gresho_vphi(r), gresho_pressure(r)});
  return 0;
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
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
  } catch (const ArgError& e) {
    err << "hydrobench reference " << sub << ": error: " << e.what() << "\n"
        << "run 'hydrobench reference --help' for the formats\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    err << "hydrobench reference " << sub << ": error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hb::ref
