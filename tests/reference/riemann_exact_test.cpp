// Exact Riemann solver (reference/riemann_exact.hpp) against Toro, Riemann Solvers and Numerical
// Methods for Fluid Dynamics, 3rd ed., Tables 4.1 (tests) and 4.2 (star states), against the
// Rankine-Hugoniot and Riemann-invariant relations written out independently here, and through the
// vacuum cases of Toro §4.6.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "reference/riemann_exact.hpp"

using hb::ref::RiemannExact;
using hb::ref::RiemannState;

namespace {

// |value - printed| <= half a unit in the last printed decimal.
void expect_printed(double value, double printed, int decimals, const char* what) {
  const double half_ulp = 0.5 * std::pow(10.0, -decimals) * (1 + 1e-9);
  EXPECT_LE(std::abs(value - printed), half_ulp) << what << ": computed " << value << ", Toro prints " << printed;
}

struct ToroRow {
  RiemannState l, r;
  double p, u, rl, rr;   // Table 4.2
  int dp, du, drl, drr;  // decimals printed
};

}  // namespace

TEST(RiemannExact, ToroTable42Tests1to4) {
  const ToroRow rows[] = {
      {{1, 0, 1}, {0.125, 0, 0.1}, 0.30313, 0.92745, 0.42632, 0.26557, 5, 5, 5, 5},
      {{1, -2, 0.4}, {1, 2, 0.4}, 0.00189, 0.00000, 0.02185, 0.02185, 5, 5, 5, 5},
      {{1, 0, 1000}, {1, 0, 0.01}, 460.894, 19.5975, 0.57506, 5.99924, 3, 4, 5, 5},
      {{1, 0, 0.01}, {1, 0, 100}, 46.0950, -6.19633, 5.99242, 0.57511, 4, 5, 5, 5},
  };
  for (const auto& t : rows) {
    const RiemannExact rs(1.4, t.l, t.r);
    expect_printed(rs.p_star(), t.p, t.dp, "p*");
    expect_printed(rs.u_star(), t.u, t.du, "u*");
    expect_printed(rs.rho_star_left(), t.rl, t.drl, "rho*L");
    expect_printed(rs.rho_star_right(), t.rr, t.drr, "rho*R");
  }
}

// Test 5 is the collision of the shocks of tests 3 and 4: its left state is test 3's right star
// state, its right state test 4's left star state. Table 4.2's p* = 1691.64, u* = 8.68975 are what
// the unrounded star states give; Table 4.1's rounded inputs give 1691.647, 8.689774 (4e-6 and
// 3e-6 relative away, a difference of rounding, not of the solver).
TEST(RiemannExact, ToroTable42Test5) {
  const RiemannExact t3(1.4, {1, 0, 1000}, {1, 0, 0.01}), t4(1.4, {1, 0, 0.01}, {1, 0, 100});
  const RiemannExact rs(1.4, {t3.rho_star_right(), t3.u_star(), t3.p_star()},
                        {t4.rho_star_left(), t4.u_star(), t4.p_star()});
  expect_printed(rs.p_star(), 1691.64, 2, "p*");
  expect_printed(rs.u_star(), 8.68975, 5, "u*");
  expect_printed(rs.rho_star_left(), 14.2823, 4, "rho*L");
  expect_printed(rs.rho_star_right(), 31.0426, 4, "rho*R");

  const RiemannExact rounded(1.4, {5.99924, 19.5975, 460.894}, {5.99242, -6.19633, 46.0950});
  EXPECT_NEAR(rounded.p_star() / 1691.64, 1, 1e-5);
  EXPECT_NEAR(rounded.u_star() / 8.68975, 1, 1e-5);
  EXPECT_NEAR(rounded.rho_star_left() / 14.2823, 1, 1e-5);
  EXPECT_NEAR(rounded.rho_star_right() / 31.0426, 1, 1e-5);
}

// PROBLEMS.md `leblanc`: exact u* = 0.621839, p* = 5.15578e-4.
TEST(RiemannExact, LeBlanc) {
  const RiemannExact rs(5.0 / 3.0, {1, 0, 2.0 / 3.0 * 0.1}, {1e-3, 0, 2.0 / 3.0 * 1e-10});
  expect_printed(rs.u_star(), 0.621839, 6, "u*");
  expect_printed(rs.p_star() * 1e4, 5.15578, 5, "p* x 1e4");
}

