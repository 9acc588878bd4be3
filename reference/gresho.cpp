// Gresho vortex, see gresho.hpp.
#include "reference/gresho.hpp"

#include <cmath>

namespace hb::ref {

double gresho_vphi(double r) {
  r = std::abs(r);
  if (r < 0.2) return 5 * r;
  if (r < 0.4) return 2 - 5 * r;
  return 0;
}

double gresho_pressure(double r) {
  r = std::abs(r);
  if (r < 0.2) return 5 + 12.5 * r * r;
  if (r < 0.4) return 9 + 12.5 * r * r - 20 * r + 4 * std::log(5 * r);
  return 3 + 4 * std::log(2.0);
}

}  // namespace hb::ref
