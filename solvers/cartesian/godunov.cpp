// Implementation of the Cartesian Godunov solver (see godunov.hpp for the method and its sources).
//
// Layout: variable v of cell (i, j, k) is u_[v][index(i, j, k)], variables (rho, rho v_0..v_{Dim-1}, E)
// for conserved and (rho, v_0..v_{Dim-1}, P) for primitive arrays, two ghost layers per active axis.
// A sweep along axis d computes the fluxes of one row of faces at a time (the faces normal to d at the
// low side of a row of cells along x), with the inner loop always running along x over contiguous
// memory; the y and z sweeps keep two face rows (per thread) and update the row of cells between them.
//
// Threads share rows dynamically: every face flux is a pure function of its inputs, so results do not
// depend on which thread computes what (dynamic scheduling copes with a shared, oversubscribed machine).
//
// Exactness: each cell is updated as U <- U - (dt/dx)(F_hi - F_lo), sweep by sweep in the fixed order
// x, y, z, so every face flux enters its two cells with opposite signs (conservation to round-off with
// periodic or closed boundaries) and the result does not depend on how rows are shared among threads.
// Reconstruction, limiters and Riemann solvers are exactly mirror-antisymmetric, so a flow symmetric
// under i -> n-1-i stays so bit for bit.
#include <omp.h>

#include "solvers/cartesian/godunov_fluxes.hpp"
#include "solvers/cartesian/godunov_class.hpp"
#include "solvers/cartesian/godunov_init.hpp"
#include "solvers/cartesian/godunov_effects.hpp"
#include "solvers/cartesian/godunov_primitives.hpp"
#include "solvers/cartesian/godunov_repair.hpp"
#include "solvers/cartesian/godunov_update.hpp"
#include "solvers/cartesian/godunov_step.hpp"
#include "solvers/cartesian/godunov_io.hpp"

namespace hb::cartesian {

std::unique_ptr<CartesianSolver> make_solver(int dim) {
  switch (dim) {
    case 1:
      return std::make_unique<Godunov<1>>();
    case 2:
      return std::make_unique<Godunov<2>>();
    case 3:
      return std::make_unique<Godunov<3>>();
  }
  throw ConfigError("scene", "dimension", "1, 2 or 3");
}

}  // namespace hb::cartesian
