// Plain state types shared by the exact and analytic solutions of reference/.
// A RiemannState is a one-dimensional primitive state (density, velocity along the normal or the
// radius, pressure); the 2D Yee vortex returns a YeeState with both velocity components.
#pragma once

namespace hb::ref {

struct RiemannState {
  double rho, u, P;
};

// Wave speeds of a Riemann fan (Toro, Riemann Solvers, 3rd ed., §4.4-4.6).
//  - A shock has head == tail (the shock speed).
//  - A rarefaction has head = u_K -/+ c_K and tail = u* -/+ c*_K.
//  - Vacuum: `vacuum` is true; left_tail / right_tail are the speeds of the vacuum fronts
//    (Toro §4.6) and `contact` is their midpoint (the vacuum has no contact).
struct RiemannWaves {
  double left_head, left_tail, contact, right_tail, right_head;
  bool left_shock, right_shock;
  bool vacuum;
};

struct YeeState {
  double rho, vx, vy, P;
};

}  // namespace hb::ref
