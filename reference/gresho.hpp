// Gresho-Chan vortex (Gresho & Chan 1990, Int. J. Numer. Meth. Fluids 11, 621; the set-up of
// Liska & Wendroff 2003 and Springel 2010 §8.3), as PROBLEMS.md's `gresho` defines it, rho = 1:
//   v_phi = 5 r          (r < 0.2),  2 - 5 r                          (0.2 <= r < 0.4),  0 beyond;
//   P     = 5 + 12.5 r^2 (r < 0.2),  9 + 12.5 r^2 - 20 r + 4 ln(5 r)  (0.2 <= r < 0.4),  3 + 4 ln 2.
// P balances the centrifugal term, dP/dr = rho v_phi^2 / r, and is continuous at 0.2 and 0.4.
#pragma once

namespace hb::ref {

double gresho_vphi(double r);      // azimuthal velocity at radius |r|
double gresho_pressure(double r);  // pressure at radius |r|

}  // namespace hb::ref
