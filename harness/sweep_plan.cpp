#include "harness/sweep_plan.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "harness/paths.hpp"
#include "harness/registry.hpp"
#include "problems/json_text.hpp"
#include "problems/scene_loader.hpp"
#include "solvers/options.hpp"

namespace hb {

using json = nlohmann::json;

std::vector<std::string> split_labels(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  for (char c : s) {
    if (c == '[') ++depth;
    if (c == ']') --depth;
    if (c == ',' && depth == 0) {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

namespace {

PlanConfig check_config(const SolverConfig& c) {
  PlanConfig p{c, true, "", {}};
  const auto& reg = solver_registry();
  auto it = std::find_if(reg.begin(), reg.end(), [&](const SolverInfo& s) { return s.name == c.solver; });
  if (it == reg.end()) {
    const auto& planned = planned_solvers();
    const bool is_planned = std::find(planned.begin(), planned.end(), c.solver) != planned.end();
    if (!is_planned)
      throw ConfigError("command line", "solvers", "unknown solver '" + c.solver + "' in '" + c.label + "'");
    p.available = false;
    p.reason = "solver '" + c.solver + "' is not built yet";
    return p;
  }
  // Options are checked now (ConfigError, exit 2) rather than failing every run of the sweep.
  json given = json::object();
  for (auto& o : c.opts) {
    const auto eq = o.find('=');
    const std::string k = o.substr(0, eq), v = o.substr(eq + 1);
    given[k] = parse_value_text(v, "command line", "solvers " + c.label);
  }
  const SolverOptions resolved = SolverOptions::resolve(it->options, given, "configuration " + c.label);
  // Runs are stored under the runner's own label, so results and directories always agree.
  p.config.label = resolved.label(c.solver);
  return p;
}

std::vector<int> ints_of(const json& j) {
  std::vector<int> v;
  if (j.is_array())
    for (auto& x : j)
      if (x.is_number_integer() && x.get<int>() > 0) v.push_back(x.get<int>());
  return v;
}

struct SceneFacts {
  bool exists = false;
  int dim = 0, n = 0;
  std::vector<int> ladder;
  bool has_exact = false;
  double elements = 0;  // at n
  double t_end = 1;
  Scene scene;  // for the effects check: a solver without one of the scene's effects is skipped
};

SceneFacts scene_facts(const std::string& name, const std::string& tier, int n_override,
                       const std::vector<std::string>& sets) {
  SceneFacts f;
  const auto all = list_scenes(problems_dir());
  if (std::find(all.begin(), all.end(), name) == all.end()) return f;
  f.exists = true;
  const json raw = load_scene_json(name, problems_dir());
  if (raw.contains("tiers") && raw["tiers"].contains(tier))
    f.ladder = ints_of(raw["tiers"][tier].value("ladder", json::array()));
  const Scene s = load_scene(SceneRequest{name, problems_dir(), tier, n_override, sets});
  f.dim = s.dim;
  f.n = s.n;
  f.t_end = s.t_end;
  f.has_exact = s.initial && s.initial->exact(s) != nullptr;
  f.scene = s;
  const auto shape = s.grid_shape();
  f.elements = 1;
  for (int a = 0; a < s.dim; ++a) f.elements *= shape[a];
  return f;
}

std::string run_dir(const std::string& scene, const std::string& label, int n, int seed) {
  return scene + "/" + label + "/n" + std::to_string(n) + (seed >= 0 ? "_seed" + std::to_string(seed) : "");
}

}  // namespace

json SweepPlan::to_json() const {
  json j;
  j["tier"] = tier;
  j["configs"] = json::array();
  for (auto& c : configs)
    j["configs"].push_back({{"label", c.config.label},
                            {"solver", c.config.solver},
                            {"opts", c.config.opts},
                            {"available", c.available},
                            {"reason", c.reason},
                            {"only_scenes", c.only_scenes}});
  j["scenes"] = json::array();
  for (auto& s : scenes)
    j["scenes"].push_back({{"name", s.name},
                           {"suite", s.suite},
                           {"available", s.available},
                           {"reason", s.reason},
                           {"dimension", s.dim},
                           {"n", s.n},
                           {"ladder", s.ladder},
                           {"has_exact", s.has_exact}});
  j["runs"] = json::array();
  for (auto& r : runs)
    j["runs"].push_back({{"scene", r.scene},
                         {"suite", r.suite},
                         {"label", r.config.label},
                         {"solver", r.config.solver},
                         {"n", r.n},
                         {"seed", r.seed},
                         {"roles", r.roles},
                         {"dir", r.dir},
                         {"cost", r.cost},
                         {"checkpoint_every", r.checkpoint_every}});
  j["skipped"] = skipped;
  return j;
}

SweepPlan plan_sweep(const SweepOptions& opt, const SuitesFile& suites) {
  if (opt.tier != "quick" && opt.tier != "standard" && opt.tier != "thesis")
    throw ConfigError("command line", "tier", "expected quick, standard or thesis, got '" + opt.tier + "'");
  SweepPlan plan;
  plan.tier = opt.tier;

  // ---- suites and scenes ----
  std::vector<const Suite*> chosen;
  if (!opt.suite.empty()) {
    const Suite* s = suites.find(opt.suite);
    if (!s) {
      std::string known;
      for (auto& x : suites.suites) known += (known.empty() ? "" : ", ") + x.name;
      throw ConfigError("command line", "suite", "unknown suite '" + opt.suite + "'; expected one of " + known);
    }
    chosen.push_back(s);
  } else {
    for (auto& d : suites.default_suites) chosen.push_back(suites.find(d));
  }
  struct Want {
    std::string scene;
    const Suite* suite;
    int n;  // fixed N of a suite run, 0 = tier's
  };
  std::vector<Want> wants;
  auto listed = [&](const std::string& scene) {
    for (auto& w : wants)
      if (w.scene == scene) return true;
    return false;
  };
  for (const Suite* s : chosen) {
    for (auto& r : s->runs) wants.push_back({r.scene, s, r.n});
    for (auto& sc : s->scenes_for(opt.tier))
      if (!listed(sc)) wants.push_back({sc, s, 0});
  }
  if (!opt.scenes.empty()) {
    const auto all = list_scenes(problems_dir());
    std::vector<Want> filtered;
    for (auto& name : opt.scenes) {
      if (std::find(all.begin(), all.end(), name) == all.end())
        throw ConfigError("command line", "scenes", "unknown scene '" + name + "' (see hydrobench list scenes)");
      bool found = false;
      for (auto& w : wants)
        if (w.scene == name) {
          filtered.push_back(w);
          found = true;
        }
      if (!found) {
        // A scene named explicitly but listed in no chosen suite still runs (ladder if its suite has one).
        const Suite* s = suites.find(suites.suite_of(name));
        filtered.push_back({name, s, 0});
      }
    }
    wants = filtered;
  }

  // ---- configurations ----
  std::vector<std::string> labels;
  if (!opt.solvers.empty())
    labels = opt.solvers;
  else if (chosen.size() == 1 && !chosen[0]->solvers.empty())
    labels = chosen[0]->solvers;
  else if (auto it = suites.tier_solvers.find(opt.tier); it != suites.tier_solvers.end())
    labels = it->second;
  if (labels.empty()) throw ConfigError(suites.path, "solvers." + opt.tier, "no solver configurations for this tier");
  std::set<std::string> seen;
  for (auto& l : labels) {
    PlanConfig c = check_config(parse_solver_config(l));
    if (seen.insert(c.config.label).second) plan.configs.push_back(c);
  }
  // The tier's scene-specific configurations (the thesis' kernels on its KHI, say), unless the
  // command line or the suite named the configurations itself. A label the tier already runs on
  // every scene stays a whole column; one listed for several scenes is one column for all of them.
  const bool tier_list = opt.solvers.empty() && !(chosen.size() == 1 && !chosen[0]->solvers.empty());
  if (auto it = suites.scene_solvers.find(opt.tier); tier_list && it != suites.scene_solvers.end()) {
    const auto all = list_scenes(problems_dir());
    for (auto& [scene, list] : it->second) {
      if (std::find(all.begin(), all.end(), scene) == all.end())
        throw ConfigError(suites.path, "scene_solvers." + opt.tier + "." + scene,
                          "a scene of problems/ (see hydrobench list scenes)");
      if (!listed(scene)) continue;
      for (auto& l : list) {
        PlanConfig c = check_config(parse_solver_config(l, suites.path));
        auto have = std::find_if(plan.configs.begin(), plan.configs.end(),
                                 [&](const PlanConfig& x) { return x.config.label == c.config.label; });
        if (have == plan.configs.end()) {
          c.only_scenes = {scene};
          plan.configs.push_back(c);
        } else if (!have->only_scenes.empty() &&
                   std::find(have->only_scenes.begin(), have->only_scenes.end(), scene) == have->only_scenes.end()) {
          have->only_scenes.push_back(scene);
        }
      }
    }
  }

  // ---- runs ----
  int checkpoints = opt.checkpoints;
  if (checkpoints < 0) {
    auto it = suites.checkpoints.find(opt.tier);
    checkpoints = it == suites.checkpoints.end() ? 0 : it->second;
  }
  std::vector<int> seeds = {-1};
  if (!opt.seeds.empty())
    seeds = opt.seeds;  // named: each run says its seed, even a single one
  else if (auto it = suites.tier_seeds.find(opt.tier); it != suites.tier_seeds.end() && it->second.size() > 1)
    seeds = it->second;
  for (auto& w : wants) {
    PlanScene ps;
    ps.name = w.scene;
    ps.suite = w.suite ? w.suite->name : "";
    const int n_fixed = opt.n > 0 ? opt.n : w.n;
    const SceneFacts f = scene_facts(w.scene, opt.tier, n_fixed, opt.sets);
    if (!f.exists) {
      ps.available = false;
      ps.reason = "scene file problems/" + w.scene + ".json does not exist yet";
      plan.scenes.push_back(ps);
      continue;
    }
    ps.dim = f.dim;
    ps.n = f.n;
    ps.has_exact = f.has_exact;
    const bool ladder = w.suite && w.suite->ladder && w.n == 0 && (opt.n == 0 || opt.ladder_override);
    if (ladder) ps.ladder = opt.ladder_override ? opt.ladder : f.ladder;
    plan.scenes.push_back(ps);

    std::vector<int> ns = {ps.n};
    for (int n : ps.ladder)
      if (std::find(ns.begin(), ns.end(), n) == ns.end()) ns.push_back(n);
    for (auto& c : plan.configs) {
      if (!c.available) continue;
      if (!c.only_scenes.empty() &&
          std::find(c.only_scenes.begin(), c.only_scenes.end(), w.scene) == c.only_scenes.end())
        continue;  // by design, not a skip: the column belongs to other scenes
      if (c.config.solver == "exact" && !f.has_exact) {
        plan.skipped.push_back(w.scene + " / " + c.config.label + ": the scene has no exact solution");
        continue;
      }
      try {
        check_effects_supported(f.scene, find_solver(c.config.solver));
      } catch (const ConfigError& e) {
        plan.skipped.push_back(w.scene + " / " + c.config.label + ": " + e.expected());
        continue;
      }
      const bool particles =
          std::count(suites.particle_solvers.begin(), suites.particle_solvers.end(), c.config.solver) > 0;
      double cap = 0;
      if (auto t = suites.max_elements.find(opt.tier); t != suites.max_elements.end())
        if (auto b = t->second.find(c.config.solver); b != t->second.end()) cap = b->second;
      const std::size_t first_run = plan.runs.size();
      for (int n : ns) {
        const double elements = f.elements * std::pow(double(n) / ps.n, ps.dim);
        if (cap > 0 && elements > cap * (1 + 1e-9) && !suites.headline(w.scene)) {
          plan.skipped.push_back(w.scene + " / " + c.config.label + " / N=" + std::to_string(n) + ": " +
                                 std::to_string((long long)std::llround(elements)) + " elements, over the " + opt.tier +
                                 " tier's budget for " + c.config.solver + " (max_elements " +
                                 std::to_string((long long)cap) + " in suites.json)");
          continue;
        }
        for (int seed : (particles ? seeds : std::vector<int>{-1})) {
          PlannedRun r;
          r.scene = w.scene;
          r.suite = ps.suite;
          r.config = c.config;
          r.n = n;
          r.seed = seed;
          if (n == ps.n) r.roles.push_back("tier");
          if (std::count(ps.ladder.begin(), ps.ladder.end(), n)) r.roles.push_back("ladder");
          r.snapshots = n == ps.n;
          r.dir = run_dir(w.scene, c.config.label, n, seed);
          // Cells (or particles) times steps, with steps ~ N by the CFL condition.
          const double scale = std::pow(double(n) / ps.n, ps.dim);
          r.cost = f.elements * scale * n * (c.config.solver == "exact" ? 1e-3 : 1.0);
          r.elements = f.elements * scale;
          r.dim = ps.dim;
          if (checkpoints > 0 && c.config.solver != "exact") r.checkpoint_every = f.t_end / checkpoints;
          plan.runs.push_back(r);
        }
      }
      // The tier's N over the budget: the largest N that fits writes the snapshots instead, so the
      // report still shows this configuration's images (KHI, Sedov and blob slices), at that N.
      int tier_runs = 0, largest = 0;
      for (std::size_t k = first_run; k < plan.runs.size(); ++k) {
        tier_runs += plan.runs[k].n == ps.n;
        largest = std::max(largest, plan.runs[k].n);
      }
      if (tier_runs == 0 && largest > 0)
        for (std::size_t k = first_run; k < plan.runs.size(); ++k)
          if (plan.runs[k].n == largest) {
            plan.runs[k].roles.push_back("images");
            plan.runs[k].snapshots = true;
          }
    }
  }
  std::stable_sort(plan.runs.begin(), plan.runs.end(),
                   [](const PlannedRun& a, const PlannedRun& b) { return a.cost > b.cost; });
  return plan;
}

}  // namespace hb
