// Registration of the meshless Godunov solvers of Hopkins (2015, MNRAS 450, 53) with the harness:
//   mfm: meshless finite mass (faces move with the contact wave: no mass flux, particle masses fixed);
//   mfv: meshless finite volume (faces move with the interpolated particle velocity; mass fluxes).
// One implementation (solvers/mfm/meshless.cpp), differing only in the face motion.
#pragma once
#include "solvers/solver.hpp"

namespace hb {

SolverInfo mfm_info();
SolverInfo mfv_info();

}  // namespace hb
