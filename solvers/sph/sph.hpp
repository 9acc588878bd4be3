// Registration of the SPH solver `sph` (formulation=psph|tsph) with the harness.
#pragma once
#include "solvers/solver.hpp"

namespace hb {

SolverInfo sph_info();

}  // namespace hb
