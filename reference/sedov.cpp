// Sedov-Taylor standard case (Kamm & Timmes 2007, LA-UR-07-2849; Sedov 1959, ch. IV), see sedov.hpp.
//
// Derivation of the ODEs used here (radial Euler equations with geometry factor j-1, similarity
// ansatz of sedov.hpp, r_s ~ t^delta so r_s r_s''/r_s'^2 = (delta-1)/delta = -j/2; F = V lambda):
//   continuity:  (F - lambda) G' + G F' + (j-1) G F / lambda = 0
//   momentum:    -j/2 F + (F - lambda) F' + P~'/G = 0
//   entropy:     -j + (F - lambda) (P~'/P~ - gamma G'/G) = 0            (' = d/dlambda)
// Solved for F' with iZ = G lambda^2 / P~ (inverse squared scaled sound speed, times gamma):
//   F'          = [j V (V-1)/2 iZ - (j - gamma (j-1) V)] / ((V-1)^2 iZ - gamma)
//   dV/ds       = F' - V
//   d lnG/ds    = -(F' + (j-1) V) / (V - 1)
//   d lnP~/ds   = (j - gamma F' - gamma (j-1) V) / (V - 1)
// Sedov's energy integral (no energy flux through a surface lambda = const, since the energy inside
// it is constant in time): (G F^2/2 + P~/(gamma-1)) (F - lambda) + P~ F = 0, i.e.
//   iZ(V) = 2 (gamma V - 1) / ((gamma - 1) V^2 (1 - V)),
// closes the V equation. Shock (lambda = 1, strong Rankine-Hugoniot): V = 2/(gamma+1),
// G = (gamma+1)/(gamma-1), P~ = 2/(gamma+1). Centre: V -> 1/gamma, G ~ lambda^(j/(gamma-1)).
// Energy: E = delta^2 sigma_j I E, I = int_0^1 (G F^2/2 + P~/(gamma-1)) lambda^(j-1) dlambda,
// sigma = 1, 2 pi, 4 pi  =>  xi0 = (delta^2 sigma_j I)^(-1/(j+2)).
#include "reference/sedov.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hb::ref {
namespace {

constexpr double kStep = 5e-4;       // table spacing in s = ln(lambda)
constexpr double kLambdaMin = 1e-5;  // below: central power law
constexpr int kSubsteps = 2;         // RK4 steps per table interval

struct Rhs {
  int j;
  double g;
  // derivative of (V, lnG, lnP, I) with respect to s
  std::array<double, 4> operator()(double s, const std::array<double, 4>& y) const {
    const double V = y[0];
    const double iz = 2 * (g * V - 1) / ((g - 1) * V * V * (1 - V));
    const double den = (V - 1) * (V - 1) * iz - g;
    if (!(den < 0)) throw std::runtime_error("Sedov: similarity ODE met its sonic singularity");
    const double fp = (j * V * (V - 1) / 2 * iz - (j - g * (j - 1) * V)) / den;
    const double lam = std::exp(s);
    const double G = std::exp(y[1]), P = std::exp(y[2]);
    return {fp - V, -(fp + (j - 1) * V) / (V - 1), (j - g * fp - g * (j - 1) * V) / (V - 1),
            std::pow(lam, j) * (0.5 * G * V * V * lam * lam + P / (g - 1))};
  }
};

double geometry_factor(int j) { return j == 1 ? 1.0 : (j == 2 ? 2 * std::numbers::pi : 4 * std::numbers::pi); }

}  // namespace

