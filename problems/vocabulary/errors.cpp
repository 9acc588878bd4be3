#include "problems/vocabulary/errors.hpp"

#include <sstream>

namespace hb {

static std::string describe(const FailureInfo& f) {
  std::ostringstream s;
  s.precision(9);
  s << "numerical failure at step " << f.step << ", t = " << f.time << ": " << f.quantity << " = " << f.value;
  if (f.element >= 0)
    s << " in element " << f.element << " at (" << f.position[0] << ", " << f.position[1] << ", " << f.position[2]
      << ")";
  return s.str();
}

NumericalFailure::NumericalFailure(const FailureInfo& f) : std::runtime_error(describe(f)), info_(f) {}

}  // namespace hb
