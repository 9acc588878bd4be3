// Sedov-Taylor solution (reference/sedov.hpp) against published constants (Sedov 1959; Taylor 1950;
// Kamm & Timmes 2007), PROBLEMS.md's shock radii, the strong-shock Rankine-Hugoniot conditions, the
// total energy, the central asymptotics, and an independent integration of the full similarity ODEs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "reference/sedov.hpp"

using hb::ref::Sedov;

namespace {
constexpr double kG53 = 5.0 / 3.0;
}

// xi0 = 1.15167 for the spherical blast with gamma = 5/3 (PROBLEMS.md; Kamm & Timmes alpha = 0.4936).
TEST(Sedov, Xi0SphericalGamma53) {
  const Sedov s(3, kG53, 1, 1);
  EXPECT_LE(std::abs(s.xi0() - 1.15167), 0.5e-5) << s.xi0();
  EXPECT_LE(std::abs(s.alpha() - 0.4936), 0.5e-4) << s.alpha();
}

// Taylor's (1950) and Sedov's constants for air, gamma = 1.4: xi0 = 1.033 (spherical),
// alpha = 0.851 (spherical), 0.984 (cylindrical), 0.539 (planar, energy on one side).
TEST(Sedov, ClassicalConstantsGamma14) {
  EXPECT_LE(std::abs(Sedov(3, 1.4, 1, 1).xi0() - 1.033), 0.5e-3);
  EXPECT_LE(std::abs(Sedov(3, 1.4, 1, 1).alpha() - 0.851), 0.5e-3);
  EXPECT_LE(std::abs(Sedov(2, 1.4, 1, 1).alpha() - 0.984), 0.5e-3);
  EXPECT_LE(std::abs(Sedov(1, 1.4, 1, 1).alpha() - 0.539), 0.5e-3);
}

// PROBLEMS.md: `sedov` r_s(0.05) = 0.347, `sedov_2d` r_s(0.05) = 0.258 (SWIFT's 2D example),
// `sedov_thesis` r_s(0.0627) ~ 0.38.
TEST(Sedov, ProblemsShockRadii) {
  EXPECT_LE(std::abs(Sedov(3, kG53, 1, 1).shock_radius(0.05) - 0.347), 0.5e-3);
  EXPECT_LE(std::abs(Sedov(2, kG53, 1, 1).shock_radius(0.05) - 0.258), 0.5e-3);
  EXPECT_LE(std::abs(Sedov(3, kG53, 1, 1).shock_radius(0.0627) - 0.38), 0.5e-2);
}

// Scaling r_s = xi0 (E t^2/rho0)^(1/(j+2)).
TEST(Sedov, ShockRadiusScaling) {
  for (int j = 1; j <= 3; ++j) {
    const Sedov a(j, 1.4, 1, 1), b(j, 1.4, 3.0, 0.5);
    EXPECT_NEAR(b.shock_radius(0.2) / a.shock_radius(0.2), std::pow(3.0 / 0.5, 1.0 / (j + 2)), 1e-12);
    EXPECT_NEAR(a.shock_radius(0.8) / a.shock_radius(0.2), std::pow(4.0, 2.0 / (j + 2)), 1e-12);
  }
}

// Strong-shock jump: rho2 = rho0 (g+1)/(g-1), u2 = 2/(g+1) Us, P2 = 2/(g+1) rho0 Us^2, with Us measured
// here as the numerical time derivative of r_s(t); ambient state just outside.
TEST(Sedov, RankineHugoniotAtShock) {
  for (int j = 1; j <= 3; ++j) {
    for (double g : {1.4, kG53, 1.2, 3.0}) {
      const double rho0 = 1.7, E = 0.6, t = 0.3;
      const Sedov s(j, g, E, rho0);
      const double h = 1e-5 * t;
      const double us = (s.shock_radius(t + h) - s.shock_radius(t - h)) / (2 * h);
      const double rs = s.shock_radius(t);
      const auto in = s.at(rs * (1 - 1e-12), t), out = s.at(rs * (1 + 1e-12), t);
      EXPECT_NEAR(in.rho / (rho0 * (g + 1) / (g - 1)), 1, 1e-9) << j << " " << g;
      EXPECT_NEAR(in.u / (2 / (g + 1) * us), 1, 1e-8) << j << " " << g;
      EXPECT_NEAR(in.P / (2 / (g + 1) * rho0 * us * us), 1, 1e-8) << j << " " << g;
      EXPECT_EQ(out.rho, rho0);
      EXPECT_EQ(out.u, 0);
      EXPECT_EQ(out.P, 0);
    }
  }
}

// Total energy E for geometries 1, 2, 3 and gamma 1.4, 5/3, at two times: by the class's own
// quadrature and by an independent composite Simpson rule here.
TEST(Sedov, EnergyIntegralEqualsE) {
  for (int j = 1; j <= 3; ++j) {
    for (double g : {1.4, kG53}) {
      const double E = 2.5, rho0 = 0.7;
      const Sedov s(j, g, E, rho0);
      for (double t : {0.05, 1.3}) {
        EXPECT_NEAR(s.energy_integral(t) / E, 1, 1e-6) << "j=" << j << " g=" << g << " t=" << t;
        const double rs = s.shock_radius(t);
        const int n = 20000;
        const double h = rs / n;
        const double sigma = j == 1 ? 1 : (j == 2 ? 2 * std::numbers::pi : 4 * std::numbers::pi);
        double sum = 0;
        for (int i = 0; i <= n; ++i) {
          const double r = i == n ? rs * (1 - 1e-15) : i * h;
          const auto w = s.at(r, t);
          const double f = (0.5 * w.rho * w.u * w.u + w.P / (g - 1)) * sigma * std::pow(r, j - 1);
          sum += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
        }
        EXPECT_NEAR(sum * h / 3 / E, 1, 1e-6) << "Simpson j=" << j << " g=" << g << " t=" << t;
      }
    }
  }
}

