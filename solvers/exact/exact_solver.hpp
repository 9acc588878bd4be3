// The `exact` pseudo-solver (DESIGN.md): returns the scene's reference solution at the element
// positions, so every metric can be checked to score perfectly on it. The one solver that knows
// which problem it runs.
#pragma once
#include "solvers/solver.hpp"

namespace hb {
SolverInfo exact_info();
}
