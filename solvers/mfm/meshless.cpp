// Implementation of the meshless solver (method and sources: meshless.hpp).
//
// Data layout: structure of arrays over particles in the order build_particles() gives them (their
// ids). Persistent state: positions x, masses m, momenta p, total energies E, support radii H (the
// next Newton start). Everything else is per-step scratch in a Workspace, which view() also uses
// (with its own copy) to evaluate densities at the current positions without touching the state.
//
// Determinism: every per-particle sum runs over that particle's neighbour list sorted by (index,
// image); a pair's flux is evaluated by the same function with the pair in canonical order (lower
// index first) from either side, or once and stored (pair_fluxes=stored), so results are
// bit-identical for any thread count and for both storage modes.
#include "solvers/mfm/meshless.hpp"

#include "solvers/mfm/meshless_class.hpp"
#include "solvers/mfm/meshless_init.hpp"
#include "solvers/mfm/meshless_effects.hpp"
#include "solvers/mfm/meshless_geometry.hpp"
#include "solvers/mfm/meshless_gradients.hpp"
#include "solvers/mfm/meshless_fluxes.hpp"
#include "solvers/mfm/meshless_step.hpp"
#include "solvers/mfm/meshless_bins.hpp"
#include "solvers/mfm/meshless_bins_close.hpp"
#include "solvers/mfm/meshless_bins_groups.hpp"
#include "solvers/mfm/meshless_bins_fluxes.hpp"
#include "solvers/mfm/meshless_io.hpp"

namespace hb::mfm {

std::unique_ptr<Solver> make_meshless(int dim, const Settings& s) {
  switch (dim) {
    case 1:
      return std::make_unique<Meshless<1>>(s);
    case 2:
      return std::make_unique<Meshless<2>>(s);
    case 3:
      return std::make_unique<Meshless<3>>(s);
  }
  throw ConfigError("scene", "dimension", "1, 2 or 3");
}

}  // namespace hb::mfm
