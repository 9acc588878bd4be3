// Linear sound wave, see sound_wave.hpp.
#include "reference/sound_wave.hpp"

#include <cmath>
#include <numbers>

namespace hb::ref {

double SoundWave::sound_speed() const { return std::sqrt(gamma * P0 / rho0); }

RiemannState SoundWave::at(double s, double t) const {
  const double c = sound_speed();
  const double k = 2 * std::numbers::pi / wavelength;
  const double d = amplitude * std::sin(k * (s - c * t));
  return {rho0 * (1 + d), c * d, P0 + c * c * rho0 * d};
}

}  // namespace hb::ref
