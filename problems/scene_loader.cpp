#include "problems/scene_loader.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "problems/ic_registry.hpp"
#include "problems/json_reader.hpp"
#include "problems/json_text.hpp"

namespace hb {

namespace fs = std::filesystem;

namespace {

std::string resolve_path(const std::string& name_or_path, const std::string& dir) {
  if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".json")) return name_or_path;
  return (fs::path(dir) / (name_or_path + ".json")).string();
}

nlohmann::json read_scene_file(const std::string& path, const std::string& asked, const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    std::string known;
    for (auto& s : list_scenes(dir)) known += (known.empty() ? "" : ", ") + s;
    throw ConfigError(path, "", "no such scene '" + asked + "'; known scenes: " + known);
  }
  return read_json_file(path, /*comments=*/true);
}

void merge(nlohmann::json& base, const nlohmann::json& over) {
  for (auto& [k, v] : over.items()) {
    if (v.is_object() && base.contains(k) && base[k].is_object())
      merge(base[k], v);
    else
      base[k] = v;
  }
}

BoundarySide parse_side(const nlohmann::json& j, const std::string& file, const std::string& path, int dim) {
  static const std::vector<std::string> kinds = {"periodic", "reflective", "outflow", "inflow"};
  BoundarySide s;
  std::string kind;
  if (j.is_string()) {
    kind = j.get<std::string>();
  } else if (j.is_object()) {
    nlohmann::json copy = j;
    JsonReader r(copy, file, path);
    kind = r.string("type", kinds);
    if (kind == "inflow") s.inflow = r.state("state", dim);
    r.finish();
  } else {
    throw ConfigError(file, path,
                      "expected \"periodic\", \"reflective\", \"outflow\" or {\"type\": \"inflow\", \"state\": {...}}");
  }
  if (kind == "periodic")
    s.kind = BoundaryKind::periodic;
  else if (kind == "reflective")
    s.kind = BoundaryKind::reflective;
  else if (kind == "outflow")
    s.kind = BoundaryKind::outflow;
  else if (kind == "inflow") {
    s.kind = BoundaryKind::inflow;
    if (j.is_string())
      throw ConfigError(file, path,
                        "an inflow boundary needs {\"type\": \"inflow\", \"state\": {\"rho\":..,\"v\":[..],\"P\":..}}");
  } else
    throw ConfigError(file, path, "expected one of periodic|reflective|outflow|inflow, got \"" + kind + "\"");
  return s;
}

}  // namespace

std::vector<std::string> list_scenes(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

// `chain`: the files of the scenes that derive from this one, outermost first, so that a cycle of
// `parent` keys (a -> b -> a) is refused with the cycle named instead of recursing until the
// stack overflows.
nlohmann::json load_scene_chain(const std::string& name_or_path, const std::string& dir, std::string* file_out,
                                std::vector<std::string>& chain) {
  const std::string path = resolve_path(name_or_path, dir);
  std::error_code ec;
  const std::string canon = fs::weakly_canonical(path, ec).string();
  for (std::size_t i = 0; i < chain.size(); ++i)
    if (chain[i] == canon) {
      std::string cycle;
      for (std::size_t k = i; k < chain.size(); ++k) cycle += fs::path(chain[k]).stem().string() + " -> ";
      throw ConfigError(chain.back(), "parent",
                        "a chain of parent scenes without a cycle, found " + cycle + fs::path(canon).stem().string());
    }
  if (chain.size() >= 32) throw ConfigError(path, "parent", "at most 32 levels of parent scenes");
  nlohmann::json j = read_scene_file(path, name_or_path, dir);
  if (!j.is_object()) throw ConfigError(path, "", "a scene file holds one JSON object");
  if (file_out) *file_out = path;
  if (j.contains("parent")) {
    if (!j["parent"].is_string())
      throw ConfigError(path, "parent", "expected the name of the scene this one derives from");
    const std::string parent = j["parent"].get<std::string>();
    if (parent == fs::path(path).stem().string())
      throw ConfigError(path, "parent", "a scene cannot derive from itself");
    chain.push_back(canon);
    nlohmann::json base = load_scene_chain(parent, dir, nullptr, chain);
    chain.pop_back();
    base.erase("parent");
    base.erase("name");  // the derived scene is named after its own file
    base.erase("description");
    base.erase("source");
    merge(base, j);
    j = base;
  }
  if (!j.contains("name")) j["name"] = fs::path(path).stem().string();
  return j;
}

}  // namespace

