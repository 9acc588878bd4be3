// Smooth references: Gresho vortex (PROBLEMS.md), linear sound wave, Yee isentropic vortex.
// Each is checked against the equations it must satisfy (radial balance, linearised Euler
// equations, dispersion relation), by finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "reference/gresho.hpp"
#include "reference/sound_wave.hpp"
#include "reference/yee_vortex.hpp"

using namespace hb::ref;

// dP/dr = rho v_phi^2 / r (rho = 1) on both branches and beyond, by central differences.
TEST(Gresho, RadialBalance) {
  const double h = 1e-6;
  int checked = 0;
  for (double r = 0.005; r < 0.8; r += 0.0037) {
    if (std::abs(r - 0.2) < 2 * h || std::abs(r - 0.4) < 2 * h) continue;
    const double dpdr = (gresho_pressure(r + h) - gresho_pressure(r - h)) / (2 * h);
    const double v = gresho_vphi(r);
    EXPECT_NEAR(dpdr, v * v / r, 1e-7 * (1 + v * v / r)) << r;
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

TEST(Gresho, ValuesAndContinuity) {
  EXPECT_DOUBLE_EQ(gresho_vphi(0.1), 0.5);
  EXPECT_DOUBLE_EQ(gresho_vphi(0.3), 0.5);
  EXPECT_DOUBLE_EQ(gresho_vphi(0.5), 0.0);
  EXPECT_DOUBLE_EQ(gresho_pressure(0), 5);
  EXPECT_DOUBLE_EQ(gresho_pressure(0.7), 3 + 4 * std::log(2.0));
  for (double rc : {0.2, 0.4}) {
    const double e = 1e-12;
    EXPECT_NEAR(gresho_vphi(rc - e), gresho_vphi(rc + e), 1e-10) << rc;
    EXPECT_NEAR(gresho_pressure(rc - e), gresho_pressure(rc + e), 1e-10) << rc;
  }
  EXPECT_NEAR(gresho_vphi(0.2), 1.0, 1e-15);
  EXPECT_NEAR(gresho_pressure(0.2), 5.5, 1e-14);
}

// The wave moves at c = sqrt(gamma P0/rho0) to the right, returns after one period, and satisfies
// d rho/dt + rho0 dv/ds = 0, rho0 dv/dt + dP/ds = 0, P - P0 = c^2 (rho - rho0).
TEST(SoundWave, LinearisedEquationsAndDispersion) {
  const double g = 5.0 / 3.0;
  for (const SoundWave w : {SoundWave{1, 1 / g, g, 1e-6, 1}, SoundWave{2.5, 0.3, 1.4, 1e-3, 0.7}}) {
    const double c = std::sqrt(w.gamma * w.P0 / w.rho0);
    EXPECT_DOUBLE_EQ(w.sound_speed(), c);
    const double T = w.wavelength / c;
    const double h = 1e-3 * w.wavelength;
    for (double s = 0; s < 2 * w.wavelength; s += 0.0371 * w.wavelength) {
      for (double t : {0.0, 0.3 * T, 2.7 * T}) {
        const auto a = w.at(s, t), b = w.at(s - c * t, 0), p = w.at(s, t + T);
        const double scale = w.amplitude * w.rho0;
        EXPECT_NEAR(a.rho, b.rho, 1e-9 * scale);
        EXPECT_NEAR(a.u, b.u, 1e-9 * scale * c);
        EXPECT_NEAR(a.rho, p.rho, 1e-9 * scale);
        EXPECT_NEAR(a.P - w.P0, c * c * (a.rho - w.rho0), 1e-12 * w.P0);
        const double ht = h / c;
        const double drho_dt = (w.at(s, t + ht).rho - w.at(s, t - ht).rho) / (2 * ht);
        const double dv_ds = (w.at(s + h, t).u - w.at(s - h, t).u) / (2 * h);
        const double dv_dt = (w.at(s, t + ht).u - w.at(s, t - ht).u) / (2 * ht);
        const double dP_ds = (w.at(s + h, t).P - w.at(s - h, t).P) / (2 * h);
        const double k = 2 * std::numbers::pi / w.wavelength;
        const double tol = 1e-4 * w.amplitude * w.rho0 * c * k;  // O((k h)^2) differencing
        EXPECT_NEAR(drho_dt + w.rho0 * dv_ds, 0, tol);
        EXPECT_NEAR(w.rho0 * dv_dt + dP_ds, 0, tol * c);
      }
    }
    // rho = rho0 (1 + A sin(k s)) at t = 0: peak A at a quarter wavelength.
    EXPECT_NEAR(w.at(0.25 * w.wavelength, 0).rho, w.rho0 * (1 + w.amplitude), 1e-14 * w.rho0);
  }
}

// Yee et al. 2000, beta = 5, gamma = 1.4: isentropic (P = rho^gamma), purely rotational velocity of
// magnitude beta/(2 pi) r exp((1 - r^2)/2), in radial balance dP/dr = rho v^2 / r; uniform far away.
TEST(YeeVortex, RadialBalanceAndIsentropy) {
  const double beta = 5, g = 1.4;
  const double h = 1e-6;
  for (double r = 0.05; r < 6; r += 0.0517) {
    for (double phi : {0.0, 0.7, 2.9, 4.4}) {
      const double dx = r * std::cos(phi), dy = r * std::sin(phi);
      const auto s = yee_vortex(dx, dy, beta, g);
      EXPECT_NEAR(s.P / std::pow(s.rho, g), 1, 1e-12);
      EXPECT_NEAR(s.vx * dx + s.vy * dy, 0, 1e-13);
      const double v = std::hypot(s.vx, s.vy);
      EXPECT_NEAR(v, beta / (2 * std::numbers::pi) * r * std::exp(0.5 * (1 - r * r)), 1e-13);
      EXPECT_GT(s.vy * dx - s.vx * dy, 0);  // counter-clockwise
      const auto a = yee_vortex((r + h) * std::cos(phi), (r + h) * std::sin(phi), beta, g);
      const auto b = yee_vortex((r - h) * std::cos(phi), (r - h) * std::sin(phi), beta, g);
      EXPECT_NEAR((a.P - b.P) / (2 * h), s.rho * v * v / r, 1e-7) << r;
    }
  }
  const auto far = yee_vortex(30, 0, beta, g);
  EXPECT_NEAR(far.rho, 1, 1e-14);
  EXPECT_NEAR(far.P, 1, 1e-14);
  EXPECT_NEAR(far.vy, 0, 1e-14);
  // Centre: T0 = 1 - (g-1) beta^2 e / (8 g pi^2) = 0.754..., rho0 = T0^2.5 < 1.
  const auto c = yee_vortex(0, 0, beta, g);
  EXPECT_NEAR(c.P / c.rho, 1 - 0.4 * 25 * std::exp(1.0) / (8 * 1.4 * std::numbers::pi * std::numbers::pi), 1e-14);
  EXPECT_LT(c.rho, 0.5);
}