// PROBLEMS.md `sod` (H15 states, t = 5): rarefaction head at -c_L t = -sqrt(1.4) 5 = -5.916; the
// thesis figure, read by eye, shows the contact "near 3" and the shock "near 7.5" (exact: 3.366 and
// 7.424), so those two are only checked to the precision of such a reading.
TEST(RiemannExact, ThesisSodWavePositions) {
  const RiemannExact rs(1.4, {1, 0, 1}, {0.25, 0, 0.1795});
  const auto w = rs.waves();
  EXPECT_NEAR(w.left_head * 5, -std::sqrt(1.4) * 5, 1e-12);
  EXPECT_NEAR(w.contact * 5, 3.0, 0.4);
  EXPECT_NEAR(w.right_head * 5, 7.5, 0.3);
  EXPECT_FALSE(w.left_shock);
  EXPECT_TRUE(w.right_shock);
  EXPECT_FALSE(w.vacuum);
}

// Two cold streams colliding: each side is Noh's 1D problem reflected off the contact, so
// rho* = rho0 (g+1)/(g-1) = 4, P* = rho0 u0^2 (g+1)/2 = 4/3, shock speeds -+(g-1)/2 u0 = -+1/3.
TEST(RiemannExact, ColdCollisionIsNoh) {
  const double g = 5.0 / 3.0;
  const RiemannExact rs(g, {1, 1, 0}, {1, -1, 0});
  EXPECT_NEAR(rs.p_star(), 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(rs.u_star(), 0.0, 1e-12);
  EXPECT_NEAR(rs.rho_star_left(), 4.0, 1e-12);
  EXPECT_NEAR(rs.rho_star_right(), 4.0, 1e-12);
  EXPECT_NEAR(rs.waves().left_head, -1.0 / 3.0, 1e-12);
  EXPECT_NEAR(rs.waves().right_head, 1.0 / 3.0, 1e-12);
}

// Random states: the star state lies on both wave curves (written out here from Toro eqs. 4.6-4.7);
// across each shock the mass, momentum and energy fluxes in the shock frame match; through each
// rarefaction the Riemann invariant u +- 2c/(g-1) and the entropy P/rho^g are constant.
TEST(RiemannExact, WaveRelationsOnRandomStates) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> lr(-3, 3), uu(-3, 3);
  for (int n = 0; n < 2000; ++n) {
    const double g = n % 2 ? 1.4 : 5.0 / 3.0;
    const RiemannState L{std::pow(10, lr(rng)), uu(rng), std::pow(10, lr(rng))};
    const RiemannState R{std::pow(10, lr(rng)), uu(rng), std::pow(10, lr(rng))};
    const RiemannExact rs(g, L, R);
    if (rs.waves().vacuum) {
      const double cl = std::sqrt(g * L.P / L.rho), cr = std::sqrt(g * R.P / R.rho);
      EXPECT_GE(R.u - L.u, 2 * (cl + cr) / (g - 1) * (1 - 1e-12));
      continue;
    }
    const double ps = rs.p_star(), us = rs.u_star();
    ASSERT_GT(ps, 0);
    EXPECT_LE(rs.iterations(), 10);            // the initial guess is good: Newton converges in a few steps
    auto curve = [&](const RiemannState& K) {  // f_K(p*)
      const double c = std::sqrt(g * K.P / K.rho);
      if (ps > K.P) return (ps - K.P) * std::sqrt(2 / ((g + 1) * K.rho) / (ps + (g - 1) / (g + 1) * K.P));
      return 2 * c / (g - 1) * (std::pow(ps / K.P, (g - 1) / (2 * g)) - 1);
    };
    const double scale = std::abs(L.u) + std::abs(R.u) + std::sqrt(g * L.P / L.rho) + std::sqrt(g * R.P / R.rho);
    EXPECT_NEAR(L.u - curve(L), us, 1e-9 * scale);
    EXPECT_NEAR(R.u + curve(R), us, 1e-9 * scale);

    const auto w = rs.waves();
    for (int side = 0; side < 2; ++side) {
      const RiemannState K = side ? R : L;
      const double rho_s = side ? rs.rho_star_right() : rs.rho_star_left();
      const bool shock = side ? w.right_shock : w.left_shock;
      if (shock) {
        // Lab-frame Rankine-Hugoniot: F(star) - F(K) = S (U(star) - U(K)) for mass, momentum, energy.
        const double S = side ? w.right_head : w.left_head;
        const double e0 = K.P / (g - 1) + 0.5 * K.rho * K.u * K.u;
        const double e1 = ps / (g - 1) + 0.5 * rho_s * us * us;
        const double mass[2] = {rho_s * us - K.rho * K.u, S * (rho_s - K.rho)};
        const double mom[2] = {rho_s * us * us + ps - K.rho * K.u * K.u - K.P, S * (rho_s * us - K.rho * K.u)};
        const double en[2] = {(e1 + ps) * us - (e0 + K.P) * K.u, S * (e1 - e0)};
        const double vs = std::abs(S) + std::abs(us) + std::abs(K.u);
        EXPECT_NEAR(mass[0], mass[1], 1e-10 * vs * (rho_s + K.rho));
        EXPECT_NEAR(mom[0], mom[1], 1e-10 * (vs * vs * (rho_s + K.rho) + ps + K.P));
        EXPECT_NEAR(en[0], en[1], 1e-10 * vs * (e0 + e1 + ps + K.P));
      } else {
        const double sign = side ? -1 : 1;  // left fan carries u + 2c/(g-1), right u - 2c/(g-1)
        const double inv = K.u + sign * 2 * std::sqrt(g * K.P / K.rho) / (g - 1);
        const double ent = K.P / std::pow(K.rho, g);
        for (double a : {0.0, 0.25, 0.5, 0.75, 1.0}) {
          const double head = side ? w.right_head : w.left_head, tail = side ? w.right_tail : w.left_tail;
          const auto s = rs.sample(head + a * (tail - head));
          ASSERT_GT(s.rho, 0);
          EXPECT_NEAR(s.u + sign * 2 * std::sqrt(g * s.P / s.rho) / (g - 1), inv, 1e-9 * scale);
          EXPECT_NEAR(s.P / std::pow(s.rho, g) / ent, 1, 1e-9);
        }
      }
    }
  }
}

