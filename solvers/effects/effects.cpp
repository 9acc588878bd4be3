// Solver-side numerics of the effects (effects.hpp).
#include "solvers/effects/effects.hpp"

#include <algorithm>

namespace hb {

double diffusion_dt(const EffectParams& p, double dx, int dim, double safety) {
  double D = 0;
  if (p.viscosity) D = std::max(D, 4.0 / 3.0 * p.viscosity->nu);
  if (p.conduction) D = std::max(D, p.conduction->chi);
  if (!(D > 0)) return 1e300;
  return safety * dx * dx / (2.0 * dim * D);
}

}  // namespace hb
