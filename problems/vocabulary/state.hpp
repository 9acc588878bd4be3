// Primitive and conserved states of an ideal gas with adiabatic index gamma.
#pragma once
#include "problems/vocabulary/vec.hpp"

namespace hb {

struct Primitive {
  double rho = 1;
  Vec3 v{0, 0, 0};
  double P = 1;
};

// Conserved densities per unit volume: mass, momentum, total energy (internal + kinetic).
struct Conserved {
  double mass = 0;
  Vec3 mom{0, 0, 0};
  double energy = 0;
};

inline Conserved to_conserved(const Primitive& w, double gamma) {
  const double ke = 0.5 * w.rho * dot(w.v, w.v);
  return {w.rho, w.rho * w.v, w.P / (gamma - 1) + ke};
}

inline Primitive to_primitive(const Conserved& u, double gamma) {
  Primitive w;
  w.rho = u.mass;
  w.v = (1.0 / u.mass) * u.mom;
  w.P = (gamma - 1) * (u.energy - 0.5 * dot(u.mom, w.v));
  return w;
}

inline double sound_speed(const Primitive& w, double gamma) { return std::sqrt(gamma * w.P / w.rho); }
inline double specific_internal_energy(const Primitive& w, double gamma) { return w.P / ((gamma - 1) * w.rho); }

}  // namespace hb