nlohmann::json load_scene_json(const std::string& name_or_path, const std::string& dir, std::string* file_out) {
  std::vector<std::string> chain;
  return load_scene_chain(name_or_path, dir, file_out, chain);
}

void apply_override(nlohmann::json& j, const std::string& assignment, const std::string& origin) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError(origin, assignment, "expected key.path=value");
  const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  if (!valid_utf8(text)) throw ConfigError(origin, path, "a UTF-8 value");
  nlohmann::json value;
  value = parse_value_text(text, origin, path);
  nlohmann::json* node = &j;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (key.empty()) throw ConfigError(origin, path, "empty component in key path");
    const bool last = dot == std::string::npos;
    if (node->is_array()) {
      std::size_t idx = 0;
      try {
        idx = std::stoul(key);
      } catch (...) {
        throw ConfigError(origin, path, "'" + key + "' indexes an array: expected a number");
      }
      if (idx >= node->size()) throw ConfigError(origin, path, "index " + key + " out of range");
      node = &(*node)[idx];
    } else if (node->is_object() || node->is_null()) {
      node = &(*node)[key];
    } else {
      throw ConfigError(origin, path, "'" + key + "' goes below a value that is not an object");
    }
    if (last) break;
    start = dot + 1;
  }
  *node = value;
}

void apply_overrides(nlohmann::json& j, const std::vector<std::string>& sets, const std::string& origin) {
  for (auto& a : sets) {
    apply_override(j, a, origin);
    if (a.rfind("t_end=", 0) == 0 && j.contains("tiers") && j["tiers"].is_object())
      for (auto& [k, t] : j["tiers"].items())
        if (t.is_object()) t.erase("t_end");
  }
}

namespace {

// Scene names become directory and file names (runs, figures) and report text: keep them plain.
bool plain_name(const std::string& n) {
  if (n.empty() || n.size() > 128 || n[0] == '.' || n[0] == '-') return false;
  for (char c : n)
    if (!(std::isalnum((unsigned char)c) || c == '_' || c == '-' || c == '.' || c == '+')) return false;
  return true;
}

}  // namespace

