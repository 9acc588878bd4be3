#include "harness/check.hpp"

#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "harness/atomic_file.hpp"
#include "harness/sweep_results.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

using json = nlohmann::json;

std::vector<ToleranceRule> default_tolerances() {
  // Results are deterministic for a given build, so tolerances only need to absorb compiler and
  // platform differences; anything beyond them is a real change of the numerics.
  return {
      {"*_raw", "none", 0, 0, "raw values duplicate their normalised metric, which is guarded"},
      {"*_position_err_spacings", "abs_lower", 0.10, 0.05, "wave positions, in local mean spacings"},
      {"*_position_err", "abs_lower", 0.10, 1e-6, "wave position against the exact solution sampled alike"},
      {"*_width", "lower", 0.10, 0.05, "discontinuity widths in mean spacings: wider is more diffusive"},
      {"l1_*", "lower", 0.05, 1e-12, "L1 errors: 5% relative (absolute floor for the exact solver's zeros)"},
      {"mass_rel_err", "lower", 0.05, 1e-10, "conservation: round-off level is the floor"},
      {"energy_rel_err", "lower", 0.05, 1e-10, "conservation: round-off level is the floor"},
      {"momentum_err", "lower", 0.05, 1e-10, "conservation (walls exert forces: a stable, deterministic value)"},
      {"angular_momentum_err", "lower", 0.05, 1e-10, "angular momentum about the vortex centre"},
      {"vphi_peak_retention", "higher", 0, 0.01, "normalised peak: absolute 0.01"},
      {"density_jump", "higher", 0, 0.01, "normalised peak: absolute 0.01"},
      {"density_max", "higher", 0, 0.02, "largest element density / rho0"},
      {"shock_radius_rel_err", "abs_lower", 0.10, 0.005, "Sedov shock radius"},
      {"mode_amplitude_rel_err", "abs_lower", 0.10, 0.005, "KHI amplitude against the converged reference"},
      {"pressure_deviation_max", "lower", 0.05, 1e-9, "cold flow: max |P/P0 - 1|"},
      {"internal_energy_drift", "abs_lower", 0.05, 1e-9, "cold flow: spurious heating"},
      {"*", "none", 0, 0, "reported, not guarded (peaks of Noh, amplitudes, growth rates, fractions)"},
  };
}

bool glob_match(const std::string& p, const std::string& s) {
  // Iterative '*' matching with backtracking to the last star.
  std::size_t i = 0, j = 0, star = std::string::npos, mark = 0;
  while (j < s.size()) {
    if (i < p.size() && p[i] == s[j]) {
      ++i;
      ++j;
    } else if (i < p.size() && p[i] == '*') {
      star = i++;
      mark = j;
    } else if (star != std::string::npos) {
      i = star + 1;
      j = ++mark;
    } else {
      return false;
    }
  }
  while (i < p.size() && p[i] == '*') ++i;
  return i == p.size();
}

std::vector<ToleranceRule> parse_tolerances(const json& j, const std::string& file) {
  if (!j.is_array())
    throw ConfigError(file, "tolerances", "expected an array of {match, direction, relative, absolute}");
  std::vector<ToleranceRule> v;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const json& r = j[i];
    const std::string p = "tolerances." + std::to_string(i);
    if (!r.is_object() || !r.contains("match") || !r["match"].is_string())
      throw ConfigError(file, p + ".match", "expected a glob string");
    ToleranceRule t;
    t.match = r["match"].get<std::string>();
    t.direction = r.value("direction", "none");
    if (t.direction != "lower" && t.direction != "higher" && t.direction != "abs_lower" && t.direction != "none")
      throw ConfigError(file, p + ".direction", "expected lower, higher, abs_lower or none");
    for (const char* k : {"relative", "absolute"})
      if (r.contains(k) && (!r[k].is_number() || r[k].get<double>() < 0))
        throw ConfigError(file, p + "." + k, "expected a number >= 0");
    t.relative = r.value("relative", 0.0);
    t.absolute = r.value("absolute", 0.0);
    t.why = r.value("why", "");
    v.push_back(t);
  }
  return v;
}

const ToleranceRule* find_rule(const std::vector<ToleranceRule>& rules, const std::string& metric) {
  for (auto& r : rules)
    if (glob_match(r.match, metric)) return &r;
  return nullptr;
}

