// Solver options (`--opt key=value`): each solver declares its OptionSpecs; the harness validates
// user values against them (type, range, choices) and hands the solver a fully resolved set.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solvers/common/errors.hpp"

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
  const nlohmann::json& all() const { return values_; }        // every option, defaults included
  const nlohmann::json& non_default() const { return given_; } // what the user changed
  std::string label(const std::string& solver) const;         // "sph[formulation=tsph,kernel=quintic]"

 private:
  nlohmann::json values_ = nlohmann::json::object();
  nlohmann::json given_ = nlohmann::json::object();
};

}  // namespace hb
