// Exact Riemann solver; sections refer to Toro, Riemann Solvers and Numerical Methods for Fluid
// Dynamics, 3rd ed. (2009), chapter 4 (and §9.5.1 for the choice of initial guess).
#include "reference/riemann_exact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hb::ref {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Constants of one side K for the pressure function (§4.2, eq. 4.8).
struct Side {
  double rho, u, p, c;
  double A, B;  // A_K = 2/((g+1) rho_K), B_K = (g-1)/(g+1) p_K
};

Side make_side(const RiemannState& s, double g) {
  const double c = s.rho > 0 ? std::sqrt(g * s.P / s.rho) : 0.0;
  return {s.rho, s.u, s.P, c, 2.0 / ((g + 1) * s.rho), (g - 1) / (g + 1) * s.P};
}

// f_K(p) and f_K'(p) (§4.2, §4.3.1): shock branch for p > p_K, rarefaction branch otherwise. A cold side (p_K
// = 0) only ever has the shock branch; p > 0 here.
void pressure_function(double p, const Side& K, double g, double& f, double& df) {
  if (p > K.p) {
    // (p - p_K) sqrt(A_K/(p + B_K)), written so that a tiny p + B_K (cold side) cannot overflow.
    const double q = std::sqrt(K.A) / std::sqrt(p + K.B);
    f = (p - K.p) * q;
    df = q * (1.0 - 0.5 * (p - K.p) / (p + K.B));
  } else {
    const double ratio = p / K.p;
    f = 2.0 * K.c / (g - 1) * (std::pow(ratio, 0.5 * (g - 1) / g) - 1.0);
    df = std::pow(ratio, -0.5 * (g + 1) / g) / (K.rho * K.c);
  }
}

double pressure_function_value(double p, const Side& K, double g) {
  if (p <= 0) return K.p > 0 ? -2.0 * K.c / (g - 1) : 0.0;
  double f, df;
  pressure_function(p, K, g, f, df);
  return f;
}

// Initial guess for p* (§4.3.2), chosen as the adaptive noniterative solver of §9.5.1 does.
// Returns the exact p* (and sets `exact`) in the two-rarefaction case, where TRRS is exact.
double initial_guess(const Side& L, const Side& R, double g, bool& exact) {
  exact = false;
  const double du = R.u - L.u;
  const double pmin = std::min(L.p, R.p), pmax = std::max(L.p, R.p);
  // PVRS: linearised primitive-variable solution.
  const double ppv = std::max(0.0, 0.5 * (L.p + R.p) - 0.125 * du * (L.rho + R.rho) * (L.c + R.c));
  if (pmin > 0) {
    // Both waves rarefactions <=> f(pmin) >= 0 (f is increasing): the TRRS value is exact.
    if (pressure_function_value(pmin, L, g) + pressure_function_value(pmin, R, g) + du >= 0) {
      const double z = 0.5 * (g - 1) / g;
      const double num = L.c + R.c - 0.5 * (g - 1) * du;
      exact = true;
      return std::pow(num / (L.c / std::pow(L.p, z) + R.c / std::pow(R.p, z)), 1.0 / z);
    }
    if (pmax / pmin <= 2.0 && ppv >= pmin && ppv <= pmax) return ppv;
  }
  // TSRS from p0 = PVRS (p* > pmin here), iterated: p* is the fixed point of p -> TSRS(p0 = p) when
  // both waves are shocks, and with extreme density ratios the PVRS-based p0 is poor. Three passes
  // bring the worst of 2000 random states (10^+-3 in rho and P) from 19 Newton iterations to 9.
  // Floor: pmin, or a tiny fraction of the problem's pressure scale (never 0, where f_K' is singular).
  const double scale = pmax + (L.rho + R.rho) * (du * du + L.c * L.c + R.c * R.c);
  const double floor = std::max(pmin, 1e-12 * scale);
  double p1 = std::max(ppv, floor);
  for (int k = 0; k < 3; ++k) {
    const double gl = std::sqrt(L.A / (p1 + L.B)), gr = std::sqrt(R.A / (p1 + R.B));
    p1 = std::max((gl * L.p + gr * R.p - du) / (gl + gr), floor);
  }
  return p1;
}

}  // namespace

