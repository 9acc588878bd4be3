#include "harness/suites.hpp"

#include <algorithm>
#include <fstream>
#include <set>

#include "harness/paths.hpp"
#include "problems/json_text.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

using json = nlohmann::json;

SolverConfig parse_solver_config(const std::string& label, const std::string& origin) {
  SolverConfig c;
  c.label = label;
  const auto open = label.find('[');
  if (open == std::string::npos) {
    c.solver = label;
  } else {
    if (label.back() != ']' || open == 0)
      throw ConfigError(origin, "solvers", "expected NAME or NAME[key=value,...], got '" + label + "'");
    c.solver = label.substr(0, open);
    const std::string inner = label.substr(open + 1, label.size() - open - 2);
    std::size_t start = 0;
    while (start <= inner.size()) {
      const auto comma = inner.find(',', start);
      const std::string kv = inner.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (kv.find('=') == std::string::npos || kv.front() == '=')
        throw ConfigError(origin, "solvers", "expected key=value inside [...] of '" + label + "'");
      c.opts.push_back(kv);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  if (c.solver.empty() || c.solver.find_first_of(" /,") != std::string::npos)
    throw ConfigError(origin, "solvers", "expected a solver name, got '" + label + "'");
  return c;
}

std::vector<std::string> Suite::scenes_for(const std::string& tier) const {
  std::vector<std::string> s = scenes;
  if (auto it = tier_scenes.find(tier); it != tier_scenes.end())
    s.insert(s.end(), it->second.begin(), it->second.end());
  for (auto& r : runs)
    if (std::find(s.begin(), s.end(), r.scene) == s.end()) s.push_back(r.scene);
  return s;
}

const Suite* SuitesFile::find(const std::string& name) const {
  for (auto& s : suites)
    if (s.name == name) return &s;
  return nullptr;
}

std::string SuitesFile::suite_of(const std::string& scene) const {
  for (auto& s : suites) {
    if (!s.in_default) continue;
    for (auto& [tier, list] : s.tier_scenes)
      if (std::find(list.begin(), list.end(), scene) != list.end()) return s.name;
    if (std::find(s.scenes.begin(), s.scenes.end(), scene) != s.scenes.end()) return s.name;
  }
  return "";
}

std::string default_suites_path() { return problems_dir() + "/suites/suites.json"; }

namespace {

const std::vector<std::string> kTiers = {"quick", "standard", "thesis"};

std::vector<std::string> strings(const json& j, const std::string& file, const std::string& key) {
  if (!j.is_array()) throw ConfigError(file, key, "expected an array of strings");
  std::vector<std::string> v;
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_string() || j[i].get<std::string>().empty())
      throw ConfigError(file, key + "." + std::to_string(i), "expected a non-empty string");
    v.push_back(j[i].get<std::string>());
  }
  return v;
}

void check_tier(const std::string& tier, const std::string& file, const std::string& key) {
  if (std::find(kTiers.begin(), kTiers.end(), tier) == kTiers.end())
    throw ConfigError(file, key, "expected a tier name: quick, standard or thesis");
}

// fn(tier, value, key path) for each entry of the per-tier object j[key] ("why": a comment), after
// checking that it is an object and that each key names a tier.
template <class F>
void each_tier(const json& j, const std::string& key, const std::string& file, const std::string& expected, F fn) {
  if (!j.contains(key)) return;
  if (!j[key].is_object()) throw ConfigError(file, key, expected);
  for (auto& [tier, v] : j[key].items()) {
    if (tier == "why") continue;
    const std::string p = key + "." + tier;
    check_tier(tier, file, p);
    fn(tier, v, p);
  }
}

Suite parse_suite(const std::string& name, const json& j, const std::string& file) {
  const std::string p = "suites." + name;
  if (!j.is_object()) throw ConfigError(file, p, "expected an object");
  static const std::set<std::string> known = {"description", "ladder", "default", "scenes",
                                              "tier_scenes", "runs",   "solvers"};
  for (auto& [k, v] : j.items())
    if (!known.count(k)) throw ConfigError(file, p + "." + k, "unknown key");
  Suite s;
  s.name = name;
  s.description = j.value("description", "");
  if (j.contains("ladder") && !j["ladder"].is_boolean())
    throw ConfigError(file, p + ".ladder", "expected true or false");
  s.ladder = j.value("ladder", false);
  if (j.contains("default") && !j["default"].is_boolean())
    throw ConfigError(file, p + ".default", "expected true or false");
  s.in_default = j.value("default", true);
  if (j.contains("scenes")) s.scenes = strings(j["scenes"], file, p + ".scenes");
  if (j.contains("tier_scenes")) {
    if (!j["tier_scenes"].is_object()) throw ConfigError(file, p + ".tier_scenes", "expected {tier: [scenes]}");
    for (auto& [tier, list] : j["tier_scenes"].items()) {
      check_tier(tier, file, p + ".tier_scenes." + tier);
      s.tier_scenes[tier] = strings(list, file, p + ".tier_scenes." + tier);
    }
  }
  if (j.contains("runs")) {
    if (!j["runs"].is_array()) throw ConfigError(file, p + ".runs", "expected an array of {scene, n}");
    for (std::size_t i = 0; i < j["runs"].size(); ++i) {
      const json& r = j["runs"][i];
      const std::string rp = p + ".runs." + std::to_string(i);
      if (!r.is_object() || !r.contains("scene") || !r["scene"].is_string())
        throw ConfigError(file, rp, "expected {\"scene\": NAME, \"n\": N}");
      SuiteRun run{r["scene"].get<std::string>(), 0};
      if (r.contains("n")) {
        if (!r["n"].is_number_integer() || r["n"].get<int>() < 1)
          throw ConfigError(file, rp + ".n", "expected an integer N >= 1");
        run.n = r["n"].get<int>();
      }
      s.runs.push_back(run);
    }
  }
  if (j.contains("solvers")) s.solvers = strings(j["solvers"], file, p + ".solvers");
  for (auto& l : s.solvers) parse_solver_config(l, file);
  return s;
}

}  // namespace

