// Exact solution of the Riemann problem of the 1D Euler equations for an ideal gas.
// Follows Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics", 3rd ed. (2009), ch. 4:
//  - the pressure function f(p) = f_L(p) + f_R(p) + (u_R - u_L) and u* (§4.2, eqs. 4.5-4.9),
//  - its root p* by Newton-Raphson (§4.3.1) from the initial guesses of §4.3.2 chosen adaptively as
//    in §9.5.1 (PVRS when the pressure ratio is small, TRRS -- exact when both waves are
//    rarefactions -- when p* < min(p_L, p_R), else TSRS, iterated), safeguarded by a bracket so that it
//    converges for every admissible input,
//  - the star densities and wave speeds of shocks and rarefactions (§4.4),
//  - sampling of the self-similar solution at xi = (x - x0)/t (§4.5, Fig. 4.14),
//  - the three vacuum cases of §4.6 (vacuum right, vacuum left, vacuum generated when
//    u_R - u_L >= 2 (c_L + c_R)/(gamma - 1), the pressure positivity condition failing).
// Construction is cheap (a few pow/sqrt per Newton iteration, no heap allocation) so the class can
// serve as the exact flux solver of a mesh code: RiemannExact(g, L, R).sample(0) is the Godunov state.
#pragma once
#include "reference/state.hpp"

namespace hb::ref {

class RiemannExact {
 public:
  // rho >= 0 and P >= 0 on both sides, gamma > 1; rho == 0 is a vacuum state (its u, P are ignored).
  // Throws std::invalid_argument otherwise.
  RiemannExact(double gamma, RiemannState left, RiemannState right);

  // Star region. With vacuum: p* = 0, rho* = 0 and u* is the (mean) speed of the vacuum front(s).
  double p_star() const { return p_star_; }
  double u_star() const { return u_star_; }
  double rho_star_left() const { return rho_star_l_; }
  double rho_star_right() const { return rho_star_r_; }

  // The solution at xi = (x - x0)/t; xi = -inf / +inf give the initial left / right states. In a
  // vacuum region rho = P = 0 and u is the local vacuum-front speed (finite, never NaN).
  RiemannState sample(double xi) const;
  RiemannWaves waves() const;

  double gamma() const { return g_; }
  RiemannState left() const { return l_; }
  RiemannState right() const { return r_; }
  int iterations() const { return iterations_; }  // Newton iterations used for p* (diagnostic)

 private:
  RiemannState sample_left(double xi) const;
  RiemannState sample_right(double xi) const;

  double g_;
  RiemannState l_, r_;
  double cl_ = 0, cr_ = 0;
  double p_star_ = 0, u_star_ = 0, rho_star_l_ = 0, rho_star_r_ = 0;
  // Left wave: head and tail speeds (equal for a shock); right wave likewise.
  double sl_head_ = 0, sl_tail_ = 0, sr_tail_ = 0, sr_head_ = 0;
  bool left_shock_ = false, right_shock_ = false;
  enum class Vacuum : unsigned char { none, left, right, both, generated } vacuum_ = Vacuum::none;
  int iterations_ = 0;
};

}  // namespace hb::ref
