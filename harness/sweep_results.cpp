#include "harness/sweep_results.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <string_view>

#include "problems/json_text.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace fs = std::filesystem;
using json = nlohmann::json;

bool RunRef::has_role(const std::string& r) const { return std::find(roles.begin(), roles.end(), r) != roles.end(); }

bool ConfigColumn::covers(const std::string& scene) const {
  return only_scenes.empty() || std::find(only_scenes.begin(), only_scenes.end(), scene) != only_scenes.end();
}

std::vector<const ConfigColumn*> SweepData::columns_for(const std::vector<std::string>& scenes) const {
  std::vector<const ConfigColumn*> v;
  for (auto& c : configs)
    if (std::any_of(scenes.begin(), scenes.end(), [&](const std::string& s) { return c.covers(s); })) v.push_back(&c);
  return v;
}

json read_json_file_or_throw(const std::string& path) { return read_json_file(path); }

double run_metric(const json& R, const std::string& name, double t) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!R.is_object()) return nan;
  if (t < 0) {
    if (R.contains("summary") && R["summary"].is_object() && R["summary"].contains(name) &&
        R["summary"][name].is_number())
      return R["summary"][name].get<double>();
    return nan;
  }
  const json* best = nullptr;
  double bd = 1e300;
  if (R.contains("outputs"))
    for (auto& o : R["outputs"]) {
      const double d = std::abs(o.value("time", 0.0) - t);
      if (d < bd) {
        bd = d;
        best = &o;
      }
    }
  // An output more than 1% of t away is not "at t" (e.g. a quick tier that stops earlier).
  if (!best || bd > 0.01 * std::max(1e-12, std::abs(t)) + 1e-12) return nan;
  const json& m = (*best)["metrics"];
  if (!m.contains(name) || !m[name].is_number()) return nan;
  return m[name].get<double>();
}

// seed -1: the unseeded run, or where the tier runs the particle codes once per seed (standard,
// thesis) and there is none, the run of the least seed (as the images take it).
const RunRef* SweepData::find(const std::string& scene, const std::string& label, int n, int seed) const {
  const RunRef* first_seed = nullptr;
  for (auto& r : runs) {
    if (r.scene != scene || r.label != label) continue;
    if (!(n == 0 ? r.has_role("tier") : r.n == n)) continue;
    if (r.seed == seed) return &r;
    if (seed < 0 && r.seed >= 0 && (!first_seed || r.seed < first_seed->seed)) first_seed = &r;
  }
  return first_seed;
}

std::vector<const RunRef*> SweepData::ladder(const std::string& scene, const std::string& label) const {
  // One run per N: the unseeded one, else the least seed that completed there, else the least seed
  // (whose status the tables then show). A tier run in pieces leaves some seeds interrupted at their
  // walltime while others of the same N completed; the least seed alone would show the N as
  // interrupted although it was measured.
  std::map<int, const RunRef*> at;
  auto better = [](const RunRef* a, const RunRef& b) {  // b replaces a
    if ((a->seed < 0) != (b.seed < 0)) return b.seed < 0;
    const bool ca = a->status == "completed", cb = b.status == "completed";
    if (ca != cb) return cb;
    return b.seed < a->seed;
  };
  for (auto& r : runs)
    if (r.scene == scene && r.label == label && r.results) {
      auto it = at.find(r.n);
      if (it == at.end() || better(it->second, r)) at[r.n] = &r;
    }
  std::vector<const RunRef*> v;
  for (auto& [n, r] : at) v.push_back(r);
  return v;
}

const json* SweepData::scene_info(const std::string& scene) const {
  if (!merged.contains("scenes")) return nullptr;
  for (auto& s : merged["scenes"])
    if (s.value("name", "") == scene) return &s;
  return nullptr;
}

std::vector<std::string> SweepData::scene_names() const {
  std::vector<std::string> v;
  if (merged.contains("scenes"))
    for (auto& s : merged["scenes"]) v.push_back(s.value("name", ""));
  for (auto& r : runs)
    if (std::find(v.begin(), v.end(), r.scene) == v.end()) v.push_back(r.scene);
  return v;
}

std::string SweepData::path_of(const RunRef& r, const std::string& file) const {
  return (fs::path(dir) / r.dir / file).string();
}

namespace {

// A results file is input like any other: report reads what a user (or anyone who mails one)
// hands it, so every field the report uses is checked for its type here, and names that become
// file names are plain. `where` is the key path of this run in `file`.
std::string text_field(const json& j, const char* key, const std::string& file, const std::string& where,
                       const std::string& fallback) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_string()) throw ConfigError(file, where + key, "a string");
  return j[key].get<std::string>();
}

