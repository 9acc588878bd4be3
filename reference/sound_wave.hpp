// Linear acoustic wave of the Euler equations (e.g. Stone et al. 2008, ApJS 178, 137, §8.1, for the
// Athena linear-wave test; Landau & Lifshitz, Fluid Mechanics §64): a right-moving simple wave of
// small amplitude A on a uniform state (rho0, P0) at rest,
//   rho = rho0 (1 + A sin(k s - w t)),  v = c A sin(k s - w t),  P = P0 + c^2 rho0 A sin(k s - w t),
// with c = sqrt(gamma P0 / rho0), k = 2 pi / wavelength, w = c k. s is the distance along the
// propagation direction (for a diagonal wave in 2D/3D, s = n.x with n the unit wave vector) and v
// the velocity along it. A bulk flow u0 is a Galilean shift: state(s - u0 t, t) with v + u0.
#pragma once
#include "reference/state.hpp"

namespace hb::ref {

struct SoundWave {
  double rho0, P0, gamma, amplitude, wavelength;
  RiemannState at(double s, double t) const;  // (rho, v along the wave, P)
  double sound_speed() const;                 // c = sqrt(gamma P0 / rho0)
};

}  // namespace hb::ref
