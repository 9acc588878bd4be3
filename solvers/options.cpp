#include "solvers/options.hpp"

#include <cmath>
#include <sstream>

namespace hb {

namespace {

std::string range_text(const OptionSpec& s) {
  std::ostringstream o;
  o << (s.min_exclusive ? "(" : "[") << s.min << ", " << s.max << "]";
  return o.str();
}

nlohmann::json check_value(const OptionSpec& s, const nlohmann::json& v, const std::string& origin) {
  using T = OptionSpec::Type;
  const std::string key = "opt." + s.key;
  switch (s.type) {
    case T::real: {
      if (!v.is_number()) throw ConfigError(origin, key, "expected a number in " + range_text(s));
      const double x = v.get<double>();
      if (!std::isfinite(x) || x < s.min || x > s.max || (s.min_exclusive && x == s.min))
        throw ConfigError(origin, key, "expected a number in " + range_text(s) + ", got " + v.dump());
      return x;
    }
    case T::integer: {
      if (!v.is_number_integer()) throw ConfigError(origin, key, "expected an integer in " + range_text(s));
      const auto x = v.get<long long>();
      if (x < s.min || x > s.max || (s.min_exclusive && x == s.min))
        throw ConfigError(origin, key, "expected an integer in " + range_text(s) + ", got " + v.dump());
      return x;
    }
    case T::boolean:
      if (!v.is_boolean()) throw ConfigError(origin, key, "expected true or false, got " + v.dump());
      return v;
    case T::choice: {
      std::string all;
      for (auto& c : s.choices) all += (all.empty() ? "" : "|") + c;
      if (!v.is_string()) throw ConfigError(origin, key, "expected one of " + all + ", got " + v.dump());
      for (auto& c : s.choices)
        if (c == v.get<std::string>()) return v;
      throw ConfigError(origin, key, "expected one of " + all + ", got " + v.dump());
    }
  }
  return v;
}

}  // namespace

SolverOptions SolverOptions::resolve(const std::vector<OptionSpec>& specs, const nlohmann::json& given,
                                     const std::string& origin) {
  SolverOptions o;
  for (auto& s : specs) o.values_[s.key] = s.default_value;
  if (!given.is_object()) throw ConfigError(origin, "opt", "expected key=value pairs");
  for (auto& [k, v] : given.items()) {
    const OptionSpec* spec = nullptr;
    for (auto& s : specs)
      if (s.key == k) spec = &s;
    if (!spec) {
      std::string known;
      for (auto& s : specs) known += (known.empty() ? "" : ", ") + s.key;
      throw ConfigError(origin, "opt." + k, "unknown option; this solver takes: " + (known.empty() ? "none" : known));
    }
    // "--opt order=2" arrives as integer 2; a real option accepts it too.
    nlohmann::json val = check_value(*spec, v, origin);
    o.values_[k] = val;
    if (val != spec->default_value) o.given_[k] = val;
  }
  return o;
}

double SolverOptions::real(const std::string& key) const { return values_.at(key).get<double>(); }
int SolverOptions::integer(const std::string& key) const { return values_.at(key).get<int>(); }
bool SolverOptions::boolean(const std::string& key) const { return values_.at(key).get<bool>(); }
std::string SolverOptions::choice(const std::string& key) const { return values_.at(key).get<std::string>(); }

std::string SolverOptions::label(const std::string& solver) const {
  if (given_.empty()) return solver;
  std::string s = solver + "[";
  bool first = true;
  for (auto& [k, v] : given_.items()) {  // nlohmann::json objects iterate in key order
    s += (first ? "" : ",") + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
    first = false;
  }
  return s + "]";
}

}  // namespace hb
