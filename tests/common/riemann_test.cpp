// Properties of the face Riemann solvers and limiters: consistency, exact mirror antisymmetry,
// exact resolution of a stationary contact, upwinding of supersonic states, the positivity fallback.
#include <gtest/gtest.h>

#include <random>

#include "solvers/common/limiters.hpp"
#include "solvers/common/riemann.hpp"

namespace hb {
namespace {

using riemann::FaceState;
using riemann::Flux;

FaceState state(double rho, double vn, double vt1, double vt2, double P) {
  FaceState w;
  w.rho = rho;
  w.vn = vn;
  w.vt = {vt1, vt2};
  w.P = P;
  return w;
}

void expect_flux_near(const Flux& a, const Flux& b, double tol) {
  EXPECT_NEAR(a.mass, b.mass, tol);
  EXPECT_NEAR(a.mom_n, b.mom_n, tol);
  EXPECT_NEAR(a.mom_t[0], b.mom_t[0], tol);
  EXPECT_NEAR(a.mom_t[1], b.mom_t[1], tol);
  EXPECT_NEAR(a.energy, b.energy, tol);
}

void expect_flux_eq(const Flux& a, const Flux& b) {  // bit for bit (+0 == -0)
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(a.mom_n, b.mom_n);
  EXPECT_EQ(a.mom_t[0], b.mom_t[0]);
  EXPECT_EQ(a.mom_t[1], b.mom_t[1]);
  EXPECT_EQ(a.energy, b.energy);
}

constexpr double kGamma = 1.4;

TEST(Riemann, ConsistentWithPhysicalFlux) {
  for (const FaceState w : {state(1, 0.3, -0.2, 0.1, 1), state(0.125, -2, 0.5, 0, 0.1), state(3, 5, 1, 2, 0.01)}) {
    const Flux f = riemann::physical_flux(w, kGamma);
    expect_flux_near(riemann::hllc_flux(w, w, kGamma), f, 1e-13 * (1 + std::fabs(f.energy)));
    expect_flux_near(riemann::hlle_flux(w, w, kGamma), f, 1e-13 * (1 + std::fabs(f.energy)));
    expect_flux_near(riemann::exact_flux(w, w, kGamma), f, 1e-12 * (1 + std::fabs(f.energy)));
  }
}

TEST(Riemann, MirrorAntisymmetryIsExact) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> rho(0.01, 10), v(-3, 3), P(0.001, 10);
  for (int n = 0; n < 20000; ++n) {
    const FaceState L = state(rho(rng), v(rng), v(rng), v(rng), P(rng));
    const FaceState R = state(rho(rng), v(rng), v(rng), v(rng), P(rng));
    std::int64_t fb = 0;
    for (bool fallback : {false, true}) {
      const Flux a = riemann::flux(riemann::Kind::hllc, L, R, kGamma, fallback, fb);
      const Flux b = riemann::mirror(
          riemann::flux(riemann::Kind::hllc, riemann::mirror(R), riemann::mirror(L), kGamma, fallback, fb));
      expect_flux_eq(a, b);
    }
    expect_flux_eq(riemann::hlle_flux(L, R, kGamma),
                   riemann::mirror(riemann::hlle_flux(riemann::mirror(R), riemann::mirror(L), kGamma)));
    if (HasFailure()) break;
  }
}

TEST(Riemann, MirrorSymmetricPairHasZeroMassFlux) {
  // The face on a mirror plane sees L and mirror(L): no mass or energy may cross it.
  const FaceState L = state(2.0, 0.7, 0.3, -0.1, 3.0);
  const Flux f = riemann::hllc_flux(L, riemann::mirror(L), kGamma);
  EXPECT_EQ(f.mass, 0.0);
  EXPECT_EQ(f.energy, 0.0);
  EXPECT_EQ(f.mom_t[0], 0.0);
}

TEST(Riemann, HllcResolvesStationaryContactExactly) {
  const FaceState L = state(1.0, 0, 0.5, 0, 2.0), R = state(0.1, 0, -0.5, 0, 2.0);
  const Flux f = riemann::hllc_flux(L, R, kGamma);
  EXPECT_EQ(f.mass, 0.0);
  EXPECT_DOUBLE_EQ(f.mom_n, 2.0);
  EXPECT_EQ(f.mom_t[0], 0.0);
  EXPECT_EQ(f.energy, 0.0);
  // HLLE smears it: a non-zero mass flux.
  EXPECT_GT(std::fabs(riemann::hlle_flux(L, R, kGamma).mass), 1e-3);
}

TEST(Riemann, SupersonicStatesAreUpwinded) {
  const FaceState L = state(1, 5, 0.1, 0.2, 1), R = state(0.5, 4.5, 0, 0, 0.8);  // both waves move right
  const Flux f = riemann::physical_flux(L, kGamma);
  expect_flux_near(riemann::hllc_flux(L, R, kGamma), f, 1e-12);
  expect_flux_near(riemann::hlle_flux(L, R, kGamma), f, 1e-12);
  expect_flux_near(riemann::exact_flux(L, R, kGamma), f, 1e-12);
}

TEST(Riemann, HllcIsCloseToExactAcrossTwoShocks) {
  // Colliding streams: x/t = 0 lies in the star region, where HLLC's p* and S* apply (a transonic
  // rarefaction, as at Sod's diaphragm, is beyond any two-wave-speed solver).
  const FaceState L = state(1, 0.8, 0.1, 0, 1), R = state(0.5, -0.3, 0, 0, 0.6);
  const Flux e = riemann::exact_flux(L, R, kGamma);
  const Flux c = riemann::hllc_flux(L, R, kGamma);
  EXPECT_NEAR(c.mass, e.mass, 0.03 * std::fabs(e.mass));
  EXPECT_NEAR(c.mom_n, e.mom_n, 0.03 * e.mom_n);
  EXPECT_NEAR(c.energy, e.energy, 0.03 * std::fabs(e.energy));
}

TEST(Riemann, FallbackToHlleWhereStarPressureIsNegative) {
  // Two strong rarefactions (Einfeldt 1-2-3 pushed harder): HLLC's star pressure goes negative.
  const FaceState L = state(1, -4, 0, 0, 0.4), R = state(1, 4, 0, 0, 0.4);
  bool ok = true;
  riemann::hllc_flux(L, R, kGamma, riemann::einfeldt_speeds(L, R, kGamma), ok);
  EXPECT_FALSE(ok);
  std::int64_t fb = 0;
  const Flux f = riemann::hllc_flux_with_fallback(L, R, kGamma, fb);
  EXPECT_EQ(fb, 1);
  expect_flux_eq(f, riemann::hlle_flux(L, R, kGamma));
  // A benign face does not count.
  riemann::hllc_flux_with_fallback(state(1, 0, 0, 0, 1), state(0.125, 0, 0, 0, 0.1), kGamma, fb);
  EXPECT_EQ(fb, 1);
}

TEST(Limiters, ValuesSymmetryAndTvd) {
  EXPECT_EQ(minmod(1, 2), 1);
  EXPECT_EQ(minmod(-1, -0.5), -0.5);
  EXPECT_EQ(minmod(1, -2), 0);
  EXPECT_DOUBLE_EQ(van_leer(1, 3), 1.5);
  EXPECT_EQ(van_leer(1, -3), 0);
  EXPECT_EQ(van_leer(0, 3), 0);
  EXPECT_DOUBLE_EQ(monotonized_central(1, 3), 2);  // min(2, 6, 2)
  EXPECT_DOUBLE_EQ(monotonized_central(1, 1.2), 1.1);
  EXPECT_EQ(monotonized_central(-1, 3), 0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int n = 0; n < 10000; ++n) {
    const double a = u(rng), b = u(rng);
    for (Limiter l : {Limiter::minmod, Limiter::van_leer, Limiter::mc}) {
      const double s = limited_slope(l, a, b);
      EXPECT_EQ(s, limited_slope(l, b, a));
      EXPECT_EQ(-s, limited_slope(l, -a, -b));
      EXPECT_LE(0.5 * std::fabs(s), std::fmin(std::fabs(a), std::fabs(b)) * (1 + 1e-15));
      if (a * b <= 0) {
        EXPECT_EQ(s, 0);
      }
    }
  }
}

}  // namespace
}  // namespace hb
