// Kernels (solvers/common/kernels.hpp): normalisation in 1D/2D/3D, derivatives, compact support, and
// the smoothing-length solve (solvers/common/smoothing_length.hpp) against a plain bisection.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "solvers/common/kernels.hpp"
#include "solvers/common/smoothing_length.hpp"

namespace hb {
namespace {

constexpr double kPi = 3.14159265358979323846;
const KernelKind kAll[] = {KernelKind::cubic, KernelKind::quintic, KernelKind::wendland_c2, KernelKind::wendland_c4};

// integral of W over d-space with H = 1: S_d int_0^1 sigma f(q) q^(d-1) dq, S_d = 2, 2 pi, 4 pi;
// composite Simpson on pieces that end at the spline knots.
double integral(const Kernel& k) {
  const int d = k.dim();
  const double S = d == 1 ? 2.0 : d == 2 ? 2 * kPi : 4 * kPi;
  const double knots[] = {0, 1.0 / 3, 0.5, 2.0 / 3, 1};
  double sum = 0;
  for (int p = 0; p < 4; ++p) {
    const int n = 2000;
    const double a = knots[p], b = knots[p + 1], h = (b - a) / n;
    auto g = [&](double q) { return k.f(q) * std::pow(q, d - 1); };
    double s = g(a) + g(b);
    for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * g(a + i * h);
    sum += s * h / 3;
  }
  return S * k.sigma() * sum;
}

TEST(Kernels, NormalisedInEveryDimension) {
  for (KernelKind kind : kAll)
    for (int d = 1; d <= 3; ++d) {
      const Kernel k(kind, d);
      EXPECT_NEAR(integral(k), 1.0, 1e-10) << kernel_name(kind) << " " << d << "D";
    }
}

TEST(Kernels, CompactSupportAndDerivative) {
  for (KernelKind kind : kAll)
    for (int d = 1; d <= 3; ++d) {
      const Kernel k(kind, d);
      EXPECT_EQ(k.f(1.0), 0.0);
      EXPECT_EQ(k.f(1.5), 0.0);
      EXPECT_EQ(k.df(1.0), 0.0);
      EXPECT_NEAR(k.f(1 - 1e-9), 0.0, 1e-12);
      EXPECT_GT(k.f(0.0), 0.0);
      double prev = k.f(0);
      for (int i = 1; i < 1000; ++i) {
        const double q = i / 1000.0, e = 1e-6;
        const double fd = (k.f(q + e) - k.f(q - e)) / (2 * e);
        EXPECT_NEAR(k.df(q), fd, 1e-6 * (1 + std::abs(fd))) << kernel_name(kind) << " q=" << q;
        EXPECT_LE(k.f(q), prev) << "monotone";
        prev = k.f(q);
      }
      // W and dW/dr scale with H
      EXPECT_NEAR(k.W(0.3, 2.0), k.norm(2.0) * k.f(0.15), 1e-15);
      EXPECT_NEAR(k.dW_dr(0.3, 2.0), k.norm(2.0) / 2.0 * k.df(0.15), 1e-15);
    }
}

TEST(Kernels, DehnenAlyCorrectionOnlyForWendland3D) {
  EXPECT_EQ(dehnen_aly_epsilon(KernelKind::cubic, 3, 32), 0.0);
  EXPECT_EQ(dehnen_aly_epsilon(KernelKind::wendland_c2, 2, 32), 0.0);
  EXPECT_NEAR(dehnen_aly_epsilon(KernelKind::wendland_c2, 3, 100), 0.0294, 1e-12);
  EXPECT_NEAR(dehnen_aly_epsilon(KernelKind::wendland_c4, 3, 200), 0.01342 * std::pow(2.0, -1.579), 1e-12);
}

TEST(Kernels, NamesRoundTrip) {
  for (KernelKind kind : kAll) EXPECT_EQ(kernel_from_name(kernel_name(kind)), kind);
  EXPECT_THROW(kernel_from_name("gaussian"), ConfigError);
}

// Effective neighbour number V_d H^d n(H) at the returned H matches the target to the tolerance, and
// the root agrees with a plain bisection.
TEST(SmoothingLength, NewtonMatchesBisection) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (KernelKind kind : kAll)
    for (int d = 1; d <= 3; ++d) {
      const Kernel k(kind, d);
      const double target = default_neighbours(kind, d);
      // random points around the origin with density ~ 1000 (3D), 100 (2D), 10 (1D) per unit
      std::vector<double> r2{0.0};
      const int n = d == 1 ? 40 : d == 2 ? 400 : 4000;
      for (int i = 0; i < n; ++i) {
        double s = 0;
        for (int a = 0; a < d; ++a) {
          const double x = 2 * u(rng);
          s += x * x;
        }
        r2.push_back(std::sqrt(s));  // distances
      }
      const auto res = solve_smoothing_length(k, r2.data(), r2.size(), target, 0.3, 2.0);
      ASSERT_TRUE(res.converged) << kernel_name(kind) << d;
      EXPECT_FALSE(res.beyond_radius);
      EXPECT_LT(res.iterations, 30);
      const double N = unit_ball_volume(d) * std::pow(res.H, d) * res.kernel_sum;
      EXPECT_NEAR(N / target, 1.0, 1e-4 * d) << kernel_name(kind) << " " << d << "D";
      // bisection
      double a = 1e-6, b = 2.0;
      for (int it = 0; it < 200; ++it) {
        const double m = 0.5 * (a + b);
        double nn, dn;
        kernel_sum(k, r2.data(), r2.size(), m, nn, dn);
        (unit_ball_volume(d) * std::pow(m, d) * nn < target ? a : b) = m;
      }
      EXPECT_NEAR(res.H / a, 1.0, 2e-4);
      // dn/dH against a finite difference
      double n1, n2, dn;
      kernel_sum(k, r2.data(), r2.size(), res.H * (1 + 1e-6), n1, dn);
      kernel_sum(k, r2.data(), r2.size(), res.H * (1 - 1e-6), n2, dn);
      EXPECT_NEAR(res.dkernel_sum, (n1 - n2) / (2e-6 * res.H), 1e-4 * std::abs(res.dkernel_sum) + 1e-9);
    }
}

TEST(SmoothingLength, ReportsTooFewCandidates) {
  const Kernel k(KernelKind::cubic, 3);
  std::vector<double> r2{0.0, 0.1, 0.14};
  const auto res = solve_smoothing_length(k, r2.data(), r2.size(), 32, 0.5, 1.0);
  EXPECT_TRUE(res.beyond_radius);
}

}  // namespace
}  // namespace hb
