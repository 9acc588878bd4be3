// Checks a run makes before it spends any compute: a restart against its checkpoint (what may and
// may not change in a continuation), and the memory a resolution needs.
#include "harness/run_checks.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "harness/registry.hpp"
#include "problems/scene_loader.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string scene_name_of(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos || name_or_path.ends_with(".json"))
    return fs::path(name_or_path).stem().string();
  return name_or_path;
}

// What a continuation may change in the checkpoint's scene: when it ends and what it writes.
bool continuation_key(const std::string& pointer) {
  if (pointer == "/t_end" || pointer == "/outputs" || pointer.rfind("/outputs/", 0) == 0) return true;
  // /tiers/<tier>/t_end
  if (pointer.rfind("/tiers/", 0) == 0) {
    const auto slash = pointer.find('/', 7);
    return slash != std::string::npos && pointer.substr(slash) == "/t_end";
  }
  return false;
}

std::string dotted(const std::string& pointer) {
  std::string d;
  for (char c : pointer.substr(1)) d += c == '/' ? '.' : c;
  return d;
}

}  // namespace

// A --restart continues the checkpoint's run: anything on the command line that would change its
// physics (scene, solver, tier, N, an option, a scene value other than t_end / outputs) and
// disagrees with the checkpoint is refused, naming both values. Returns the scene JSON to run.
json checked_restart_scene(const RunRequest& req, const Checkpoint& cp, const json& ckpt_scene,
                           const std::string& ckpt_solver, const json& ckpt_opts) {
  const std::string& file = req.restart;
  auto disagree = [&](const std::string& what, const std::string& ckpt, const std::string& given) {
    throw ConfigError("command line", what,
                      "the checkpoint's " + what + " (" + ckpt + " in " + file + "), got " + given +
                          "; a restart continues the checkpoint's run: start a new run to change it");
  };
  const std::string ckpt_name = ckpt_scene.value("name", "");
  if (!req.scene.empty() && scene_name_of(req.scene) != ckpt_name)
    disagree("scene", ckpt_name, scene_name_of(req.scene));
  if (!req.solver.empty() && req.solver != ckpt_solver) disagree("solver", ckpt_solver, req.solver);
  if (!req.tier.empty() && req.tier != cp.string("harness/tier")) disagree("tier", cp.string("harness/tier"), req.tier);
  if (req.n != 0 && req.n != cp.integer("harness/n"))
    disagree("n", std::to_string(cp.integer("harness/n")), std::to_string(req.n));
  if (!req.opts.empty()) {
    const SolverInfo& info = find_solver(ckpt_solver);
    const SolverOptions was = SolverOptions::resolve(info.options, ckpt_opts);
    const json given = parse_opts(req.opts);
    const SolverOptions now = SolverOptions::resolve(info.options, given);
    for (auto& [k, v] : given.items())
      if (now.all().value(k, json()) != was.all().value(k, json()))
        disagree("opt " + k, was.all().value(k, json()).dump(), now.all().value(k, json()).dump());
  }
  json scene = ckpt_scene;
  apply_overrides(scene, req.sets);
  for (auto& op : json::diff(ckpt_scene, scene)) {
    const std::string ptr = op.value("path", "");
    if (continuation_key(ptr)) continue;
    const json::json_pointer jp(ptr);
    const json was = ckpt_scene.contains(jp) ? ckpt_scene.at(jp) : json("absent");
    const json now = scene.contains(jp) ? scene.at(jp) : json("absent");
    disagree("set " + dotted(ptr), was.dump(), now.dump());
  }
  return scene;
}

namespace {

// The harness' own arrays alone (initial and current snapshot views, exact solution samples)
// take about this much per element, before any solver state.
constexpr double kHarnessBytesPerElement = 320;

double available_memory_bytes() {
  double avail = 0;
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") avail = kb * 1024;
  rlimit rl{};
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY && (avail == 0 || double(rl.rlim_cur) < avail))
    avail = double(rl.rlim_cur);
  return avail;
}

}  // namespace

// Refuses a resolution the machine cannot hold before anything is allocated, rather than a bare
// std::bad_alloc, or the kernel's OOM killer, minutes into the set-up.
void check_memory(const Scene& scene) {
  const auto shape = scene.grid_shape();
  const double elements = double(shape[0]) * shape[1] * shape[2];
  const double need = elements * kHarnessBytesPerElement;
  const double avail = available_memory_bytes();
  if (avail > 0 && need > avail) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "N = %d gives %.3g elements, which need at least %.3g GiB (%.0f bytes an element "
                  "before any solver state); this machine has %.3g GiB available",
                  scene.n, elements, need / 1073741824.0, kHarnessBytesPerElement, avail / 1073741824.0);
    throw IoError(buf);
  }
}

// The outputs a restart has already written are those at or before the checkpoint's time; the
// scene's output list may have grown (a later t_end, more outputs after that time), but an output
// before the checkpoint's time that the run did not write cannot be made any more.
std::size_t continued_outputs(const Scene& scene, const json& done, double t_ckpt, const std::string& file) {
  if (scene.t_end < t_ckpt * (1 - 1e-12))
    throw ConfigError(
        "command line", "set t_end",
        "an end time no earlier than the checkpoint's time " + std::to_string(t_ckpt) + " (" + file + ")");
  std::size_t k = 0;
  for (; k < scene.outputs.size() && scene.outputs[k] <= t_ckpt; ++k) {
    const double t = scene.outputs[k];
    const bool written = std::any_of(done.begin(), done.end(), [&](const json& o) {
      return o.is_object() && o.contains("time") && o["time"].is_number() &&
             std::abs(o["time"].get<double>() - t) <= 1e-12 * std::max(1.0, std::abs(t));
    });
    if (!written)
      throw ConfigError("command line", "set outputs",
                        "outputs after the checkpoint's time " + std::to_string(t_ckpt) + " (" + file + "), got " +
                            std::to_string(t) + ", which the run has passed without writing");
  }
  return k;
}

}  // namespace hb