// Full similarity ODEs in lambda = r/r_s for (G, F, P~) (continuity, momentum, entropy; no energy
// integral), RK4 from the shock inward, against the class's profile.
TEST(Sedov, ProfileMatchesIndependentOdeIntegration) {
  for (int j = 1; j <= 3; ++j) {
    for (double g : {1.4, kG53}) {
      const Sedov s(j, g, 1, 1);
      auto rhs = [&](double lam, const std::array<double, 3>& y) {
        const double G = y[0], F = y[1], P = y[2], w = F - lam;
        const double fp = (j * F * G * w / 2 - P * (j - g * (j - 1) * F / lam)) / (G * w * w - g * P);
        return std::array<double, 3>{-G * (fp + (j - 1) * F / lam) / w, fp,
                                     P / w * (j - g * fp - g * (j - 1) * F / lam)};
      };
      std::array<double, 3> y{(g + 1) / (g - 1), 2 / (g + 1), 2 / (g + 1)};
      const int n = 70000;
      const double lam_end = 0.3, h = -(1 - lam_end) / n;
      for (int i = 0; i < n; ++i) {
        const double lam = 1 + i * h;
        const auto k1 = rhs(lam, y);
        std::array<double, 3> t;
        for (int q = 0; q < 3; ++q) t[q] = y[q] + 0.5 * h * k1[q];
        const auto k2 = rhs(lam + 0.5 * h, t);
        for (int q = 0; q < 3; ++q) t[q] = y[q] + 0.5 * h * k2[q];
        const auto k3 = rhs(lam + 0.5 * h, t);
        for (int q = 0; q < 3; ++q) t[q] = y[q] + h * k3[q];
        const auto k4 = rhs(lam + h, t);
        for (int q = 0; q < 3; ++q) y[q] += h / 6 * (k1[q] + 2 * k2[q] + 2 * k3[q] + k4[q]);
        const int next = i + 1;
        if (next % 10000 == 0) {
          const double l = 1 + next * h;
          const auto p = s.similarity(l);
          EXPECT_NEAR(p.rho / y[0], 1, 1e-7) << "j=" << j << " g=" << g << " lambda=" << l;
          EXPECT_NEAR(p.u / y[1], 1, 1e-7) << "j=" << j << " g=" << g << " lambda=" << l;
          EXPECT_NEAR(p.P / y[2], 1, 1e-7) << "j=" << j << " g=" << g << " lambda=" << l;
        }
      }
    }
  }
}

// Centre: v -> delta r / (gamma t) (V -> 1/gamma), rho ~ r^(j/(gamma-1)), P -> a positive constant;
// finite everywhere including r = 0 and below the tabulated range.
TEST(Sedov, CentralAsymptotics) {
  for (int j = 1; j <= 3; ++j) {
    for (double g : {1.4, kG53}) {
      const double t = 0.5;
      const Sedov s(j, g, 1, 1);
      const double rs = s.shock_radius(t), delta = 2.0 / (j + 2);
      for (double lam : {1e-3, 1e-6, 1e-9}) {
        const auto a = s.at(lam * rs, t), b = s.at(2 * lam * rs, t);
        EXPECT_NEAR(a.u / (delta * lam * rs / (g * t)), 1, 1e-6) << j << " " << g << " " << lam;
        EXPECT_NEAR(std::log(b.rho / a.rho) / std::log(2.0), j / (g - 1), 1e-4) << j << " " << g;
        EXPECT_NEAR(b.P / a.P, 1, 1e-6);
      }
      const auto c = s.at(0, t);
      EXPECT_EQ(c.rho, 0);
      EXPECT_EQ(c.u, 0);
      EXPECT_GT(c.P, 0);
      EXPECT_TRUE(std::isfinite(c.P));
      for (int i = 0; i <= 2000; ++i) {
        const auto w = s.at(1.1 * rs * i / 2000, t);
        ASSERT_TRUE(std::isfinite(w.rho) && std::isfinite(w.u) && std::isfinite(w.P));
        ASSERT_GE(w.rho, 0);
        ASSERT_GE(w.P, 0);
      }
    }
  }
}

// Planar blast: x < 0 mirrors x > 0 with the velocity reversed; cylindrical/spherical use |r|.
TEST(Sedov, PlanarMirrorAndTimeZero) {
  const Sedov s(1, 1.4, 1, 1);
  const auto a = s.at(0.1, 0.2), b = s.at(-0.1, 0.2);
  EXPECT_EQ(a.rho, b.rho);
  EXPECT_EQ(a.P, b.P);
  EXPECT_EQ(a.u, -b.u);
  EXPECT_GT(a.u, 0);
  const auto z = s.at(0.1, 0);
  EXPECT_EQ(z.rho, 1);
  EXPECT_EQ(z.P, 0);
}

TEST(Sedov, RejectsBadInput) {
  EXPECT_THROW(Sedov(0, 1.4, 1, 1), std::invalid_argument);
  EXPECT_THROW(Sedov(4, 1.4, 1, 1), std::invalid_argument);
  EXPECT_THROW(Sedov(3, 1.0, 1, 1), std::invalid_argument);
  EXPECT_THROW(Sedov(3, 1.4, 0, 1), std::invalid_argument);
  EXPECT_THROW(Sedov(3, 1.4, 1, -1), std::invalid_argument);
}
