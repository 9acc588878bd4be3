// Checks a run makes before it spends any compute (harness/runner.cpp calls them).
#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "harness/runner.hpp"
#include "problems/scene.hpp"
#include "solvers/checkpoint.hpp"

namespace hb {

// A --restart continues the checkpoint's run: a scene, solver, tier, N, --opt or --set that would
// change its physics and disagrees with the checkpoint is a ConfigError naming both values; a later
// t_end and outputs are allowed. Returns the scene JSON to run.
nlohmann::json checked_restart_scene(const RunRequest& req, const Checkpoint& cp, const nlohmann::json& ckpt_scene,
                                     const std::string& ckpt_solver, const nlohmann::json& ckpt_opts);

// How many of the scene's outputs a restart at t_ckpt has already written (ConfigError for an end
// time before t_ckpt or an output before it that the run did not write).
std::size_t continued_outputs(const Scene& scene, const nlohmann::json& done, double t_ckpt, const std::string& file);

// IoError (exit 4) when the elements of the scene's resolution cannot fit in the memory available.
void check_memory(const Scene& scene);

}  // namespace hb