namespace {

std::string key_of(const std::string& scene, const std::string& label, int n, int seed) {
  return scene + " · " + label + " · N=" + std::to_string(n) + (seed >= 0 ? " · seed " + std::to_string(seed) : "");
}

std::string num(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

std::string iso_now() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

json rules_json(const std::vector<ToleranceRule>& rules) {
  json a = json::array();
  for (auto& r : rules)
    a.push_back({{"match", r.match},
                 {"direction", r.direction},
                 {"relative", r.relative},
                 {"absolute", r.absolute},
                 {"why", r.why}});
  return a;
}

}  // namespace

CheckResult check_against_baseline(const std::string& results_path, const json& baseline, const std::string& file) {
  if (!baseline.is_object() || !baseline.contains("entries") || !baseline["entries"].is_array())
    throw ConfigError(file, "entries", "expected a baseline made by `hydrobench baseline update`");
  const auto rules = parse_tolerances(baseline.value("tolerances", json::array()), file);
  const SweepData d = load_sweep_data(results_path);
  CheckResult res;
  for (auto& e : baseline["entries"]) {
    const std::string scene = e.value("scene", ""), label = e.value("label", "");
    const int n = e.value("n", 0), seed = e.value("seed", -1);
    const std::string id = key_of(scene, label, n, seed);
    const RunRef* r = d.find(scene, label, n, seed);
    const std::string was = e.value("status", "completed");
    if (!r || !r->results) {
      res.worse.push_back(
          {id, "", 0, 0, id + ": in the baseline but not in the results" + (r ? " (" + r->status + ")" : "")});
      continue;
    }
    ++res.runs_compared;
    const std::string now = r->status;
    if (was == "completed" && now != "completed") {
      const std::string err = r->results->value("error", "");
      res.worse.push_back({id, "", 0, 0, id + ": passed before, now " + now + (err.empty() ? "" : ": " + err)});
      continue;
    }
    if (was != "completed" && now == "completed")
      res.better.push_back({id, "", 0, 0, id + ": " + was + " before, completed now"});
    if (!e.contains("metrics")) continue;
    for (auto& [name, bv] : e["metrics"].items()) {
      if (!bv.is_number()) continue;
      const ToleranceRule* rule = find_rule(rules, name);
      if (!rule || rule->direction == "none") {
        ++res.metrics_unguarded;
        continue;
      }
      ++res.metrics_compared;
      const double b = bv.get<double>();
      const double c = run_metric(*r->results, name);
      const double tol = std::max(rule->relative * std::abs(b), rule->absolute);
      std::string tol_text = rule->relative > 0 ? num(100 * rule->relative) + "% relative" : "";
      if (rule->absolute > 0 && (tol_text.empty() || rule->absolute >= rule->relative * std::abs(b)))
        tol_text = "absolute " + num(rule->absolute);
      if (!std::isfinite(c)) {
        res.worse.push_back({id, name, b, c, id + ": " + name + " " + num(b) + " -> missing or not finite"});
        continue;
      }
      // worsening > 0 means worse in the rule's direction.
      double worsening = 0;
      if (rule->direction == "lower")
        worsening = c - b;
      else if (rule->direction == "higher")
        worsening = b - c;
      else
        worsening = std::abs(c) - std::abs(b);
      const std::string change =
          b != 0 ? " (" + std::string(c >= b ? "+" : "") + num(100 * (c - b) / std::abs(b)) + "%)" : "";
      if (worsening > tol)
        res.worse.push_back({id, name, b, c,
                             id + ": " + name + " " + num(b) + " -> " + num(c) + change +
                                 ", worse than the tolerance (" + rule->direction + " is better, " + tol_text + ")"});
      else if (-worsening > tol && tol > 0)
        res.better.push_back({id, name, b, c, id + ": " + name + " " + num(b) + " -> " + num(c) + change});
    }
  }
  return res;
}

json make_baseline(const std::string& results_path, const json& previous) {
  const SweepData d = load_sweep_data(results_path);
  json b;
  b["schema"] = "hydrobench.baseline/1";
  b["description"] =
      "Regression baseline: per run, its status and summary metrics. `hydrobench check RESULTS --baseline THIS` lists "
      "every metric worse than its tolerance (first matching rule in `tolerances`: allowed worsening = max(relative * "
      "|baseline|, absolute), in the rule's direction) and every run that completed here and fails now. Rewrite with "
      "`hydrobench baseline update RESULTS --out THIS` on purpose only.";
  std::vector<ToleranceRule> rules = default_tolerances();
  if (previous.is_object() && previous.contains("tolerances"))
    rules = parse_tolerances(previous["tolerances"], "previous baseline");
  b["tolerances"] = rules_json(rules);
  const json& M = d.merged;
  b["made_from"] = {{"created", iso_now()},
                    {"results", results_path},
                    {"tier", d.tier},
                    {"build", M.contains("build") ? M["build"] : json(nullptr)},
                    {"machine", M.contains("machine") ? M["machine"] : json(nullptr)}};
  b["entries"] = json::array();
  for (auto& r : d.runs) {
    if (!r.results) continue;
    json e = {{"scene", r.scene}, {"label", r.label}, {"n", r.n}, {"status", r.status}};
    if (r.seed >= 0) e["seed"] = r.seed;
    json m = json::object();
    if (r.results->contains("summary"))
      for (auto& [k, v] : (*r.results)["summary"].items())
        if (v.is_number() && std::isfinite(v.get<double>())) m[k] = v;
    e["metrics"] = m;
    e["cpu_seconds"] = r.results->value("cpu_seconds", 0.0);  // informational: never checked
    b["entries"].push_back(e);
  }
  return b;
}

int check_cli(const std::vector<std::string>& a) {
  std::string results, baseline;
  bool quiet = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] == "--baseline" && i + 1 < a.size())
      baseline = a[++i];
    else if (a[i].rfind("--baseline=", 0) == 0)
      baseline = a[i].substr(11);
    else if (a[i] == "--quiet")
      quiet = true;
    else if (a[i].rfind("--", 0) == 0)
      throw ConfigError("command line", a[i], "unknown argument to check; expected RESULTS --baseline FILE");
    else if (results.empty())
      results = a[i];
    else
      throw ConfigError("command line", a[i], "unexpected argument");
  }
  if (results.empty() || baseline.empty())
    throw ConfigError("command line", "check", "expected RESULTS --baseline FILE");
  const json base = read_json_file_or_throw(baseline);
  const CheckResult r = check_against_baseline(results, base, baseline);
  for (auto& f : r.worse) std::cout << "WORSE  " << f.what << "\n";
  if (!quiet)
    for (auto& f : r.better) std::cout << "better " << f.what << "\n";
  std::cout << "check: " << r.runs_compared << " runs, " << r.metrics_compared << " guarded metrics ("
            << r.metrics_unguarded
            << " reported only): " << (r.ok() ? "no regressions" : std::to_string(r.worse.size()) + " regression(s)")
            << (r.better.empty() ? "" : "; " + std::to_string(r.better.size()) + " improvement(s) beyond tolerance")
            << "\n";
  return r.ok() ? 0 : 1;
}

int baseline_cli(const std::vector<std::string>& a) {
  if (a.empty() || a[0] != "update")
    throw ConfigError("command line", "baseline", "expected `baseline update RESULTS --out FILE`");
  std::string results, out;
  for (std::size_t i = 1; i < a.size(); ++i) {
    if (a[i] == "--out" && i + 1 < a.size())
      out = a[++i];
    else if (a[i].rfind("--out=", 0) == 0)
      out = a[i].substr(6);
    else if (a[i].rfind("--", 0) == 0)
      throw ConfigError("command line", a[i], "unknown argument to baseline update");
    else if (results.empty())
      results = a[i];
    else
      throw ConfigError("command line", a[i], "unexpected argument");
  }
  if (results.empty() || out.empty())
    throw ConfigError("command line", "baseline", "expected `baseline update RESULTS --out FILE`");
  json previous = nullptr;
  if (std::filesystem::exists(out)) previous = read_json_file_or_throw(out);
  const json b = make_baseline(results, previous);
  write_file_atomic(out, b.dump(1) + "\n");
  std::cout << "baseline: " << b["entries"].size() << " runs -> " << out << "\n";
  return 0;
}

}  // namespace hb
