// Newton-with-bisection solve for the smoothing length (see smoothing_length.hpp).
#include "solvers/common/smoothing_length.hpp"

#include <cmath>

namespace hb {

namespace {

// g(H) = V_d sigma sum_j f(q_j) - N and dg/dH = -V_d sigma sum_j f'(q_j) q_j / H.
void neighbour_excess(const Kernel& k, const double* r2, std::size_t count, double H, double n_target, double& g,
                      double& dg) {
  const double ih = 1.0 / H, ih2 = ih * ih;
  double s = 0, ds = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const double q2 = r2[j] * ih2;
    if (q2 >= 1) continue;
    const double q = std::sqrt(q2);
    s += k.f(q);
    ds -= k.df(q) * q;
  }
  const double c = unit_ball_volume(k.dim()) * k.sigma();
  g = c * s - n_target;
  dg = c * ds * ih;
}

}  // namespace

void kernel_sum(const Kernel& k, const double* r2, std::size_t count, double H, double& n, double& dn_dH) {
  const double ih = 1.0 / H, ih2 = ih * ih;
  double s = 0, ds = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const double q2 = r2[j] * ih2;
    if (q2 >= 1) continue;
    const double q = std::sqrt(q2);
    s += k.f(q);
    ds += k.df(q) * q;
  }
  const double norm = k.norm(H);
  n = norm * s;
  // d/dH [sigma H^-d sum f(r/H)] = -(d/H) n - (sigma H^-d / H) sum f'(q) q
  dn_dH = -(k.dim() * ih) * n - norm * ih * ds;
}

SmoothingLengthResult solve_smoothing_length(const Kernel& k, const double* r2, std::size_t count, double n_target,
                                             double H_guess, double R_max, double tol, int max_iterations,
                                             bool final_sum) {
  SmoothingLengthResult res;
  double g, dg;
  neighbour_excess(k, r2, count, R_max, n_target, g, dg);
  if (g < 0) {  // too few candidates even at the full radius
    res.H = R_max;
    res.beyond_radius = true;
    kernel_sum(k, r2, count, R_max, res.kernel_sum, res.dkernel_sum);
    return res;
  }
  double a = 0, b = R_max;  // bracket: g(a) < 0 <= g(b)
  double H = H_guess > 0 && H_guess < R_max ? H_guess : 0.5 * R_max;
  for (int it = 1; it <= max_iterations; ++it) {
    res.iterations = it;
    neighbour_excess(k, r2, count, H, n_target, g, dg);
    if (g == 0) {  // exactly at the root (a lattice spacing that divides H)
      res.converged = true;
      break;
    }
    if (g < 0) a = H;
    else b = H;
    double Hn = dg > 0 ? H - g / dg : -1.0;
    if (!(Hn > a && Hn < b)) Hn = 0.5 * (a + b);  // Newton left the bracket (or flat g): bisect
    const bool done = std::abs(Hn - H) <= tol * Hn;
    H = Hn;
    if (done) {
      res.converged = true;
      break;
    }
  }
  res.H = H;
  if (final_sum) kernel_sum(k, r2, count, H, res.kernel_sum, res.dkernel_sum);
  return res;
}

}  // namespace hb
