// Solver options (`--opt key=value`): each solver declares its options in one OptionTable, bound to the
// members of its Settings; the harness validates user values against the table's OptionSpecs (type,
// range, choices) and the table turns the resolved values into the solver's Settings.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "problems/vocabulary/errors.hpp"

namespace hb {

struct OptionSpec {
  enum class Type { real, integer, boolean, choice };
  std::string key;
  Type type = Type::real;
  nlohmann::json default_value;
  std::string help;
  double min = -1e300, max = 1e300;  // real/integer: allowed closed range ...
  bool min_exclusive = false;        // ... or (min, max] when set
  std::vector<std::string> choices;  // choice
};

class SolverOptions {
 public:
  SolverOptions() = default;
  // Validates `given` (key -> JSON value) against `specs`; unknown keys and bad values throw ConfigError
  // naming `origin` ("command line" or a file). Defaults fill the rest.
  static SolverOptions resolve(const std::vector<OptionSpec>& specs, const nlohmann::json& given,
                               const std::string& origin = "command line");
  double real(const std::string& key) const;
  int integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  std::string choice(const std::string& key) const;
  const nlohmann::json& all() const { return values_; }         // every option, defaults included
  const nlohmann::json& non_default() const { return given_; }  // what the user changed
  std::string label(const std::string& solver) const;           // "sph[formulation=tsph,kernel=quintic]"

 private:
  nlohmann::json values_ = nlohmann::json::object();
  nlohmann::json given_ = nlohmann::json::object();
};

// The allowed range of a real or integer option: [min, max], or (min, max] with open_below.
struct Range {
  double min = -1e300, max = 1e300;
  bool open_below = false;
};
inline Range closed(double lo, double hi) { return {lo, hi, false}; }
inline Range above(double lo, double hi) { return {lo, hi, true}; }  // (lo, hi]

// One solver's options, each key written once: its range or choices, its help text and the member of
// `S` it sets. The default is that member's value in the `defaults` the table is made with (normally
// S{}, so a default is written once, where the Settings struct declares the member).
template <class S>
class OptionTable {
 public:
  explicit OptionTable(S defaults = S{}) : defaults_(std::move(defaults)) {}

  OptionTable& real(std::string key, double S::*member, Range r, std::string help) {
    add(std::move(key), OptionSpec::Type::real, defaults_.*member, std::move(help), r);
    set_.push_back([member, k = specs_.back().key](S& s, const SolverOptions& o) { s.*member = o.real(k); });
    return *this;
  }
  OptionTable& integer(std::string key, int S::*member, Range r, std::string help) {
    add(std::move(key), OptionSpec::Type::integer, defaults_.*member, std::move(help), r);
    set_.push_back([member, k = specs_.back().key](S& s, const SolverOptions& o) { s.*member = o.integer(k); });
    return *this;
  }
  OptionTable& boolean(std::string key, bool S::*member, std::string help) {
    add(std::move(key), OptionSpec::Type::boolean, defaults_.*member, std::move(help), Range{});
    set_.push_back([member, k = specs_.back().key](S& s, const SolverOptions& o) { s.*member = o.boolean(k); });
    return *this;
  }
  // A choice among named values of the member's type (an enum, or a bool or int the names encode).
  template <class E>
  OptionTable& choice(std::string key, E S::*member, std::vector<std::pair<std::string, E>> names, std::string help) {
    const std::string* def = nullptr;
    for (auto& [n, v] : names)
      if (v == defaults_.*member && !def) def = &n;
    if (!def) throw std::logic_error("option '" + key + "': the default of the member has no name");
    add(std::move(key), OptionSpec::Type::choice, *def, std::move(help), Range{});
    for (auto& [n, v] : names) specs_.back().choices.push_back(n);
    set_.push_back([member, names, k = specs_.back().key](S& s, const SolverOptions& o) {
      const std::string c = o.choice(k);
      for (auto& [n, v] : names)
        if (n == c) s.*member = v;
    });
    return *this;
  }
  // A check across options, run on the assembled settings (throws ConfigError).
  OptionTable& check(std::function<void(const S&)> f) {
    checks_.push_back(std::move(f));
    return *this;
  }

  const std::vector<OptionSpec>& specs() const { return specs_; }
  // The defaults with every option of `o` (resolved against specs()) applied.
  S settings(const SolverOptions& o) const {
    S s = defaults_;
    for (auto& f : set_) f(s, o);
    for (auto& c : checks_) c(s);
    return s;
  }

 private:
  void add(std::string key, OptionSpec::Type type, nlohmann::json def, std::string help, Range r) {
    OptionSpec spec;
    spec.key = std::move(key);
    spec.type = type;
    spec.default_value = std::move(def);
    spec.help = std::move(help);
    spec.min = r.min;
    spec.max = r.max;
    spec.min_exclusive = r.open_below;
    specs_.push_back(std::move(spec));
  }

  S defaults_;
  std::vector<OptionSpec> specs_;
  std::vector<std::function<void(S&, const SolverOptions&)>> set_;
  std::vector<std::function<void(const S&)>> checks_;
};

}  // namespace hb
