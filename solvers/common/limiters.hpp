// Slope limiters for piecewise-linear (PLM) reconstruction on a uniform mesh.
// Each takes the backward and forward differences a = q_i - q_{i-1}, b = q_{i+1} - q_i and returns
// the limited cell slope (times the cell width). All are TVD (|slope|/2 <= min(|a|, |b|), so the face
// values stay between the neighbouring cell values) and exactly symmetric: limit(a, b) == limit(b, a)
// and limit(-a, -b) == -limit(a, b) in floating point, which is what keeps a mirror-symmetric flow
// mirror-symmetric bit for bit. Written branch-free so pencil loops vectorise.
//   minmod  : Roe (1986); Toro (2009) eq. 13.29 with beta = 1
//   van Leer: van Leer (1974), the harmonic mean 2ab/(a+b); Toro eq. 14.54; Athena++'s PLM default
//   MC      : monotonised central, van Leer (1977): minmod(2a, 2b, (a+b)/2)
#pragma once
#include <cmath>
#include <string_view>

#include "problems/vocabulary/errors.hpp"

namespace hb {

enum class Limiter { none, minmod, van_leer, mc };

// A plain select: std::fmin is a library call unless -ffinite-math-only; symmetric for |a|, |b| >= 0.
inline double min_abs(double a, double b) {
  const double x = std::fabs(a), y = std::fabs(b);
  return y < x ? y : x;
}

inline double minmod(double a, double b) {
  // (sign a + sign b)/2 is +-1 when a and b agree in sign, 0 otherwise.
  return 0.5 * (std::copysign(1.0, a) + std::copysign(1.0, b)) * min_abs(a, b);
}

inline double van_leer(double a, double b) {
  const double ab = a * b;
  // Both divisions are evaluated in vector code; the select discards the one with a + b == 0.
  return ab > 0 ? 2 * ab / (a + b) : 0.0;
}

inline double monotonized_central(double a, double b) {
  const double s = 0.5 * (std::copysign(1.0, a) + std::copysign(1.0, b));
  const double m = min_abs(2 * min_abs(a, b), 0.5 * (a + b));
  return s * m;
}

template <Limiter L>
inline double limited_slope(double a, double b) {
  if constexpr (L == Limiter::minmod)
    return minmod(a, b);
  else if constexpr (L == Limiter::van_leer)
    return van_leer(a, b);
  else if constexpr (L == Limiter::mc)
    return monotonized_central(a, b);
  else
    return 0.0;
}

inline double limited_slope(Limiter l, double a, double b) {
  switch (l) {
    case Limiter::minmod:
      return minmod(a, b);
    case Limiter::van_leer:
      return van_leer(a, b);
    case Limiter::mc:
      return monotonized_central(a, b);
    case Limiter::none:
      break;
  }
  return 0.0;
}

inline Limiter limiter_from_name(std::string_view s) {
  if (s == "minmod") return Limiter::minmod;
  if (s == "vanleer" || s == "van_leer") return Limiter::van_leer;
  if (s == "mc") return Limiter::mc;
  if (s == "none") return Limiter::none;
  throw ConfigError("command line", "opt.limiter", "expected one of minmod|vanleer|mc");
}

}  // namespace hb