long long int_field(const json& j, const char* key, const std::string& file, const std::string& where,
                    long long fallback, long long lo, long long hi) {
  if (!j.contains(key)) return fallback;
  const json& v = j[key];
  if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi)
    throw ConfigError(file, where + key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v.get<long long>();
}

bool plain_file_name(const std::string& n) {
  if (n.empty() || n.size() > 200 || n[0] == '.' || n[0] == '-') return false;
  for (char c : n)
    if (!(std::isalnum((unsigned char)c) || c == '_' || c == '-' || c == '.' || c == '+')) return false;
  return true;
}

// A label is a solver name and its non-default options (runner: opts.label()). It reaches figure
// titles, file names, HTML and Markdown, so nothing else is allowed in it.
bool plain_label(const std::string& l) {
  if (l.empty() || l.size() > 400) return false;
  for (char c : l)
    if (!(std::isalnum((unsigned char)c) || std::string_view("_.,=+-[]:/").find(c) != std::string_view::npos))
      return false;
  return true;
}

// Run directories are relative and stay below the sweep's directory.
bool safe_relative_dir(const std::string& d) {
  if (d.empty() || d == ".") return true;
  const fs::path p(d);
  if (p.is_absolute()) return false;
  for (auto& part : p)
    if (part == ".." || part.string().empty()) return false;
  for (char c : d)
    if ((unsigned char)c < 0x20) return false;
  return true;
}

}  // namespace

void check_results_object(const json& R, const std::string& file, const std::string& where) {
  if (!R.is_object()) throw ConfigError(file, where, "a run's results object");
  if (R.contains("outputs")) {
    if (!R["outputs"].is_array()) throw ConfigError(file, where + "outputs", "an array of outputs");
    for (std::size_t i = 0; i < R["outputs"].size(); ++i) {
      const json& o = R["outputs"][i];
      const std::string w = where + "outputs." + std::to_string(i);
      if (!o.is_object()) throw ConfigError(file, w, "an output object");
      if (o.contains("time") && !o["time"].is_number()) throw ConfigError(file, w + ".time", "a number");
      if (o.contains("metrics") && !o["metrics"].is_object()) throw ConfigError(file, w + ".metrics", "an object");
      if (o.contains("snapshot") && (!o["snapshot"].is_string() || !plain_file_name(o["snapshot"].get<std::string>())))
        throw ConfigError(file, w + ".snapshot", "a plain file name in the run's directory");
    }
  }
  for (const char* k : {"summary", "phase_seconds", "counters", "options", "options_non_default", "scene_effective"})
    if (R.contains(k) && !R[k].is_object() && !R[k].is_null()) throw ConfigError(file, where + k, "an object");
  for (const char* k : {"scene", "label", "solver", "status", "tier", "error"})
    if (R.contains(k) && !R[k].is_string() && !R[k].is_null()) throw ConfigError(file, where + k, "a string");
  for (const char* k : {"steps", "element_updates", "cpu_seconds", "wall_seconds", "updates_per_cpu_second", "n"})
    if (R.contains(k) && !R[k].is_number() && !R[k].is_null()) throw ConfigError(file, where + k, "a number");
}

namespace {

RunRef ref_of(const json& run, const json* results, const std::string& file, const std::string& where) {
  if (!run.is_object()) throw ConfigError(file, where.empty() ? "" : where.substr(0, where.size() - 1), "a run object");
  if (results) check_results_object(*results, file, where.empty() ? "" : where + "results.");
  RunRef r;
  r.scene = text_field(run, "scene", file, where, "");
  if (!plain_file_name(r.scene))
    throw ConfigError(file, where + "scene",
                      "a plain scene name (letters, digits, '_', '-', '.', '+'), got \"" + r.scene + "\"");
  r.label = text_field(run, "label", file, where, "");
  if (!plain_label(r.label))
    throw ConfigError(file, where + "label",
                      "a solver label such as sph[kernel=quintic,cfl=0.3] (letters, digits and _ . , = + - [ ] : /)");
  r.solver = text_field(run, "solver", file, where, "");
  r.suite = text_field(run, "suite", file, where, "");
  r.n = (int)int_field(run, "n", file, where, 0, 0, 1 << 20);
  r.seed = (int)int_field(run, "seed", file, where, -1, -1, 1LL << 31);
  r.dir = text_field(run, "dir", file, where, "");
  if (!safe_relative_dir(r.dir))
    throw ConfigError(file, where + "dir", "a relative directory below the sweep's, got \"" + r.dir + "\"");
  const std::string fallback = results ? text_field(*results, "status", file, where, "failed") : "not_run";
  r.status = text_field(run, "status", file, where, fallback);
  if (run.contains("roles")) {
    if (!run["roles"].is_array()) throw ConfigError(file, where + "roles", "an array of strings");
    for (auto& x : run["roles"]) {
      if (!x.is_string()) throw ConfigError(file, where + "roles", "an array of strings");
      r.roles.push_back(x.get<std::string>());
    }
  }
  r.results = results;
  return r;
}

}  // namespace

