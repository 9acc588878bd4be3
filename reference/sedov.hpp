// Sedov-Taylor point blast in a uniform cold medium: the "standard case" of Kamm & Timmes (2007),
// "On efficient generation of numerically robust Sedov solutions", LA-UR-07-2849 (omega = 0,
// rho = rho0 ahead of the shock, zero ambient pressure, any gamma > 1), after Sedov (1959) ch. IV.
//
// Shock radius r_s(t) = xi0 (E t^2 / rho0)^(1/(j+2)), j = geometry; Kamm & Timmes' alpha is
// xi0^-(j+2). The energy E is
//   geometry 1 (planar):      per unit area, in the half-space x >= 0 (i.e. a blast against a
//                             reflecting wall at x = 0; the symmetric two-sided slab holds 2E);
//   geometry 2 (cylindrical): per unit length;
//   geometry 3 (spherical):   total.
// E = integral over 0 <= r <= r_s of (rho v^2/2 + P/(gamma-1)) dV, dV = dx, 2 pi r dr, 4 pi r^2 dr.
//
// Method. With lambda = r/r_s, v = (delta r / t) V(lambda), rho = rho0 G(lambda),
// P = rho0 Us^2 P~(lambda), delta = 2/(j+2), Us = dr_s/dt, the Euler equations become ODEs in
// s = ln(lambda) (Sedov 1959, ch. IV). They are integrated inward from the strong-shock Rankine-
// Hugoniot state at lambda = 1 with the sound speed taken from Sedov's algebraic energy integral
// (no energy flux through a surface lambda = const; the z(V) relation of Kamm & Timmes' closed form),
// which turns the unstable inward direction of the full system into a stable one. The profile is
// tabulated once on a fine uniform grid in s (cubic Hermite interpolation with the ODE's own
// derivatives; <= 5e-9 relative for gamma >= 1.1, measured against a 5x finer table) and continued below
// lambda = 1e-5 by the central power law rho ~ r^(j/(gamma-1)), P -> const. xi0 follows from the energy
// integral over the table.
#pragma once
#include <array>
#include <vector>

#include "reference/state.hpp"

namespace hb::ref {

class Sedov {
 public:
  // geometry 1, 2, 3; gamma > 1; energy > 0; rho0 > 0. Throws std::invalid_argument otherwise.
  Sedov(int geometry, double gamma, double energy, double rho0);

  double xi0() const { return xi0_; }
  double alpha() const { return alpha_; }  // Kamm & Timmes' alpha: E = alpha rho0 r_s^(j+2) / t^2
  double shock_radius(double t) const;
  double shock_speed(double t) const;  // dr_s/dt = delta r_s / t

  // (rho, radial velocity, P) at radius r and time t > 0; ambient (rho0, 0, 0) for r > r_s(t) and
  // for t <= 0. The shock itself (r == r_s) belongs to the post-shock side. Planar: r is x and
  // x < 0 is the mirror image (v < 0); cylindrical/spherical: |r| is used.
  RiemannState at(double r, double t) const;
  // Self-similar profile at lambda = r/r_s in [0, 1]: rho/rho0, v/Us, P/(rho0 Us^2).
  RiemannState similarity(double lambda) const;
  // Integral of (rho v^2/2 + P/(gamma-1)) dV over 0 <= r <= r_s(t), by composite Gauss-Legendre
  // quadrature of at(): equals E (independently of t) when the profile is right.
  double energy_integral(double t) const;

  int geometry() const { return j_; }
  double gamma() const { return g_; }
  double energy() const { return e_; }
  double rho0() const { return rho0_; }

 private:
  struct Node {
    std::array<double, 3> y;   // V, ln G, ln P~
    std::array<double, 3> dy;  // their derivatives with respect to s = ln(lambda)
  };
  void interpolate(double s, double& V, double& lnG, double& lnP) const;

  int j_;
  double g_, e_, rho0_;
  double xi0_ = 0, alpha_ = 0;
  double ds_ = 0;
  std::vector<Node> table_;  // node k at s = -k ds_
};

}  // namespace hb::ref
