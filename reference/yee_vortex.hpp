// Isentropic vortex of Yee, Sandham & Djomehri (2000, J. Comput. Phys. 150, 199; also Yee, Vinokur &
// Djomehri 2000, J. Comput. Phys. 162, 33, §4.1) on the uniform state rho_inf = P_inf = 1 (T_inf = 1):
//   (dvx, dvy) = beta/(2 pi) exp((1 - r^2)/2) (-dy, dx),
//   T = P/rho = 1 - (gamma - 1) beta^2 / (8 gamma pi^2) exp(1 - r^2),
//   rho = T^(1/(gamma-1)),  P = T^(gamma/(gamma-1))   (entropy P/rho^gamma = 1 everywhere).
// The pressure gradient balances the centripetal term, dP/dr = rho v_phi^2 / r. The returned velocity
// is the perturbation only: a bulk flow, if the scene has one, is added by the caller (and the
// vortex centre advected with it). PROBLEMS.md's `yee_vortex` uses beta = 5, gamma = 1.4.
#pragma once
#include "reference/state.hpp"

namespace hb::ref {

YeeState yee_vortex(double dx, double dy, double beta, double gamma);

}  // namespace hb::ref