// Extreme inputs (20 decades of rho and P, cold sides P = 0, gamma down to 1.0001, where p* can be
// e^-400 p_K): the solver converges well before its iteration cap and every sample is finite with
// rho, P >= 0.
TEST(RiemannExact, ExtremeStatesStayFinite) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> lr(-10, 10), uu(-10, 10);
  for (int n = 0; n < 20000; ++n) {
    const double g = 1.0001 + 3 * (n % 7) / 7.0;
    const RiemannState L{std::pow(10, lr(rng)), uu(rng), n % 11 == 0 ? 0 : std::pow(10, lr(rng))};
    const RiemannState R{std::pow(10, lr(rng)), uu(rng), n % 13 == 0 ? 0 : std::pow(10, lr(rng))};
    const RiemannExact rs(g, L, R);
    ASSERT_LT(rs.iterations(), 100) << n;
    ASSERT_TRUE(std::isfinite(rs.p_star()) && std::isfinite(rs.u_star())) << n;
    ASSERT_GE(rs.p_star(), 0);
    for (double xi = -20; xi <= 20; xi += 0.5) {
      const auto w = rs.sample(xi);
      ASSERT_TRUE(std::isfinite(w.rho) && std::isfinite(w.u) && std::isfinite(w.P)) << n << " " << xi;
      ASSERT_GE(w.rho, 0);
      ASSERT_GE(w.P, 0);
    }
  }
}

// Mirror symmetry: (L, R) -> (mirror R, mirror L) reflects the fan, xi -> -xi, u -> -u.
TEST(RiemannExact, MirrorSymmetry) {
  const RiemannState L{1, 0.3, 1}, R{0.125, -0.2, 0.1};
  const RiemannExact a(1.4, L, R), b(1.4, {R.rho, -R.u, R.P}, {L.rho, -L.u, L.P});
  for (double xi = -2; xi <= 2; xi += 0.0137) {
    const auto s = a.sample(xi), m = b.sample(-xi);
    if (std::abs(xi - a.u_star()) < 1e-9) continue;
    EXPECT_NEAR(s.rho, m.rho, 1e-12);
    EXPECT_NEAR(s.u, -m.u, 1e-12);
    EXPECT_NEAR(s.P, m.P, 1e-12);
  }
}

TEST(RiemannExact, SamplingLimitsAndContinuity) {
  const RiemannExact rs(1.4, {1, 0, 1}, {0.125, 0, 0.1});
  const auto l = rs.sample(-INFINITY), r = rs.sample(INFINITY);
  EXPECT_EQ(l.rho, 1);
  EXPECT_EQ(l.P, 1);
  EXPECT_EQ(r.rho, 0.125);
  EXPECT_EQ(r.P, 0.1);
  // The fan joins the left state at its head and the star state at its tail.
  const auto w = rs.waves();
  const auto h = rs.sample(w.left_head + 1e-12), t = rs.sample(w.left_tail - 1e-12);
  EXPECT_NEAR(h.rho, 1, 1e-9);
  EXPECT_NEAR(t.rho, rs.rho_star_left(), 1e-9);
  EXPECT_NEAR(t.u, rs.u_star(), 1e-9);
  EXPECT_NEAR(t.P, rs.p_star(), 1e-9);
  // Pressure and velocity are continuous across the contact, density jumps.
  const auto cl = rs.sample(rs.u_star() - 1e-12), cr = rs.sample(rs.u_star() + 1e-12);
  EXPECT_DOUBLE_EQ(cl.P, cr.P);
  EXPECT_DOUBLE_EQ(cl.u, cr.u);
  EXPECT_NEAR(cl.rho, 0.42632, 1e-5);
  EXPECT_NEAR(cr.rho, 0.26557, 1e-5);
}

