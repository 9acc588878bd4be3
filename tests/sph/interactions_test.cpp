// The SPH pair interaction (solvers/sph/interactions.hpp) alone: evaluated for (A, B, d) and for
// (B, A, -d) it gives exactly opposite forces and swapped energy terms (the pair symmetry that
// conserves momentum to round-off); the pair's energy change balances its work, (v_A - v_B) . F + eA +
// eB = 0 (total energy conserved by the pair); viscosity acts only on approaching pairs and heats.
#include <gtest/gtest.h>

#include <random>

#include "solvers/sph/interactions.hpp"

namespace hb::sph {
namespace {

Part random_part(std::mt19937_64& g, bool psph, double gamma) {
  std::uniform_real_distribution<double> U(0.5, 1.5), V(-1, 1);
  Part p;
  for (int a = 0; a < 3; ++a) p.v[a] = V(g);
  p.m = U(g);
  p.H = 0.3 * U(g);
  p.u = U(g);
  p.rho = U(g);
  p.xw = psph ? (gamma - 1) * p.m * p.u : p.m;
  p.y = psph ? (gamma - 1) * p.rho * p.u * U(g) : p.rho;
  p.P = psph ? p.y : p.rho * p.u * (gamma - 1);
  p.corr = 0.1 * V(g) * p.xw;
  p.c = std::sqrt(gamma * (gamma - 1) * p.u);
  p.alpha = U(g);
  return p;
}

template <int Dim>
void check(bool psph) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> D(-0.3, 0.3);
  const Kernel K(KernelKind::cubic, Dim);
  PairParams pp;
  pp.psph = psph;
  pp.alpha_conduction = 1;
  int approaching = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Part A = random_part(g, psph, 5.0 / 3), B = random_part(g, psph, 5.0 / 3);
    Vec3 d{0, 0, 0}, md{0, 0, 0};
    for (int a = 0; a < Dim; ++a) {
      d[a] = D(g);
      md[a] = -d[a];
    }
    const auto ab = pair_interaction<Dim>(A, B, d, K, pp);
    const auto ba = pair_interaction<Dim>(B, A, md, K, pp);
    double work = 0, vd = 0;
    for (int a = 0; a < Dim; ++a) {
      EXPECT_DOUBLE_EQ(ab.F[a], -ba.F[a]);
      work += (A.v[a] - B.v[a]) * ab.F[a];
      vd += (A.v[a] - B.v[a]) * d[a];
    }
    EXPECT_DOUBLE_EQ(ab.eA, ba.eB);
    EXPECT_DOUBLE_EQ(ab.eB, ba.eA);
    EXPECT_DOUBLE_EQ(ab.vsig, ba.vsig);
    if (psph) {
      const double scale = std::abs(work) + std::abs(ab.eA) + std::abs(ab.eB) + 1e-300;
      EXPECT_LE(std::abs(work + ab.eA + ab.eB) / scale, 1e-12);
    }
    if (vd > 0) ++approaching;  // approaching: v_sig above c_A + c_B
    if (vd > 0 && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < std::max(A.H, B.H) * std::max(A.H, B.H)) {
      EXPECT_GT(ab.vsig, A.c + B.c);
    }
  }
  EXPECT_GT(approaching, 100);
}

TEST(SphPair, AntisymmetricAndEnergyConservingPsph) {
  check<1>(true);
  check<2>(true);
  check<3>(true);
}

TEST(SphPair, AntisymmetricTsph) {
  check<2>(false);
  check<3>(false);
}

// Without neighbours in reach the pair does nothing.
TEST(SphPair, NoInteractionBeyondBothSupports) {
  std::mt19937_64 g(3);
  const Part A = random_part(g, true, 1.4), B = random_part(g, true, 1.4);
  const Kernel K(KernelKind::quintic, 2);
  const Vec3 d{std::max(A.H, B.H) * 1.01, 0, 0};
  const auto r = pair_interaction<2>(A, B, d, K, PairParams{});
  EXPECT_EQ(r.F[0], 0.0);
  EXPECT_EQ(r.F[1], 0.0);
  EXPECT_EQ(r.eA, 0.0);
  EXPECT_EQ(r.eB, 0.0);
}

}  // namespace
}  // namespace hb::sph
