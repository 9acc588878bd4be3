// Implementation of the moving Voronoi mesh solver (see moving_mesh.hpp for the method and sources).
//
// Per-cell data are structure-of-arrays in the generators' order (which never changes: index = id).
// Vectors are Vec3 with the unused components zero. Variables are primitive (rho, v, P) for
// reconstruction and conserved totals (mass, momentum, energy of the cell) for the update.
#include <omp.h>

#include "solvers/voronoi/moving_mesh_class.hpp"
#include "solvers/voronoi/moving_mesh_init.hpp"
#include "solvers/voronoi/moving_mesh_effects.hpp"
#include "solvers/voronoi/moving_mesh_primitives.hpp"
#include "solvers/voronoi/moving_mesh_gradients.hpp"
#include "solvers/voronoi/moving_mesh_timestep.hpp"
#include "solvers/voronoi/moving_mesh_fluxes.hpp"
#include "solvers/voronoi/moving_mesh_step.hpp"
#include "solvers/voronoi/moving_mesh_bins.hpp"
#include "solvers/voronoi/moving_mesh_bins_close.hpp"
#include "solvers/voronoi/moving_mesh_repair.hpp"
#include "solvers/voronoi/moving_mesh_io.hpp"

namespace hb::voronoi {

std::unique_ptr<MovingMeshSolver> make_solver(int dim) {
  switch (dim) {
    case 1:
      return std::make_unique<Voronoi<1>>();
    case 2:
      return std::make_unique<Voronoi<2>>();
    case 3:
      return std::make_unique<Voronoi<3>>();
  }
  throw ConfigError("scene", "dimension", "1, 2 or 3");
}

}  // namespace hb::voronoi