SweepData load_sweep_data(const std::string& path) {
  SweepData d;
  fs::path file = path;
  if (fs::is_directory(file)) file /= "results.json";
  d.dir = file.parent_path().string();
  if (d.dir.empty()) d.dir = ".";
  d.merged = read_json_file_or_throw(file.string());
  if (!d.merged.is_object()) throw ConfigError(file.string(), "", "expected a results object");
  const std::string f = file.string();
  try {
    if (d.merged.contains("runs")) {
      if (!d.merged["runs"].is_array()) throw ConfigError(f, "runs", "expected an array");
      d.tier = text_field(d.merged, "tier", f, "", "");
      for (std::size_t i = 0; i < d.merged["runs"].size(); ++i) {
        const json& run = d.merged["runs"][i];
        const json* R = run.is_object() && run.contains("results") ? &run["results"] : nullptr;
        d.runs.push_back(ref_of(run, R, f, "runs." + std::to_string(i) + "."));
      }
      if (d.merged.contains("configs")) {
        if (!d.merged["configs"].is_array()) throw ConfigError(f, "configs", "an array");
        for (std::size_t i = 0; i < d.merged["configs"].size(); ++i) {
          const json& c = d.merged["configs"][i];
          const std::string w = "configs." + std::to_string(i) + ".";
          if (!c.is_object()) throw ConfigError(f, w, "a configuration object");
          ConfigColumn col{text_field(c, "label", f, w, ""),
                           text_field(c, "solver", f, w, ""),
                           true,
                           text_field(c, "reason", f, w, ""),
                           {}};
          if (c.contains("available")) {
            if (!c["available"].is_boolean()) throw ConfigError(f, w + "available", "true or false");
            col.available = c["available"].get<bool>();
          }
          if (c.contains("only_scenes")) {
            if (!c["only_scenes"].is_array()) throw ConfigError(f, w + "only_scenes", "an array of scene names");
            for (auto& x : c["only_scenes"]) {
              if (!x.is_string()) throw ConfigError(f, w + "only_scenes", "an array of scene names");
              col.only_scenes.push_back(x.get<std::string>());
            }
          }
          if (!plain_label(col.label))
            throw ConfigError(f, w + "label", "a solver label (letters, digits and _ . , = + - [ ] : /)");
          for (auto& sc : col.only_scenes)
            if (!plain_file_name(sc)) throw ConfigError(f, w + "only_scenes", "plain scene names");
          d.configs.push_back(col);
        }
      }
      if (d.merged.contains("scenes")) {
        if (!d.merged["scenes"].is_array()) throw ConfigError(f, "scenes", "an array");
        for (std::size_t i = 0; i < d.merged["scenes"].size(); ++i) {
          const json& sc = d.merged["scenes"][i];
          const std::string w = "scenes." + std::to_string(i) + ".";
          if (!sc.is_object()) throw ConfigError(f, w, "a scene object");
          const std::string name = text_field(sc, "name", f, w, "");
          if (!plain_file_name(name)) throw ConfigError(f, w + "name", "a plain scene name");
        }
      }
    } else if (d.merged.contains("scene") && d.merged.contains("label")) {
      // One run's results.json: a sweep of one run, living in its own directory.
      json run = {{"scene", d.merged["scene"]},
                  {"label", d.merged["label"]},
                  {"solver", d.merged.value("solver", json(""))},
                  {"n", d.merged.value("n", json(0))},
                  {"roles", {"tier"}},
                  {"dir", "."}};
      d.tier = text_field(d.merged, "tier", f, "", "");
      d.runs.push_back(ref_of(run, &d.merged, f, ""));
      d.configs.push_back({d.runs[0].label, d.runs[0].solver, true, "", {}});
    } else {
      throw ConfigError(f, "", "neither a sweep's merged results.json (\"runs\") nor a run's results.json");
    }
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(f, "", std::string("a results file of hydrobench's layout (") + e.what() + ")");
  }
  // Columns for labels that ran but were not in the plan's configuration list (hand-merged files).
  for (auto& r : d.runs)
    if (std::none_of(d.configs.begin(), d.configs.end(), [&](auto& c) { return c.label == r.label; }))
      d.configs.push_back({r.label, r.solver, true, "", {}});
  return d;
}

}  // namespace hb