// Toro §4.6.3, generated vacuum: rho 1, u -+4, P 0.4, gamma 1.4 violates 2(cL+cR)/(g-1) > du.
TEST(RiemannExact, GeneratedVacuum) {
  const double g = 1.4, c = std::sqrt(1.4 * 0.4);
  const RiemannExact rs(g, {1, -4, 0.4}, {1, 4, 0.4});
  const auto w = rs.waves();
  ASSERT_TRUE(w.vacuum);
  EXPECT_NEAR(w.left_head, -4 - c, 1e-12);
  EXPECT_NEAR(w.left_tail, -4 + 2 * c / (g - 1), 1e-12);
  EXPECT_NEAR(w.right_tail, 4 - 2 * c / (g - 1), 1e-12);
  EXPECT_NEAR(w.right_head, 4 + c, 1e-12);
  EXPECT_EQ(rs.p_star(), 0);
  for (double xi = -10; xi <= 10; xi += 0.001) {
    const auto s = rs.sample(xi);
    ASSERT_TRUE(std::isfinite(s.rho) && std::isfinite(s.u) && std::isfinite(s.P)) << xi;
    ASSERT_GE(s.rho, 0);
    ASSERT_GE(s.P, 0);
    if (xi < w.left_tail - 1e-9 || xi > w.right_tail + 1e-9) {
      EXPECT_GT(s.rho, 0) << xi;
      EXPECT_GT(s.P, 0) << xi;
    } else {
      EXPECT_EQ(s.rho, 0) << xi;
    }
  }
  // The fan decays continuously to vacuum at the front.
  EXPECT_LT(rs.sample(w.left_tail - 1e-6).rho, 1e-10);
}

// Toro §4.6.1-2: a vacuum initial state on either side.
TEST(RiemannExact, VacuumInitialStates) {
  const double g = 5.0 / 3.0;
  const RiemannExact right_vac(g, {1, 0.5, 1}, {0, 0, 0});
  const double c = std::sqrt(g);
  EXPECT_TRUE(right_vac.waves().vacuum);
  EXPECT_NEAR(right_vac.waves().left_tail, 0.5 + 2 * c / (g - 1), 1e-12);
  const RiemannExact left_vac(g, {0, 0, 0}, {1, -0.5, 1});
  EXPECT_NEAR(left_vac.waves().right_tail, -0.5 - 2 * c / (g - 1), 1e-12);
  for (double xi = -8; xi <= 8; xi += 0.01) {
    for (const auto* rs : {&right_vac, &left_vac}) {
      const auto s = rs->sample(xi);
      ASSERT_TRUE(std::isfinite(s.rho) && std::isfinite(s.u) && std::isfinite(s.P));
      ASSERT_GE(s.rho, 0);
    }
    // Mirror images of each other.
    EXPECT_NEAR(right_vac.sample(xi).rho, left_vac.sample(-xi).rho, 1e-12);
  }
  const RiemannExact both(g, {0, 0, 0}, {0, 0, 0});
  EXPECT_EQ(both.sample(0).rho, 0);
}

// Toro test 2 (Einfeldt 123, PROBLEMS.md `einfeldt_123`): near vacuum but not vacuum.
TEST(RiemannExact, Einfeldt123NearVacuum) {
  const RiemannExact rs(1.4, {1, -2, 0.4}, {1, 2, 0.4});
  EXPECT_FALSE(rs.waves().vacuum);
  EXPECT_GT(rs.p_star(), 0);
  EXPECT_LT(rs.p_star(), 0.002);
  EXPECT_EQ(rs.u_star(), 0);
  for (double xi = -5; xi <= 5; xi += 0.01) EXPECT_GT(rs.sample(xi).rho, 0.02);
}

TEST(RiemannExact, RejectsBadInput) {
  EXPECT_THROW(RiemannExact(1.0, {1, 0, 1}, {1, 0, 1}), std::invalid_argument);
  EXPECT_THROW(RiemannExact(1.4, {-1, 0, 1}, {1, 0, 1}), std::invalid_argument);
  EXPECT_THROW(RiemannExact(1.4, {1, 0, -1}, {1, 0, 1}), std::invalid_argument);
  EXPECT_THROW(RiemannExact(1.4, {1, NAN, 1}, {1, 0, 1}), std::invalid_argument);
}
