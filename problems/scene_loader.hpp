// Scene files: problems/<name>.json, optionally derived from a parent scene ("parent": "gresho"),
// deep-merged, overridden by `--set key.path=value`, then validated into a Scene.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "problems/scene.hpp"

namespace hb {

struct SceneRequest {
  std::string name_or_path;       // "gresho_boost" or "path/to/scene.json"
  std::string problems_dir;       // where scene names are looked up
  std::string tier = "quick";     // quick | standard | thesis
  int n = 0;                      // > 0 overrides the tier's resolution
  std::vector<std::string> sets;  // "key.path=value"
};

// Raw JSON of a scene with its parents merged in (no overrides, no validation).
nlohmann::json load_scene_json(const std::string& name_or_path, const std::string& problems_dir,
                               std::string* file_out = nullptr);
// Applies one "key.path=value" override (value parsed as JSON, else taken as a string).
void apply_override(nlohmann::json& j, const std::string& assignment, const std::string& origin = "--set");
// Applies the overrides in order; an explicit `t_end=` also drops the tiers' own end times
// (`--set t_end=1` reads naturally).
void apply_overrides(nlohmann::json& j, const std::vector<std::string>& sets, const std::string& origin = "--set");
// Validates JSON into a Scene; `file` names the source in error messages.
Scene parse_scene(const nlohmann::json& j, const std::string& file, const std::string& tier, int n_override);
Scene load_scene(const SceneRequest& req);
// Scene names in problems_dir (file names without .json), sorted.
std::vector<std::string> list_scenes(const std::string& problems_dir);

}  // namespace hb
