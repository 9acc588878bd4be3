#include "harness/registry.hpp"

#include <algorithm>

#include "solvers/cartesian/cartesian.hpp"
#include "solvers/exact/exact_solver.hpp"
#include "solvers/mfm/mfm.hpp"
#include "solvers/sph/sph.hpp"
#include "solvers/voronoi/voronoi.hpp"

namespace hb {

const std::vector<SolverInfo>& solver_registry() {
  // One line per solver, in the order `list solvers` prints them.
  static const std::vector<SolverInfo> r = {
      cartesian_info(), exact_info(), mfm_info(), mfv_info(), voronoi_info(), sph_info(),
  };
  return r;
}

const std::vector<std::string>& planned_solvers() {
  static const std::vector<std::string> p = {"cartesian", "voronoi", "sph", "mfm", "mfv", "exact"};
  return p;
}

const SolverInfo& find_solver(const std::string& name) {
  for (auto& s : solver_registry())
    if (s.name == name) return s;
  std::string avail;
  for (auto& s : solver_registry()) avail += (avail.empty() ? "" : ", ") + s.name;
  bool planned = false;
  for (auto& p : planned_solvers()) planned = planned || p == name;
  throw ConfigError("command line", "solver",
                    (planned ? "solver '" + name + "' is not implemented yet" : "unknown solver '" + name + "'") +
                        "; available: " + avail);
}

void check_effects_supported(const Scene& scene, const SolverInfo& solver) {
  for (std::size_t i = 0; i < scene.effects.size(); ++i) {
    const std::string& name = scene.effects[i];
    const std::string key = "effects." + std::to_string(i);
    if (!find_effect(name)) throw ConfigError(scene.file, key, "unknown effect '" + name + "'");
    if (std::find(solver.effects.begin(), solver.effects.end(), name) != solver.effects.end()) continue;
    std::string who;
    for (auto& s : solver_registry())
      if (std::find(s.effects.begin(), s.effects.end(), name) != s.effects.end())
        who += (who.empty() ? "" : ", ") + s.name;
    throw ConfigError(scene.file, key,
                      "effect '" + name + "' is not implemented by solver '" + solver.name +
                          "' (implemented by: " + (who.empty() ? "none" : who) + ")");
  }
}

}  // namespace hb