Scene parse_scene(const nlohmann::json& j, const std::string& file, const std::string& tier_name, int n_override) {
  JsonReader r(j, file);
  Scene s;
  s.file = file;
  s.effective = j;
  s.name = r.string("name");
  if (!plain_name(s.name))
    r.fail("name",
           "a plain scene name (letters, digits, '_', '-', '.', '+'; at most 128 characters; the file's own "
           "name when absent), got \"" +
               s.name + "\"");
  s.parent = r.string_or("parent", "");
  s.description = r.string_or("description", "");
  s.source = r.string_or("source", "");
  r.string_or("notes", "");
  s.dim = (int)r.integer("dimension", 1, 3);

  {
    JsonReader b = r.child("box");
    s.box.lo = b.vec("lo", s.dim, 0);
    s.box.hi = b.vec("hi", s.dim, 1);
    b.finish();
    for (int a = 0; a < s.dim; ++a)
      if (!(s.box.hi[a] > s.box.lo[a])) r.fail("box.hi", "expected hi > lo along every axis");
  }
  {
    const auto& bj = r.raw("boundary");
    if (!bj.is_array() || (int)bj.size() != s.dim)
      r.fail("boundary", "expected an array with one entry per axis (" + std::to_string(s.dim) + ")");
    for (int a = 0; a < s.dim; ++a) {
      const std::string p = "boundary." + std::to_string(a);
      const auto& e = bj[a];
      if (e.is_object() && (e.contains("lo") || e.contains("hi"))) {
        for (auto& [k, v] : e.items())
          if (k != "lo" && k != "hi") throw ConfigError(file, p + "." + k, "unknown key; expected lo and hi");
        if (!e.contains("lo") || !e.contains("hi")) throw ConfigError(file, p, "expected both lo and hi");
        s.boundary[a].lo = parse_side(e["lo"], file, p + ".lo", s.dim);
        s.boundary[a].hi = parse_side(e["hi"], file, p + ".hi", s.dim);
      } else {
        s.boundary[a].lo = s.boundary[a].hi = parse_side(e, file, p, s.dim);
      }
      if ((s.boundary[a].lo.kind == BoundaryKind::periodic) != (s.boundary[a].hi.kind == BoundaryKind::periodic))
        throw ConfigError(file, p, "periodic must apply to both sides of an axis");
    }
  }
  s.gamma = r.real("gamma", 1, 1e300, /*lo_open=*/true);
  if (!(s.gamma > 1)) r.fail("gamma", "expected gamma > 1");

  if (r.has("effects")) {
    const auto& e = r.raw("effects");
    if (!e.is_array() || e.empty()) r.fail("effects", "expected a non-empty array of effect names");
    s.effects.clear();
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (!e[i].is_string()) throw ConfigError(file, "effects." + std::to_string(i), "expected an effect name");
      s.effects.push_back(e[i].get<std::string>());
    }
  } else {
    r.string_or("effects", "");  // absent: {"hydro"}
  }
  // Before the IC: a builder may need an effect's parameters (a hydrostatic profile needs g).
  parse_effect_parameters(r.has("effect_parameters") ? &r.raw("effect_parameters") : nullptr, file, s);
  s.seed = (std::uint64_t)r.integer_or("seed", 1, 0, (1LL << 62));
  s.particle_lattice =
      r.string_or("particles", "glass", {"glass", "lattice", "square", "cubic", "hex", "fcc", "equal_volume"});
  s.mesh_points = r.string_or("mesh_points", "lattice", {"lattice", "polar"});

  double t_end = r.real("t_end", 0, 1e300, true);
  std::vector<double> outputs;
  if (r.has("outputs")) {
    const auto& o = r.raw("outputs");
    if (!o.is_array()) r.fail("outputs", "expected an array of output times");
    for (std::size_t i = 0; i < o.size(); ++i) {
      if (!o[i].is_number() || !(o[i].get<double>() > 0))
        throw ConfigError(file, "outputs." + std::to_string(i), "expected a positive time");
      outputs.push_back(o[i].get<double>());
    }
  } else {
    r.string_or("outputs", "");  // absent: t_end only
  }

  {
    JsonReader tiers = r.child("tiers");
    static const std::vector<std::string> names = {"quick", "standard", "thesis"};
    if (std::find(names.begin(), names.end(), tier_name) == names.end())
      throw ConfigError("command line", "tier", "expected quick|standard|thesis, got \"" + tier_name + "\"");
    bool found = false;
    for (auto& tn : names) {
      if (!tiers.has(tn)) continue;
      JsonReader t = tiers.child(tn);
      const int n = (int)t.integer("n", 1, 1 << 20);
      const double te = t.real_or("t_end", t_end, 0, 1e300, true);
      if (t.has("ladder")) {
        const auto& l = t.raw("ladder");
        if (!l.is_array()) t.fail("ladder", "expected an array of resolutions");
        for (std::size_t i = 0; i < l.size(); ++i)
          if (!l[i].is_number_integer() || l[i].get<long long>() < 1)
            throw ConfigError(file, "tiers." + tn + ".ladder." + std::to_string(i), "expected an integer N >= 1");
      }
      t.finish();
      if (tn == tier_name) {
        s.n = n;
        t_end = te;
        found = true;
      }
    }
    tiers.finish();
    if (!found) throw ConfigError(file, "tiers." + tier_name, "the scene has no such tier");
  }
  if (n_override != 0) {
    if (n_override < 1) throw ConfigError("command line", "n", "expected N >= 1");
    s.n = n_override;
  }
  s.t_end = t_end;
  // An output beyond this tier's (or --set's) end time is the tier's choice (the quick KHI stops
  // at 2.1 of the thesis' 8.4): not an error, but never dropped silently either: results.json
  // lists it and `run` says so.
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const double t = outputs[i];
    if (t < t_end * (1 - 1e-12))
      s.outputs.push_back(t);
    else if (t > t_end * (1 + 1e-12))
      s.outputs_beyond_t_end.push_back(t);
  }
  std::sort(s.outputs.begin(), s.outputs.end());
  s.outputs.push_back(t_end);

  {
    const auto& m = r.raw("metrics");
    if (!m.is_array()) r.fail("metrics", "expected an array of metric names or {\"name\": ..} objects");
    for (std::size_t i = 0; i < m.size(); ++i) {
      MetricRequest q;
      if (m[i].is_string()) {
        q.name = m[i].get<std::string>();
      } else if (m[i].is_object() && m[i].contains("name") && m[i]["name"].is_string()) {
        q.name = m[i]["name"].get<std::string>();
        q.params = m[i];
        q.params.erase("name");
      } else {
        throw ConfigError(file, "metrics." + std::to_string(i), "expected a metric name or {\"name\": .., params}");
      }
      s.metrics.push_back(q);
    }
  }

  // Cubic cells must tile the box: each axis length must be a whole number of x-cells.
  const auto shape = s.grid_shape();
  for (int a = 1; a < s.dim; ++a) {
    const double cells = s.n * s.box.length(a) / s.box.length(0);
    if (std::abs(cells - shape[a]) > 1e-9 * cells)
      throw ConfigError(
          file, "tiers." + tier_name + ".n",
          "N = " + std::to_string(s.n) + " gives a non-integer cell count along axis " + std::to_string(a));
  }
  const double total = double(shape[0]) * shape[1] * shape[2];
  if (total > 2.0e9) throw ConfigError(file, "tiers." + tier_name + ".n", "N^dim above 2e9 elements");

  {
    JsonReader ic = r.child("initial");
    std::vector<std::string> names;
    for (auto& t : ic_types()) names.push_back(t.name);
    const std::string type = ic.string("type", names);
    for (auto& t : ic_types())
      if (t.name == type) s.initial = t.build(ic, s);
    ic.finish();
  }
  r.finish();
  return s;
}

