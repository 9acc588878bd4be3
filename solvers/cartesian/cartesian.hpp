// Registration of the fixed Cartesian Godunov solver (solvers/cartesian/godunov.hpp) with the harness.
#pragma once
#include "solvers/solver.hpp"

namespace hb {

SolverInfo cartesian_info();

}  // namespace hb
