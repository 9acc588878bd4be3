// Metrics over the solver-neutral Snapshot, exactly as PROBLEMS.md defines them. Every metric reads
// only the snapshot, the scene and the scene's exact solution, so every metric serves every solver.
// Peaks and crossing positions read from binned or interpolated profiles are also evaluated on the
// exact solution sampled at the same element positions, and reported relative to that ("normalised"),
// so the `exact` pseudo-solver scores perfectly; `_raw` values compare with the analytic numbers.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "problems/scene.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

struct MetricContext {
  const Scene& scene;
  const Snapshot& snap;        // state at time t
  const Snapshot& initial;     // state at t = 0 (same solver)
  const ExactSolution* exact;  // nullptr if the scene has none
  double t;
};

struct MetricInfo {
  std::string name;
  std::string help;
  bool needs_exact = false;
  // Writes one or more values (name, name_raw, ...) into out.
  std::function<void(const MetricContext&, const nlohmann::json& params, nlohmann::json& out)> eval;
};

const std::vector<MetricInfo>& metric_registry();
// Metrics computed from the whole series of outputs (growth rates, t_half, reference comparisons).
const std::vector<std::string>& series_metric_names();

// Throws ConfigError for an unknown metric name.
void validate_metrics(const Scene& scene);
// All requested per-output metrics plus conservation errors, as a JSON object.
// A metric that cannot be evaluated on this snapshot (no elements left in the domain, no wave to
// find) is not fatal: its value is null and `errors` (if given) maps its name to the reason.
nlohmann::json evaluate_metrics(const MetricContext& ctx, nlohmann::json* errors = nullptr);
// Adds series metrics (e.g. mode_growth_rate, t_half) into `summary` from results["outputs"].
void evaluate_series_metrics(const Scene& scene, const nlohmann::json& outputs, nlohmann::json& summary,
                             const std::string& reference_dir);

// Conservation sums of a snapshot (used by metrics and tests).
struct Totals {
  double mass = 0, energy = 0;
  Vec3 momentum{0, 0, 0};
};
Totals totals(const Snapshot& s, double gamma);

}  // namespace hb
