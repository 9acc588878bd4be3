// Yee isentropic vortex, see yee_vortex.hpp.
#include "reference/yee_vortex.hpp"

#include <cmath>
#include <numbers>

namespace hb::ref {

YeeState yee_vortex(double dx, double dy, double beta, double gamma) {
  constexpr double pi = std::numbers::pi;
  const double r2 = dx * dx + dy * dy;
  const double f = beta / (2 * pi) * std::exp(0.5 * (1 - r2));
  const double T = 1 - (gamma - 1) * beta * beta / (8 * gamma * pi * pi) * std::exp(1 - r2);
  const double rho = std::pow(T, 1 / (gamma - 1));
  return {rho, -f * dy, f * dx, rho * T};
}

}  // namespace hb::ref
