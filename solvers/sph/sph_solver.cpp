// Implementation of the SPH solver (method and sources: sph_solver.hpp, interactions.hpp).
//
// Data layout: structure of arrays over particles in the order build_particles() gives them (their
// ids). Persistent state: x, v, s (u or A), alpha, H (the next Newton start), the rates a and ds of
// the last force evaluation, div v of the last density pass (Cullen & Dehnen's time derivative) and
// the signal speeds. Per-step scratch lives in a Workspace; view() uses its own.
//
// Determinism: per-particle sums run over neighbour lists sorted by (index, image) and each pair is
// evaluated with the lower index first, so results do not depend on the thread count.
#include "solvers/sph/sph_solver.hpp"

#include "solvers/sph/sph_class.hpp"
#include "solvers/sph/sph_init.hpp"
#include "solvers/sph/sph_density.hpp"
#include "solvers/sph/sph_forces.hpp"
#include "solvers/sph/sph_effects.hpp"
#include "solvers/sph/sph_step.hpp"
#include "solvers/sph/sph_bins.hpp"
#include "solvers/sph/sph_exchange.hpp"
#include "solvers/sph/sph_io.hpp"

namespace hb::sph {

std::unique_ptr<Solver> make_sph(int dim, const Settings& s) {
  switch (dim) {
    case 1:
      return std::make_unique<Sph<1>>(s);
    case 2:
      return std::make_unique<Sph<2>>(s);
    case 3:
      return std::make_unique<Sph<3>>(s);
  }
  throw ConfigError("scene", "dimension", "1, 2 or 3");
}

}  // namespace hb::sph