RiemannExact::RiemannExact(double gamma, RiemannState left, RiemannState right) : g_(gamma), l_(left), r_(right) {
  if (!(gamma > 1) || !std::isfinite(gamma)) throw std::invalid_argument("RiemannExact: gamma must be > 1");
  for (const RiemannState* s : {&left, &right}) {
    if (!(s->rho >= 0) || !(s->P >= 0) || !std::isfinite(s->rho) || !std::isfinite(s->P) || !std::isfinite(s->u))
      throw std::invalid_argument("RiemannExact: need finite rho >= 0, P >= 0 and u on both sides");
  }
  const double g = g_;
  const double g1 = (g - 1) / (g + 1);

  // --- vacuum cases, §4.6 -----------------------------------------------------------------
  const bool lvac = !(l_.rho > 0), rvac = !(r_.rho > 0);
  if (lvac) l_ = {0, 0, 0};
  if (rvac) r_ = {0, 0, 0};
  const Side L = make_side(l_, g), R = make_side(r_, g);
  cl_ = L.c;
  cr_ = R.c;
  if (lvac && rvac) {
    vacuum_ = Vacuum::both;
    return;
  }
  if (rvac) {  // §4.6.1: left rarefaction into vacuum, front at S*L = u_L + 2 c_L/(g-1)
    vacuum_ = Vacuum::right;
    sl_head_ = L.u - L.c;
    sl_tail_ = sr_tail_ = sr_head_ = u_star_ = L.u + 2 * L.c / (g - 1);
    return;
  }
  if (lvac) {  // §4.6.2: right rarefaction into vacuum, front at S*R = u_R - 2 c_R/(g-1)
    vacuum_ = Vacuum::left;
    sr_head_ = R.u + R.c;
    sr_tail_ = sl_tail_ = sl_head_ = u_star_ = R.u - 2 * R.c / (g - 1);
    return;
  }
  const double du = R.u - L.u;
  if (du >= 2 * (L.c + R.c) / (g - 1)) {  // §4.6.3: the pressure positivity condition fails
    vacuum_ = Vacuum::generated;
    sl_head_ = L.u - L.c;
    sl_tail_ = L.u + 2 * L.c / (g - 1);
    sr_tail_ = R.u - 2 * R.c / (g - 1);
    sr_head_ = R.u + R.c;
    u_star_ = 0.5 * (sl_tail_ + sr_tail_);
    return;
  }

  // --- p*: safeguarded Newton-Raphson on f(p) = 0 (§4.3.1) ---------------------------------------
  // f is increasing and concave (§4.3.1) and f(0+) < 0 here. Phase 1 is plain Newton, which converges
  // in a few steps from the guess. Near-singular cases (a cold side, where f_K ~ sqrt(p), or gamma -> 1,
  // where the rarefaction branch has f_K' ~ 1/p) can make Newton crawl; phase 2 then brackets the root
  // with lo > 0 and mixes Newton with bisection in ln p, so every admissible input converges.
  bool exact = false;
  double p = initial_guess(L, R, g, exact);
  auto eval = [&](double q, double& f, double& df) {
    double fl, dfl, fr, dfr;
    pressure_function(q, L, g, fl, dfl);
    pressure_function(q, R, g, fr, dfr);
    f = fl + fr + du;
    df = dfl + dfr;
  };
  if (!exact) {
    double lo = 0, hi = kInf, f = 0, df = 0;
    bool converged = false;
    for (iterations_ = 1; iterations_ <= 10; ++iterations_) {
      eval(p, f, df);
      if (f == 0) {
        converged = true;
        break;
      }
      if (f < 0)
        lo = std::max(lo, p);
      else
        hi = std::min(hi, p);
      const double pn = p - f / df;
      if (!std::isfinite(pn) || !std::isfinite(df)) break;  // leave it to phase 2
      // Converged: the Newton correction is at round-off level (the sign of f is noise there).
      if (std::abs(pn - p) <= 1e-13 * p) {
        if (pn > lo && pn < hi) p = pn;
        converged = true;
        break;
      }
      if (!(pn > lo && pn < hi)) break;
      p = pn;
    }
    if (!converged) {
      // Bracket: f(lo) < 0 < f(hi) with 0 < lo < hi (f(0+) < 0; f grows like sqrt(p)).
      if (!(lo > 0)) {
        lo = std::min(p, hi);
        for (eval(lo, f, df); f >= 0 && lo > 1e-290; eval(lo, f, df)) lo *= 1e-3;
        if (f >= 0) hi = lo;  // p* underflows: the clamp below takes over
      }
      if (!std::isfinite(hi)) {
        hi = std::max(lo, p);
        for (eval(hi, f, df); f <= 0; eval(hi, f, df)) hi *= 8;
      }
      p = std::sqrt(lo) * std::sqrt(hi);
      double f_prev = kInf;
      for (; iterations_ <= 300 && hi > lo * (1 + 1e-13); ++iterations_) {
        eval(p, f, df);
        if (f == 0) break;
        if (f < 0)
          lo = p;
        else
          hi = p;
        // Newton in ln p: exact for the gamma -> 1 rarefaction branch f ~ ln p, safe in the bracket.
        double pn = p * std::exp(-f / (p * df));
        if (std::abs(pn - p) <= 1e-13 * p && pn > lo && pn < hi) {
          p = pn;
          break;
        }
        // Bisect (in ln p) when Newton leaves the bracket, stalls or fails to halve |f|.
        if (!(pn > lo && pn < hi) || pn == p || std::abs(f) > 0.5 * f_prev) pn = std::sqrt(lo) * std::sqrt(hi);
        f_prev = std::abs(f);
        if (pn == p) break;  // the bracket is at round-off
        p = pn;
      }
    }
  }
  // p* below ~1e-290 is not representable in practice (it happens only for gamma -> 1 next to a
  // near-vacuum state, where p* can be e^-1000 p_K): keep it positive so every formula below stays
  // finite; the star state is then the limit p* -> 0+ to double precision.
  p = std::max(p, 1e-290);
  p_star_ = p;
  {
    double fl, dfl, fr, dfr;
    pressure_function(p, L, g, fl, dfl);
    pressure_function(p, R, g, fr, dfr);
    // §4.2, eq. 4.9, u* = (u_L + u_R)/2 + (f_R - f_L)/2, plus the first-order correction for the
    // residual f (zero at the root; it matters only for the clamped p* above).
    const double f = fl + fr + du, df = dfl + dfr;
    const double corr = std::isfinite(df) && df > 0 ? 0.5 * f * (dfl - dfr) / df : 0.0;
    u_star_ = 0.5 * (L.u + R.u) + 0.5 * (fr - fl) + (std::isfinite(corr) ? corr : 0.0);
  }

  // --- star densities and wave speeds -----------------------------------------------------------
  if (p > L.p) {  // left shock (§4.4.1); speed written with the mass flux Q_L = sqrt((p*+B_L)/A_L)
    left_shock_ = true;
    rho_star_l_ = L.rho * (p + g1 * L.p) / (g1 * p + L.p);
    sl_head_ = sl_tail_ = L.u - std::sqrt((p + L.B) / L.A) / L.rho;
  } else {  // left rarefaction (§4.4.2)
    rho_star_l_ = L.rho * std::pow(p / L.p, 1.0 / g);
    sl_head_ = L.u - L.c;
    sl_tail_ = u_star_ - L.c * std::pow(p / L.p, 0.5 * (g - 1) / g);
  }
  if (p > R.p) {  // right shock (§4.4.3)
    right_shock_ = true;
    rho_star_r_ = R.rho * (p + g1 * R.p) / (g1 * p + R.p);
    sr_head_ = sr_tail_ = R.u + std::sqrt((p + R.B) / R.A) / R.rho;
  } else {  // right rarefaction (§4.4.4)
    rho_star_r_ = R.rho * std::pow(p / R.p, 1.0 / g);
    sr_head_ = R.u + R.c;
    sr_tail_ = u_star_ + R.c * std::pow(p / R.p, 0.5 * (g - 1) / g);
  }
}