Sedov::Sedov(int geometry, double gamma, double energy, double rho0)
    : j_(geometry), g_(gamma), e_(energy), rho0_(rho0) {
  if (j_ < 1 || j_ > 3) throw std::invalid_argument("Sedov: geometry must be 1, 2 or 3");
  if (!(g_ > 1) || !std::isfinite(g_)) throw std::invalid_argument("Sedov: gamma must be > 1");
  if (!(e_ > 0) || !std::isfinite(e_)) throw std::invalid_argument("Sedov: energy must be > 0");
  if (!(rho0_ > 0) || !std::isfinite(rho0_)) throw std::invalid_argument("Sedov: rho0 must be > 0");

  const Rhs rhs{j_, g_};
  ds_ = kStep;
  const int n = static_cast<int>(std::ceil(-std::log(kLambdaMin) / ds_));
  table_.resize(n + 1);
  std::array<double, 4> y{2 / (g_ + 1), std::log((g_ + 1) / (g_ - 1)), std::log(2 / (g_ + 1)), 0.0};
  const double h = -ds_ / kSubsteps;
  for (int k = 0; k <= n; ++k) {
    const double s = -k * ds_;
    const auto d = rhs(s, y);
    table_[k] = {{y[0], y[1], y[2]}, {d[0], d[1], d[2]}};
    if (k == n) break;
    for (int m = 0; m < kSubsteps; ++m) {  // classical RK4, s decreasing
      const double s0 = s + m * h;
      const auto k1 = rhs(s0, y);
      std::array<double, 4> t;
      for (int i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k1[i];
      const auto k2 = rhs(s0 + 0.5 * h, t);
      for (int i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k2[i];
      const auto k3 = rhs(s0 + 0.5 * h, t);
      for (int i = 0; i < 4; ++i) t[i] = y[i] + h * k3[i];
      const auto k4 = rhs(s0 + h, t);
      for (int i = 0; i < 4; ++i) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
  }
  // y[3] = -int_0^{s_min} (...) ds (integrated with decreasing s); add the central tail
  // int_0^{lambda_min}: P~ ~ const, G ~ lambda^q with q = d lnG/ds at the last node.
  const Node& last = table_.back();
  const double lmin = std::exp(-n * ds_);
  const double q = last.dy[1];
  const double tail = std::pow(lmin, j_) * std::exp(last.y[2]) / ((g_ - 1) * j_) +
                      0.5 * last.y[0] * last.y[0] * std::exp(last.y[1]) * std::pow(lmin, j_ + 2) / (q + j_ + 2);
  const double integral = -y[3] + tail;
  const double delta = 2.0 / (j_ + 2);
  alpha_ = delta * delta * geometry_factor(j_) * integral;
  xi0_ = std::pow(alpha_, -1.0 / (j_ + 2));
}

double Sedov::shock_radius(double t) const {
  if (!(t > 0)) return 0;
  return xi0_ * std::pow(e_ * t * t / rho0_, 1.0 / (j_ + 2));
}

double Sedov::shock_speed(double t) const {
  if (!(t > 0)) return 0;
  return 2.0 / (j_ + 2) * shock_radius(t) / t;
}

void Sedov::interpolate(double s, double& V, double& lnG, double& lnP) const {
  const int n = static_cast<int>(table_.size()) - 1;
  const double x = -s / ds_;
  if (!(x < n)) {  // centre: V and P~ have converged; G continues as a power law
    const Node& a = table_.back();
    V = a.y[0];
    lnP = a.y[2];
    lnG = a.y[1] + a.dy[1] * (s + n * ds_);
    return;
  }
  const int k = x > 0 ? static_cast<int>(x) : 0;
  const double u = x - k, h = -ds_;  // u in [0, 1] from node k to node k+1
  const double u2 = u * u, u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  const Node& a = table_[k];
  const Node& b = table_[k + 1];
  double out[3];
  for (int i = 0; i < 3; ++i) out[i] = h00 * a.y[i] + h10 * h * a.dy[i] + h01 * b.y[i] + h11 * h * b.dy[i];
  V = out[0];
  lnG = out[1];
  lnP = out[2];
}

RiemannState Sedov::similarity(double lambda) const {
  lambda = std::abs(lambda);
  if (lambda > 1) return {1, 0, 0};
  double V, lnG, lnP;
  interpolate(std::log(lambda), V, lnG, lnP);  // log(0) = -inf: G = 0, V, P~ central values
  return {std::exp(lnG), V * lambda, std::exp(lnP)};
}

RiemannState Sedov::at(double r, double t) const {
  if (!(t > 0)) return {rho0_, 0, 0};
  const double rs = shock_radius(t);
  const double ra = std::abs(r);
  if (ra > rs) return {rho0_, 0, 0};
  const double lambda = ra / rs;
  double V, lnG, lnP;
  interpolate(std::log(lambda), V, lnG, lnP);
  const double us = 2.0 / (j_ + 2) * rs / t;
  const double v = us * V * lambda;
  return {rho0_ * std::exp(lnG), (j_ == 1 && r < 0) ? -v : v, rho0_ * us * us * std::exp(lnP)};
}

double Sedov::energy_integral(double t) const {
  // Composite 5-point Gauss-Legendre on equal panels in r; the integrand is smooth on [0, r_s].
  static constexpr double xg[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                   0.9061798459386640};
  static constexpr double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                                   0.2369268850561891};
  const double rs = shock_radius(t);
  const int panels = 4000;
  const double w = rs / panels;
  const double sigma = geometry_factor(j_);
  double sum = 0;
  for (int p = 0; p < panels; ++p) {
    const double mid = (p + 0.5) * w;
    double part = 0;
    for (int q = 0; q < 5; ++q) {
      const double r = mid + 0.5 * w * xg[q];
      const RiemannState st = at(r, t);
      part += wg[q] * (0.5 * st.rho * st.u * st.u + st.P / (g_ - 1)) * std::pow(r, j_ - 1);
    }
    sum += 0.5 * w * part;
  }
  return sigma * sum;
}

}  // namespace hb::ref