Scene load_scene(const SceneRequest& req) {
  std::string file;
  nlohmann::json j = load_scene_json(req.name_or_path, req.problems_dir, &file);
  apply_overrides(j, req.sets);
  try {
    return parse_scene(j, file, req.tier, req.n);
  } catch (const ConfigError& e) {
    // A value the command line put there is the command line's error, not the scene file's: name
    // the --set that wrote the key (or the object above it).
    for (auto it = req.sets.rbegin(); it != req.sets.rend(); ++it) {
      const std::string key = it->substr(0, it->find('='));
      if (e.key() == key || e.key().rfind(key + ".", 0) == 0 || e.key().rfind(key + "[", 0) == 0)
        throw ConfigError("command line", "--set " + *it, e.key() + ": " + e.expected() + " (in " + file + ")");
    }
    throw;
  }
}

std::array<int, 3> Scene::grid_shape() const {
  std::array<int, 3> s{1, 1, 1};
  s[0] = n;
  for (int a = 1; a < dim; ++a) s[a] = (int)std::lround(n * box.length(a) / box.length(0));
  return s;
}

double Scene::volume() const {
  double v = 1;
  for (int a = 0; a < dim; ++a) v *= box.length(a);
  return v;
}

bool Scene::all_periodic() const {
  for (int a = 0; a < dim; ++a)
    if (!boundary[a].periodic()) return false;
  return true;
}

}  // namespace hb
