// The pairwise pieces of the meshless solvers (solvers/mfm/interactions.hpp): the H15 pairwise
// limiter's bounds, symmetry and positivity; the per-particle gradient limiter; the HLLC star state
// against the exact Riemann solver and its mirror symmetry.
#include <gtest/gtest.h>

#include <random>

#include "solvers/mfm/interactions.hpp"

namespace hb::mfm {
namespace {

TEST(PairwiseLimiter, BoundsAndSymmetry) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int it = 0; it < 20000; ++it) {
    const double qi = u(rng), qj = u(rng), frac = 0.2 + 0.6 * std::abs(u(rng)) / 2;
    const double gi = qi + 3 * u(rng), gj = qj + 3 * u(rng);  // arbitrary reconstructions
    for (bool positive : {false, true}) {
      const double a = positive ? std::abs(qi) + 1e-3 : qi, b = positive ? std::abs(qj) + 1e-3 : qj;
      double fi = positive ? std::abs(gi) : gi, fj = positive ? std::abs(gj) : gj;
      double ri = fj, rj = fi;  // the same pair seen from j
      pairwise_limit(a, b, fi, fj, frac, kPsi1, kPsi2, positive);
      pairwise_limit(b, a, ri, rj, 1 - frac, kPsi1, kPsi2, positive);
      // the same up to the rounding of the interpolant (the solver evaluates each pair in one order)
      EXPECT_NEAR(fi, rj, 1e-14 * (1 + std::abs(fi)));
      EXPECT_NEAR(fj, ri, 1e-14 * (1 + std::abs(fj)));
      const double lo = std::min(a, b) - kPsi1 * std::abs(a - b), hi = std::max(a, b) + kPsi1 * std::abs(a - b);
      EXPECT_GE(fi, lo - 1e-12);
      EXPECT_LE(fi, hi + 1e-12);
      EXPECT_GE(fj, lo - 1e-12);
      EXPECT_LE(fj, hi + 1e-12);
      if (positive) {
        EXPECT_GT(fi, 0);
        EXPECT_GT(fj, 0);
      }
      // the face value from the smaller side never exceeds the interpolant by more than psi2 |dq|
      const double mid = a + frac * (b - a);
      if (a < b) {
        EXPECT_LE(fi, mid + kPsi2 * (b - a) + 1e-12);
      }
      if (a > b) {
        EXPECT_GE(fi, mid - kPsi2 * (a - b) - 1e-12);
      }
    }
  }
  double fi = 7, fj = -3;
  pairwise_limit(1.5, 1.5, fi, fj, 0.5, kPsi1, kPsi2, false);
  EXPECT_EQ(fi, 1.5);
  EXPECT_EQ(fj, 1.5);
}

TEST(GradientLimiter, ScalesOnlyWhenNeeded) {
  EXPECT_EQ(gradient_limiter(1.0, 10, 10, 0.1, 0.1), 1.0);
  EXPECT_EQ(gradient_limiter(0.0, 0, 0, 0.1, 0.1), 1.0);
  // change over the reach 1 * 0.5 = 0.5 against min(rise, drop) = 0.2 (no tolerance)
  EXPECT_NEAR(gradient_limiter(1.0, 0.2, 3.0, 0.5, 0.0), 0.4, 1e-15);
  // tolerance: 0.2 + 0.1 * 3 = 0.5 allowed
  EXPECT_NEAR(gradient_limiter(1.0, 0.2, 3.0, 0.5, 0.1), 1.0, 1e-15);
  // a local extremum (drop = 0) allows only the tolerance
  EXPECT_NEAR(gradient_limiter(2.0, 1.0, 0.0, 0.5, 0.1), 0.1, 1e-15);
}

riemann::FaceStateT<0> state(double rho, double vn, double P) {
  riemann::FaceStateT<0> s;
  s.rho = rho;
  s.vn = vn;
  s.P = P;
  return s;
}

// HLLC's star state is exact to first order in the jump (it is built from the linearised PVRS
// pressure): close to the exact solver for the small jumps a converged MUSCL scheme presents at its
// faces, rougher for large jumps (for Sod's full jump S* = 0.61 against the exact 0.93, as HLLC's
// contact estimate is known to be; Toro 2009 §10.6).
TEST(StarState, CloseToExactForSmallJumpsAndMirrorSymmetric) {
  const double g = 1.4;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int it = 0; it < 200; ++it) {
    const double eps = 1e-3;
    const auto L = state(1 + eps * u(rng), eps * u(rng), 1 + eps * u(rng));
    const auto R = state(1 + eps * u(rng), eps * u(rng), 1 + eps * u(rng));
    const StarState h = star_state(L, R, g), e = exact_star_state(L, R, g);
    ASSERT_TRUE(h.ok);
    EXPECT_NEAR(h.p, e.p, 1e-5);
    EXPECT_NEAR(h.u, e.u, 1e-5);
  }
  const riemann::FaceStateT<0> big[][2] = {
      {state(1, 0, 1), state(0.125, 0, 0.1)},     // Sod (Toro test 1)
      {state(1, 0, 1), state(0.25, 0, 0.1795)},   // the thesis' Sod
      {state(1, 0.75, 1), state(0.125, 0, 0.1)},  // Toro's modified Sod
  };
  for (const auto& c : big) {
    const StarState h = star_state(c[0], c[1], g), e = exact_star_state(c[0], c[1], g);
    ASSERT_TRUE(h.ok);
    EXPECT_NEAR(h.p / e.p, 1.0, 0.1);
    EXPECT_GT(h.u, 0.5 * e.u);
    EXPECT_LT(h.u, 1.1 * e.u);
    // mirror: swap sides and reverse velocities
    const StarState m = star_state(riemann::mirror(c[1]), riemann::mirror(c[0]), g);
    EXPECT_EQ(m.p, h.p);
    EXPECT_EQ(m.u, -h.u);
  }
  // strong rarefaction towards vacuum: HLLC's star state is not physical, the exact one is
  const auto L = state(1, -3, 0.4), R = state(1, 3, 0.4);
  EXPECT_FALSE(star_state(L, R, g).ok);
  EXPECT_GE(exact_star_state(L, R, g).p, 0.0);
}

}  // namespace
}  // namespace hb::mfm
