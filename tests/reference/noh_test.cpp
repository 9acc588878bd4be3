// Noh (1987) implosion (reference/noh.hpp): post-shock density ((g+1)/(g-1))^d = 4, 16, 64 for
// gamma = 5/3 (PROBLEMS.md `noh_2d`, `noh_3d`), r_s = t/3, pre-shock (1 + t/r)^(d-1), and the
// Rankine-Hugoniot conditions across the located shock.
#include <gtest/gtest.h>

#include <cmath>

#include "reference/noh.hpp"

using hb::ref::noh;

TEST(Noh, PostShockDensityGamma53) {
  const double g = 5.0 / 3.0, t = 2;
  const double expected[4] = {0, 4, 16, 64};
  for (int d = 1; d <= 3; ++d) {
    for (double r : {0.0, 0.1, 0.3, 0.6, 0.666}) {
      const auto w = noh(d, g, r, t);
      EXPECT_DOUBLE_EQ(w.rho, expected[d]) << d << " " << r;
      EXPECT_EQ(w.u, 0);
      EXPECT_DOUBLE_EQ(w.P, expected[d] / 3);  // (g-1)/2 rho: specific internal energy 1/2
    }
  }
  EXPECT_DOUBLE_EQ(noh(2, 1.4, 0.1, 1).rho, 36);  // ((2.4)/(0.4))^2
}

TEST(Noh, ShockPositionAndPreShockState) {
  const double g = 5.0 / 3.0;
  for (int d = 1; d <= 3; ++d) {
    for (double t : {0.3, 1.0, 2.0}) {
      // Locate the jump by bisection: r_s = t/3.
      double lo = 0, hi = 3 * t;
      for (int i = 0; i < 100; ++i) {
        const double mid = 0.5 * (lo + hi);
        (noh(d, g, mid, t).u == 0 ? lo : hi) = mid;
      }
      EXPECT_NEAR(lo, t / 3, 1e-12) << d << " " << t;
      for (double r : {t / 3 + 1e-9, 0.5 * t, t, 2.3}) {
        const auto w = noh(d, g, r, t);
        EXPECT_NEAR(w.rho, std::pow(1 + t / r, d - 1), 1e-12 * w.rho);
        EXPECT_EQ(w.u, -1);
        EXPECT_EQ(w.P, 0);
      }
      // Rankine-Hugoniot across the shock moving at D = dr_s/dt = 1/3 (lab frame, cold upstream).
      const double D = 1.0 / 3.0, rs = t / 3;
      const auto a = noh(d, g, rs * (1 + 1e-13), t), b = noh(d, g, rs * (1 - 1e-13), t);
      const double Ea = a.P / (g - 1) + 0.5 * a.rho * a.u * a.u, Eb = b.P / (g - 1) + 0.5 * b.rho * b.u * b.u;
      EXPECT_NEAR(b.rho * b.u - a.rho * a.u, D * (b.rho - a.rho), 1e-9 * b.rho);
      EXPECT_NEAR(b.rho * b.u * b.u + b.P - a.rho * a.u * a.u - a.P, D * (b.rho * b.u - a.rho * a.u), 1e-9 * b.rho);
      EXPECT_NEAR((Eb + b.P) * b.u - (Ea + a.P) * a.u, D * (Eb - Ea), 1e-9 * b.rho);
    }
  }
}

TEST(Noh, InitialStateAndMirror) {
  const auto w = noh(3, 5.0 / 3.0, 0.5, 0);
  EXPECT_EQ(w.rho, 1);
  EXPECT_EQ(w.u, -1);
  EXPECT_EQ(w.P, 0);
  EXPECT_EQ(noh(1, 5.0 / 3.0, -0.5, 0.3).u, 1);  // planar: inflow toward x = 0 from both sides
  EXPECT_EQ(noh(2, 5.0 / 3.0, -0.5, 0.3).u, -1);
  EXPECT_THROW(noh(0, 1.4, 0.1, 1), std::invalid_argument);
  EXPECT_THROW(noh(3, 1.0, 0.1, 1), std::invalid_argument);
}
