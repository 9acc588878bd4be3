#include "harness/args.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

// Levenshtein distance, for the flag a typo was probably meant to be.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return d[b.size()];
}

// "-n" -> "--n" (one dash for two, as other codes' short flags), else the flag within two edits.
std::string nearest_flag(const std::string& f, const std::vector<FlagSpec>& flags) {
  for (const auto& s : flags)
    if (f.size() > 1 && f[1] != '-' && "-" + f == s.name) return s.name;
  std::string best;
  std::size_t bd = 3;
  for (const auto& s : flags) {
    const std::size_t d = edit_distance(f, s.name);
    if (d < bd) bd = d, best = s.name;
  }
  return best;
}

}  // namespace

Args::Args(const std::vector<std::string>& a, const std::vector<FlagSpec>& flags, std::size_t positionals,
           const std::string& help) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::string f = a[i];
    std::optional<std::string> inline_value;
    const auto eq = f.find('=');
    if (f.rfind("--", 0) == 0 && eq != std::string::npos) {
      inline_value = f.substr(eq + 1);
      f = f.substr(0, eq);
    }
    const FlagSpec* spec = nullptr;
    for (const auto& s : flags)
      if (f == s.name || (!s.alias.empty() && f == s.alias)) spec = &s;
    if (!spec) {
      if (f.size() > 1 && f[0] == '-') {
        const std::string near = nearest_flag(f, flags);
        throw ConfigError("command line", f,
                          "unknown flag" + (near.empty() ? "" : "; did you mean " + near + "?") + " (" + help + ")");
      }
      if (positionals_.size() >= positionals) throw ConfigError("command line", f, "unexpected argument");
      positionals_.push_back(a[i]);
      continue;
    }
    const std::string& name = spec->name;
    std::string v;
    if (spec->kind == FlagSpec::Kind::boolean) {
      if (inline_value) throw ConfigError("command line", name, name + " takes no value");
    } else if (inline_value) {
      // an empty value is still this flag's value, and not one
      if (inline_value->empty()) throw ConfigError("command line", name, "a value after " + name + "=");
      v = *inline_value;
    } else {
      if (i + 1 >= a.size()) throw ConfigError("command line", name, "expected a value after " + name);
      v = a[++i];
    }
    if (spec->kind != FlagSpec::Kind::repeated && values_.count(name))
      throw ConfigError("command line", name, "given more than once");
    values_[name].push_back(v);
  }
}

std::optional<std::string> Args::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second.front();
}

const std::vector<std::string>& Args::all(const std::string& name) const {
  static const std::vector<std::string> none;
  const auto it = values_.find(name);
  return it == values_.end() ? none : it->second;
}

double parse_number(const std::string& key, const std::string& v) {
  try {
    std::size_t pos = 0;
    const double x = std::stod(v, &pos);
    if (pos != v.size() || !std::isfinite(x)) throw 1;
    return x;
  } catch (...) {
    throw ConfigError("command line", key, "expected a finite number, got '" + v + "'");
  }
}

long long parse_count(const std::string& key, const std::string& v, long long lo, long long hi) {
  const double x = parse_number(key, v);
  if (x < lo || x > hi || x != std::floor(x) || v.find_first_not_of("0123456789") != std::string::npos)
    throw ConfigError(
        "command line", key,
        "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + v + "'");
  return (long long)x;
}

double parse_walltime(const std::string& s) {
  int h = 0, m = 0, sec = 0;
  char c1 = 0, c2 = 0;
  std::istringstream in(s);
  // every character is read: "00:00:05junk" and "1:2:3 " are not a wall time
  const bool read = bool(in >> h >> c1 >> m >> c2 >> sec) && in.peek() == std::char_traits<char>::eof();
  if (!read || c1 != ':' || c2 != ':' || h < 0 || m < 0 || m > 59 || sec < 0 || sec > 59 ||
      h * 3600.0 + m * 60 + sec <= 0 || s.find_first_not_of("0123456789:") != std::string::npos)
    throw ConfigError("command line", "walltime", "expected HH:MM:SS (a positive time), got '" + s + "'");
  return h * 3600.0 + m * 60.0 + sec;
}

}  // namespace hb
