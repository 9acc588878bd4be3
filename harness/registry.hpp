// Solvers by name. A new solver is one folder under solvers/ plus one line here.
#pragma once
#include <string>
#include <vector>

#include "solvers/solver.hpp"

namespace hb {

const std::vector<SolverInfo>& solver_registry();
// Names DESIGN.md reserves for solvers that may not be built yet.
const std::vector<std::string>& planned_solvers();
// Throws ConfigError listing the available solvers if `name` is not one of them.
const SolverInfo& find_solver(const std::string& name);
// Throws ConfigError when `solver` does not implement an effect of the scene (SolverInfo::effects):
// no scene runs with an effect silently dropped.
void check_effects_supported(const Scene& scene, const SolverInfo& solver);

}  // namespace hb
