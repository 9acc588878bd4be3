// One reader for the three command lines (`run`, `sweep`, `reference`): every flag is declared once
// with its kind; `--flag value` and `--flag=value` are the same (the second form is the one for a value
// that starts with '-', e.g. --x=-1:1:9); a flag without a value takes none; a repeatable flag
// collects its values in order; a single-valued flag given twice, an unknown flag, a missing value and
// a stray argument are ConfigErrors ("command line", the flag, what was expected: exit 2).
#pragma once
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hb {

struct FlagSpec {
  enum class Kind { value, repeated, boolean };
  FlagSpec(std::string n, Kind k = Kind::value, std::string a = {})
      : name(std::move(n)), kind(k), alias(std::move(a)) {}
  std::string name;  // "--solver"
  Kind kind;
  std::string alias;  // "-j"
};

class Args {
 public:
  // `positionals`: how many plain arguments the command takes (a scene name: 1); `help`: where the
  // valid flags are listed, for the unknown-flag message.
  Args(const std::vector<std::string>& args, const std::vector<FlagSpec>& flags, std::size_t positionals,
       const std::string& help);
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::optional<std::string> get(const std::string& name) const;
  const std::vector<std::string>& all(const std::string& name) const;  // a repeated flag's values
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positionals_;
};

// Values, each a ConfigError("command line", key, ...) when malformed.
double parse_number(const std::string& key, const std::string& v);  // finite
long long parse_count(const std::string& key, const std::string& v, long long lo, long long hi);
double parse_walltime(const std::string& v);  // HH:MM:SS, positive, in seconds

}  // namespace hb
