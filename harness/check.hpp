// The regression guard. A baseline (reports/baselines/quick.json) holds, per run (scene,
// configuration, N, seed), its status and summary metrics, plus the tolerance rules: for each
// metric-name pattern a direction (lower / higher / abs_lower is better, or none = not guarded)
// and the allowed worsening max(relative * |baseline|, absolute). `hydrobench check` compares a
// sweep (or one run) with it and lists every metric that got worse than its tolerance and every
// run that passed before and fails now; `hydrobench baseline update` rewrites it on purpose.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hb {

struct ToleranceRule {
  std::string match;      // glob on the metric name: '*' matches any run of characters
  std::string direction;  // "lower", "higher", "abs_lower", "none"
  double relative = 0, absolute = 0;
  std::string why;
};

// The rules a new baseline starts with (first match wins).
std::vector<ToleranceRule> default_tolerances();
std::vector<ToleranceRule> parse_tolerances(const nlohmann::json& j, const std::string& file);
const ToleranceRule* find_rule(const std::vector<ToleranceRule>& rules, const std::string& metric);
bool glob_match(const std::string& pattern, const std::string& name);

struct Finding {
  std::string run;     // "sod_toro1 · cartesian · N=128"
  std::string metric;  // "" for a status change
  double baseline = 0, current = 0;
  std::string what;  // one line for the listing
};

struct CheckResult {
  std::vector<Finding> worse;   // regressions: exit status 1 when non-empty
  std::vector<Finding> better;  // improvements beyond tolerance (a hint to update the baseline)
  int runs_compared = 0, metrics_compared = 0, metrics_unguarded = 0;
  bool ok() const { return worse.empty(); }
};

// results: a loaded sweep or run (see sweep_results.hpp); baseline: the baseline document.
CheckResult check_against_baseline(const std::string& results_path, const nlohmann::json& baseline,
                                   const std::string& baseline_file = "baseline");

// A baseline document from a sweep or run; tolerances kept from `previous` when it has them.
nlohmann::json make_baseline(const std::string& results_path, const nlohmann::json& previous);

// `hydrobench check RESULTS --baseline FILE` (0 ok, 1 regressions, 2 bad input).
int check_cli(const std::vector<std::string>& args);
// `hydrobench baseline update RESULTS --out FILE`.
int baseline_cli(const std::vector<std::string>& args);

}  // namespace hb
