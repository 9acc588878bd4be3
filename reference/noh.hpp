// Noh's implosion problem: W. F. Noh, J. Comput. Phys. 72, 78 (1987), §2 (planar, cylindrical and
// spherical). Cold gas (P0 -> 0) of density rho0 = 1 moving radially inward at speed 1 stagnates at
// the centre behind an outgoing shock of speed D = (gamma - 1)/2.
//   r <  D t: rho = ((gamma+1)/(gamma-1))^dim, u = 0, P = (gamma-1)/2 rho (specific energy 1/2)
//   r >= D t: rho = (1 + t/r)^(dim-1),          u = -1, P = 0
// For gamma = 5/3: D = 1/3 and the post-shock density is 4, 16, 64 in 1D, 2D, 3D.
#pragma once
#include "reference/state.hpp"

namespace hb::ref {

// (rho, radial velocity, P) at radius r and time t >= 0. dim 1: r is x and x < 0 mirrors (u = +1
// there); dim 2, 3: |r|. At t = 0 (and at r = 0 before the shock exists) the initial state
// (rho 1, u = -1, or 0 exactly at the centre, P 0). Throws std::invalid_argument for dim not in
// 1..3 or gamma <= 1.
RiemannState noh(int dim, double gamma, double r, double t);

// Shock radius D t with D = (gamma - 1)/2.
double noh_shock_radius(double gamma, double t);

}  // namespace hb::ref
