// Noh (1987) implosion; see noh.hpp. Jump conditions: mass flux through the shock
// rho1 (1 + D) = rho2 D and momentum P2 = rho1 (1 + D) * 1 with the pre-shock density
// rho1 = (1 + t/r)^(dim-1) at r = D t, giving D = (gamma-1)/2 and rho2 = ((gamma+1)/(gamma-1))^dim.
#include "reference/noh.hpp"

#include <cmath>
#include <stdexcept>

namespace hb::ref {

double noh_shock_radius(double gamma, double t) { return 0.5 * (gamma - 1) * t; }

RiemannState noh(int dim, double gamma, double r, double t) {
  if (dim < 1 || dim > 3) throw std::invalid_argument("noh: dim must be 1, 2 or 3");
  if (!(gamma > 1)) throw std::invalid_argument("noh: gamma must be > 1");
  const double ra = std::abs(r);
  const double sign = (dim == 1 && r < 0) ? -1.0 : 1.0;  // planar mirror: inflow is toward x = 0
  if (!(t > 0)) return {1.0, ra > 0 ? -sign : 0.0, 0.0};
  if (ra < noh_shock_radius(gamma, t)) {
    const double rho = std::pow((gamma + 1) / (gamma - 1), dim);
    return {rho, 0.0, 0.5 * (gamma - 1) * rho};
  }
  return {std::pow(1 + t / ra, dim - 1), -sign, 0.0};
}

}  // namespace hb::ref
