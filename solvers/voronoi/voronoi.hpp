// Registration of the moving Voronoi mesh solver (solvers/voronoi/moving_mesh.hpp) with the harness.
#pragma once
#include "solvers/solver.hpp"

namespace hb {

SolverInfo voronoi_info();

}  // namespace hb
