// Newton-with-bisection solve for the smoothing length (see smoothing_length.hpp).
#include "solvers/common/smoothing_length.hpp"

#include <cmath>

namespace hb {

namespace {

// g(H) = V_d sigma sum_j f(q_j) - N and dg/dH = -V_d sigma sum_j f'(q_j) q_j / H, for one kernel shape
// (a template, so the shape inlines into the loop).
template <class Shape>
void excess(const Shape& shape, double c, const double* r, std::size_t count, double H, double n_target, double& g,
            double& dg) {
  const double ih = 1.0 / H;
  double s = 0, ds = 0;
  // No branch on q >= 1 (a candidate beyond the support): every shape is 0 there, so adding it leaves
  // the sums exactly as they were, and the branch is mispredicted for candidates near H.
  for (std::size_t j = 0; j < count; ++j) {
    const double q = r[j] * ih;
    s += shape.f(q);
    ds -= shape.df(q) * q;
  }
  g = c * s - n_target;
  dg = c * ds * ih;
}

struct Cubic {
  double f(double q) const { return kernel_shape::cubic(q); }
  double df(double q) const { return kernel_shape::cubic_d(q); }
};
struct Quintic {
  double f(double q) const { return kernel_shape::quintic(q); }
  double df(double q) const { return kernel_shape::quintic_d(q); }
};
struct Generic {
  const Kernel& k;
  double f(double q) const { return k.f(q); }
  double df(double q) const { return k.df(q); }
};

void neighbour_excess(const Kernel& k, const double* r, std::size_t count, double H, double n_target, double& g,
                      double& dg) {
  const double c = unit_ball_volume(k.dim()) * k.sigma();
  switch (k.kind()) {
    case KernelKind::cubic:
      excess(Cubic{}, c, r, count, H, n_target, g, dg);
      break;
    case KernelKind::quintic:
      excess(Quintic{}, c, r, count, H, n_target, g, dg);
      break;
    default:
      excess(Generic{k}, c, r, count, H, n_target, g, dg);
      break;
  }
}

}  // namespace

void kernel_sum(const Kernel& k, const double* r, std::size_t count, double H, double& n, double& dn_dH) {
  const double ih = 1.0 / H;
  double s = 0, ds = 0;
  for (std::size_t j = 0; j < count; ++j) {
    const double q = r[j] * ih;
    if (q >= 1) continue;
    s += k.f(q);
    ds += k.df(q) * q;
  }
  const double norm = k.norm(H);
  n = norm * s;
  // d/dH [sigma H^-d sum f(r/H)] = -(d/H) n - (sigma H^-d / H) sum f'(q) q
  dn_dH = -(k.dim() * ih) * n - norm * ih * ds;
}

SmoothingLengthResult solve_smoothing_length(const Kernel& k, const double* r, std::size_t count, double n_target,
                                             double H_guess, double R_max, double tol, int max_iterations,
                                             bool final_sum) {
  SmoothingLengthResult res;
  double g, dg;
  // Bracket g(a) < 0 <= g(b). That g(R_max) >= 0 is not tested up front: the iteration below does not
  // depend on g(R_max), and N(H) rises with H, so one evaluation with g >= 0 at H < R_max proves it.
  // Only when none is seen (too few candidates, or a guess that never overshoots) is R_max evaluated.
  // The result is the one of testing first, without that extra pass over the candidates (one of
  // about three per particle and step in MFM).
  double a = 0, b = R_max;
  bool bracketed = false;
  double H = H_guess > 0 && H_guess < R_max ? H_guess : 0.5 * R_max;
  for (int it = 1; it <= max_iterations; ++it) {
    res.iterations = it;
    neighbour_excess(k, r, count, H, n_target, g, dg);
    if (g == 0) {  // exactly at the root (a lattice spacing that divides H)
      res.converged = true;
      bracketed = true;
      break;
    }
    if (g < 0) {
      a = H;
    } else {
      b = H;
      bracketed = true;
    }
    double Hn = dg > 0 ? H - g / dg : -1.0;
    if (!(Hn > a && Hn < b)) Hn = 0.5 * (a + b);  // Newton left the bracket (or flat g): bisect
    const bool done = std::abs(Hn - H) <= tol * Hn;
    H = Hn;
    if (done) {
      res.converged = true;
      break;
    }
  }
  if (!bracketed) {
    neighbour_excess(k, r, count, R_max, n_target, g, dg);
    if (g < 0) {  // too few candidates even at the full radius
      res = SmoothingLengthResult{};
      res.H = R_max;
      res.beyond_radius = true;
      kernel_sum(k, r, count, R_max, res.kernel_sum, res.dkernel_sum);
      return res;
    }
  }
  res.H = H;
  if (final_sum) kernel_sum(k, r, count, H, res.kernel_sum, res.dkernel_sum);
  return res;
}

}  // namespace hb