bool SuitesFile::headline(const std::string& scene) const {
  return std::find(headline_scenes.begin(), headline_scenes.end(), scene) != headline_scenes.end();
}

SuitesFile load_suites(const std::string& path) {
  const json j = read_json_file(path);
  if (!j.is_object()) throw ConfigError(path, "", "expected a JSON object");
  SuitesFile f;
  f.path = path;
  static const std::set<std::string> known = {
      "description",  "source",           "suites", "default_suites", "solvers",     "particle_solvers", "seeds",
      "run_walltime", "accuracy_metrics", "budget", "scene_solvers",  "checkpoints", "headline_scenes"};
  for (auto& [k, v] : j.items())
    if (!known.count(k)) throw ConfigError(path, k, "unknown key");
  if (!j.contains("suites") || !j["suites"].is_object()) throw ConfigError(path, "suites", "expected {name: suite}");
  for (auto& [name, s] : j["suites"].items()) f.suites.push_back(parse_suite(name, s, path));
  if (j.contains("default_suites")) f.default_suites = strings(j["default_suites"], path, "default_suites");
  for (auto& d : f.default_suites)
    if (!f.find(d)) throw ConfigError(path, "default_suites", "unknown suite '" + d + "'");
  if (!j.contains("solvers") || !j["solvers"].is_object())
    throw ConfigError(path, "solvers", "expected {tier: [labels]}");
  for (auto& [tier, list] : j["solvers"].items()) {
    check_tier(tier, path, "solvers." + tier);
    f.tier_solvers[tier] = strings(list, path, "solvers." + tier);
    for (auto& l : f.tier_solvers[tier]) parse_solver_config(l, path);
  }
  each_tier(j, "scene_solvers", path, "expected {tier: {scene: [labels]}}",
            [&](const std::string& tier, const json& scenes, const std::string& tp) {
              if (!scenes.is_object()) throw ConfigError(path, tp, "expected {scene: [labels]}");
              for (auto& [scene, list] : scenes.items()) {
                const std::string p = tp + "." + scene;
                f.scene_solvers[tier][scene] = strings(list, path, p);
                for (auto& l : f.scene_solvers[tier][scene]) {
                  try {
                    parse_solver_config(l, path);
                  } catch (const ConfigError& e) {
                    throw ConfigError(path, p, e.expected());
                  }
                }
              }
            });
  if (j.contains("particle_solvers")) f.particle_solvers = strings(j["particle_solvers"], path, "particle_solvers");
  if (j.contains("headline_scenes")) f.headline_scenes = strings(j["headline_scenes"], path, "headline_scenes");
  if (j.contains("seeds")) {
    for (auto& [tier, list] : j["seeds"].items()) {
      check_tier(tier, path, "seeds." + tier);
      if (!list.is_array() || list.empty())
        throw ConfigError(path, "seeds." + tier, "expected a non-empty array of integers");
      for (auto& s : list) {
        if (!s.is_number_integer() || s.get<long long>() < 0)
          throw ConfigError(path, "seeds." + tier, "expected integers >= 0");
        f.tier_seeds[tier].push_back(s.get<int>());
      }
    }
  }
  if (j.contains("run_walltime"))
    for (auto& [tier, v] : j["run_walltime"].items()) {
      check_tier(tier, path, "run_walltime." + tier);
      if (!v.is_string()) throw ConfigError(path, "run_walltime." + tier, "expected \"HH:MM:SS\"");
      f.run_walltime[tier] = v.get<std::string>();
    }
  each_tier(j, "checkpoints", path, "expected {tier: checkpoints per run}",
            [&](const std::string& tier, const json& v, const std::string& p) {
              if (!v.is_number_integer() || v.get<int>() < 0) throw ConfigError(path, p, "expected an integer >= 0");
              f.checkpoints[tier] = v.get<int>();
            });
  each_tier(j, "budget", path, "expected {tier: {solver: {\"max_elements\": N}}}",
            [&](const std::string& tier, const json& solvers, const std::string& tp) {
              if (!solvers.is_object()) throw ConfigError(path, tp, "expected {solver: {\"max_elements\": N}}");
              for (auto& [solver, b] : solvers.items()) {
                if (solver == "why") continue;  // a comment
                const std::string p = tp + "." + solver;
                if (!b.is_object() || !b.contains("max_elements") || !b["max_elements"].is_number() ||
                    !(b["max_elements"].get<double>() > 0))
                  throw ConfigError(path, p, "expected {\"max_elements\": N > 0}");
                f.max_elements[tier][solver] = b["max_elements"].get<double>();
              }
            });
  if (j.contains("accuracy_metrics"))
    for (auto& [scene, v] : j["accuracy_metrics"].items()) {
      const std::string p = "accuracy_metrics." + scene;
      if (!v.is_object() || !v.contains("metric") || !v["metric"].is_string())
        throw ConfigError(path, p, "expected {\"metric\": NAME, \"target\": ERROR}");
      AccuracyMetric m;
      m.metric = v["metric"].get<std::string>();
      if (v.contains("target") && (!v["target"].is_number() || !(v["target"].get<double>() > 0)))
        throw ConfigError(path, p + ".target", "expected a positive number");
      m.target = v.value("target", 0.0);
      m.absolute = v.value("absolute", false);
      f.accuracy_metrics[scene] = m;
    }
  return f;
}

}  // namespace hb