// Left of the contact (§4.5, Fig. 4.14 left half); inside the fan the solution of §4.4.2.
RiemannState RiemannExact::sample_left(double xi) const {
  const double g = g_;
  if (xi <= sl_head_) return l_;
  if (left_shock_ || xi >= sl_tail_) return {rho_star_l_, u_star_, p_star_};
  const double a = std::max(0.0, 2 / (g + 1) + (g - 1) / ((g + 1) * cl_) * (l_.u - xi));
  return {l_.rho * std::pow(a, 2 / (g - 1)), 2 / (g + 1) * (cl_ + 0.5 * (g - 1) * l_.u + xi),
          l_.P * std::pow(a, 2 * g / (g - 1))};
}

// Right of the contact (§4.5, Fig. 4.14 right half); inside the fan that of §4.4.4.
RiemannState RiemannExact::sample_right(double xi) const {
  const double g = g_;
  if (xi >= sr_head_) return r_;
  if (right_shock_ || xi <= sr_tail_) return {rho_star_r_, u_star_, p_star_};
  const double a = std::max(0.0, 2 / (g + 1) - (g - 1) / ((g + 1) * cr_) * (r_.u - xi));
  return {r_.rho * std::pow(a, 2 / (g - 1)), 2 / (g + 1) * (-cr_ + 0.5 * (g - 1) * r_.u + xi),
          r_.P * std::pow(a, 2 * g / (g - 1))};
}

RiemannState RiemannExact::sample(double xi) const {
  switch (vacuum_) {
    case Vacuum::none:
      return xi <= u_star_ ? sample_left(xi) : sample_right(xi);
    case Vacuum::both:
      return {0, 0, 0};
    case Vacuum::right:  // §4.6.1
      return xi < sl_tail_ ? sample_left(xi) : RiemannState{0, sl_tail_, 0};
    case Vacuum::left:  // §4.6.2
      return xi > sr_tail_ ? sample_right(xi) : RiemannState{0, sr_tail_, 0};
    case Vacuum::generated:  // §4.6.3; in the vacuum u = xi lies between the two fronts
      if (xi < sl_tail_) return sample_left(xi);
      if (xi > sr_tail_) return sample_right(xi);
      return {0, xi, 0};
  }
  return {0, 0, 0};
}

RiemannWaves RiemannExact::waves() const {
  RiemannWaves w{sl_head_, sl_tail_, u_star_, sr_tail_, sr_head_, left_shock_, right_shock_, vacuum_ != Vacuum::none};
  return w;
}

}  // namespace hb::ref
