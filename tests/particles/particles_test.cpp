// Equal-mass particle ICs (solvers/common/particle_sets.cpp): counts, masses, 1D mass inversion, density
// following the target (independent SPH estimate), determinism of the glass, positions in the box.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>

#include "particle_test_util.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {
namespace {

using hb::testing::density_scatter;
using hb::testing::LambdaIc;
using hb::testing::make_scene;
using hb::testing::sph_density;

constexpr double kPi = 3.14159265358979323846;

double total_mass(const ElementSet& e) {
  long double s = 0;
  for (double m : e.mass) s += m;
  return double(s);
}

void expect_equal_masses_and_volumes(const ElementSet& e, const Scene& s) {
  ASSERT_GT(e.size(), 0u);
  for (std::size_t i = 0; i < e.size(); ++i) {
    ASSERT_EQ(e.mass[i], e.mass[0]) << "particle " << i;
    const Primitive w = s.initial->at(e.x[i]);
    ASSERT_EQ(e.w[i].rho, w.rho) << "point value, particle " << i;
    ASSERT_EQ(e.w[i].P, w.P);
    ASSERT_EQ(e.w[i].v, w.v);
    ASSERT_EQ(e.volume[i], e.mass[i] / w.rho);
  }
}

void expect_in_box(const ElementSet& e, const Scene& s) {
  for (std::size_t i = 0; i < e.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      if (a >= s.dim) {
        ASSERT_EQ(e.x[i][a], 0.0) << "unused coordinate";
        continue;
      }
      ASSERT_GE(e.x[i][a], s.box.lo[a]) << "particle " << i << " axis " << a;
      if (s.boundary[a].periodic())
        ASSERT_LT(e.x[i][a], s.box.hi[a]) << "periodic axes hold [lo, hi): particle " << i << " axis " << a;
      else
        ASSERT_LE(e.x[i][a], s.box.hi[a]) << "particle " << i << " axis " << a;
    }
}

// ---------------------------------------------------------------------------------------------- 1D

Scene sod_scene(int n) {
  auto ic = std::make_shared<LambdaIc>([](const Vec3& x) { return x[0] < 0 ? 1.0 : 0.25; }, 0, false);
  auto s = make_scene(1, n, ic, "glass", 1, {-10, 0, 0}, {10, 1, 1}, /*walls=*/true);
  return s;
}

TEST(Particles1D, SodSplits256Left64Right) {
  const Scene s = sod_scene(320);
  const ElementSet e = build_particles(s);
  ASSERT_EQ(e.size(), 320u);
  std::size_t left = 0;
  for (const auto& x : e.x) left += x[0] < 0;
  EXPECT_EQ(left, 256u);
  EXPECT_EQ(e.size() - left, 64u);
  EXPECT_NEAR(total_mass(e), 12.5, 1e-12 * 12.5);
  EXPECT_NEAR(e.mass[0], 12.5 / 320, 1e-15);
  // positions ascending, spacings m / rho on either side, the outermost half a spacing from the walls
  for (std::size_t i = 1; i < e.size(); ++i) ASSERT_GT(e.x[i][0], e.x[i - 1][0]);
  EXPECT_NEAR(e.x[1][0] - e.x[0][0], 10.0 / 256, 1e-10);
  EXPECT_NEAR(e.x[319][0] - e.x[318][0], 10.0 / 64, 1e-10);
  EXPECT_NEAR(e.x[0][0], -10 + 0.5 * 10.0 / 256, 1e-10);
  EXPECT_NEAR(e.x[319][0], 10 - 0.5 * 10.0 / 64, 1e-10);
  EXPECT_NEAR(e.x[255][0], -0.5 * 10.0 / 256, 1e-10);
  EXPECT_NEAR(e.x[256][0], 0.5 * 10.0 / 64, 1e-10);
  expect_equal_masses_and_volumes(e, s);
  expect_in_box(e, s);
}

TEST(Particles1D, SmoothProfileByMassInversion) {
  // rho = 1 + 0.5 sin(2 pi x) on [0, 1): the mass between neighbours is m to quadrature accuracy
  auto rho = [](const Vec3& x) { return 1 + 0.5 * std::sin(2 * kPi * x[0]); };
  const Scene s = make_scene(1, 200, std::make_shared<LambdaIc>(rho, 0, true));
  const ElementSet e = build_particles(s);
  ASSERT_EQ(e.size(), 200u);
  EXPECT_NEAR(total_mass(e), 1.0, 1e-10);
  auto F = [](double x) { return x - 0.5 / (2 * kPi) * (std::cos(2 * kPi * x) - 1); };  // exact cumulative
  for (std::size_t i = 0; i < e.size(); ++i) ASSERT_NEAR(F(e.x[i][0]), (i + 0.5) / 200, 1e-8) << i;
}

// ---------------------------------------------------------------------------------------------- mass

TEST(ParticlesMass, TotalMassIsTheIntegralOfRho) {
  struct Case {
    int dim, n;
    LambdaIc::Field rho;
    int axis;
    bool smooth;
    double exact, tol;
    const char* what;
  };
  const std::vector<Case> cases = {
      {2, 64, [](const Vec3& x) { return x[0] < 0.5 ? 4.0 : 1.0; }, 0, false, 2.5, 1e-12, "2D step"},
      {2, 48, [](const Vec3& x) { return (x[0] - .5) * (x[0] - .5) + (x[1] - .5) * (x[1] - .5) < 0.04 ? 10.0 : 1.0; },
       -1, false, 1 + 9 * kPi * 0.04, 1e-4, "2D disc, chi = 10"},
      {2, 32, [](const Vec3& x) { return 1 + 0.5 * std::sin(2 * kPi * x[0]) * std::sin(2 * kPi * x[1]); }, -1, true,
       1.0, 1e-9, "2D smooth"},
      {3, 16,
       [](const Vec3& x) {
         return (x[0] - .5) * (x[0] - .5) + (x[1] - .5) * (x[1] - .5) + (x[2] - .5) * (x[2] - .5) < 0.04 ? 10.0 : 1.0;
       },
       -1, false, 1 + 9 * 4.0 / 3.0 * kPi * 0.008, 3e-4, "3D sphere, chi = 10"},
  };
  for (const auto& c : cases) {
    for (const char* lattice : {"glass", "lattice"}) {
      const Scene s = make_scene(c.dim, c.n, std::make_shared<LambdaIc>(c.rho, c.axis, c.smooth), lattice);
      const ElementSet e = build_particles(s);
      EXPECT_NEAR(total_mass(e), c.exact, c.tol * c.exact) << c.what << ", " << lattice;
      expect_equal_masses_and_volumes(e, s);
    }
  }
}

TEST(ParticlesMass, CountIsTheCellCountForMappedSets) {
  auto smooth = [](const Vec3& x) { return 1 + 0.3 * std::sin(2 * kPi * x[1]); };
  for (const char* lattice : {"glass", "lattice"}) {
    const Scene s2 = make_scene(2, 40, std::make_shared<LambdaIc>(smooth, 1, true), lattice, 1, {0, 0, 0}, {1, 2, 1});
    EXPECT_EQ(build_particles(s2).size(), 40u * 80u) << lattice;
    const Scene s3 = make_scene(3, 10, std::make_shared<LambdaIc>(smooth, 1, true), lattice, 1, {0, 0, 0}, {1, 1, 3});
    EXPECT_EQ(build_particles(s3).size(), 10u * 10u * 30u) << lattice;
  }
}

// ---------------------------------------------------------------------------------------------- density

// A 2D step rho = 4 | 1 along x (periodic box: jumps at x = 0 and 0.5). Carved glass / lattice.
TEST(ParticlesDensity, Step2DFollowsTarget) {
  auto rho = [](const Vec3& x) { return x[0] < 0.5 ? 4.0 : 1.0; };
  for (const char* lattice : {"glass", "lattice"}) {
    const Scene s = make_scene(2, 64, std::make_shared<LambdaIc>(rho, 0, false), lattice, 7);
    const ElementSet e = build_particles(s);
    expect_equal_masses_and_volumes(e, s);
    expect_in_box(e, s);
    // count on the dense side: N M_dense / M (M_dense = 2 of M = 2.5)
    std::size_t dense = 0;
    for (const auto& x : e.x) dense += x[0] < 0.5;
    EXPECT_NEAR(double(dense), 0.8 * e.size(), 0.01 * 0.8 * e.size()) << lattice;
    EXPECT_NEAR(double(e.size()), 4096, 0.02 * 4096) << lattice;
    // SPH density (32 neighbours) away from the jumps: glass within 1.5% rms, 0.5% bias (measured
    // 0.9% / 0.2%); the carved lattice within 2.5% (measured 1.7%: its dense part holds a whole number
    // of lattice columns, 40 instead of 40.5).
    const bool is_glass = std::string(lattice) == "glass";
    const auto est = sph_density(e, s, 32);
    const double H1 = std::sqrt(32 * e.mass[0] / 1.0 / kPi);  // support on the light side
    auto far = [&](const Vec3& x) {
      const double d = std::min({std::abs(x[0] - 0.5), x[0], 1 - x[0]});
      return d > (x[0] < 0.5 ? 0.5 : 1.05) * H1;
    };
    const auto sc = density_scatter(e, est, rho, far);
    ASSERT_GT(sc.used, 1000u);
    EXPECT_LT(sc.rms, is_glass ? 0.015 : 0.025) << lattice;
    EXPECT_LT(std::abs(sc.bias), is_glass ? 0.005 : 0.02) << lattice;
  }
}

// rho = 1 + 0.5 sin(2 pi x) sin(2 pi y): smooth and multi-D (mapped glass relaxed toward the target).
TEST(ParticlesDensity, Smooth2DFollowsTarget) {
  auto rho = [](const Vec3& x) { return 1 + 0.5 * std::sin(2 * kPi * x[0]) * std::sin(2 * kPi * x[1]); };
  for (const char* lattice : {"glass", "lattice"}) {
    const Scene s = make_scene(2, 64, std::make_shared<LambdaIc>(rho, -1, true), lattice, 3);
    const ElementSet e = build_particles(s);
    ASSERT_EQ(e.size(), 4096u);
    expect_equal_masses_and_volumes(e, s);
    const auto est = sph_density(e, s, 32);
    const auto sc = density_scatter(e, est, rho, [](const Vec3&) { return true; });
    // measured: glass 0.5% rms, lattice 0.4%
    EXPECT_LT(sc.rms, 0.01) << lattice;
    EXPECT_LT(std::abs(sc.bias), 0.005) << lattice;
  }
}

// A smooth one-axis profile (as McNally's KHI): stretched along y.
TEST(ParticlesDensity, StretchedAlongAxisFollowsTarget) {
  auto rho = [](const Vec3& x) { return 1.5 - 0.5 * std::cos(2 * kPi * x[1]); };
  for (const char* lattice : {"glass", "lattice"}) {
    const Scene s = make_scene(2, 64, std::make_shared<LambdaIc>(rho, 1, true), lattice, 5);
    const ElementSet e = build_particles(s);
    ASSERT_EQ(e.size(), 4096u);
    const auto est = sph_density(e, s, 32);
    const auto sc = density_scatter(e, est, rho, [](const Vec3&) { return true; });
    EXPECT_LT(sc.rms, 0.01) << lattice;
    if (std::string(lattice) == "lattice") {  // a stretched lattice keeps its columns: x untouched
      for (const auto& x : e.x) {
        const double i = x[0] * 64 - 0.5;
        ASSERT_NEAR(i, std::round(i), 1e-9);
      }
    }
  }
}

// The blob's cloud in 3D: a denser glass carved into the ambient one; the cloud holds its mass.
TEST(ParticlesDensity, Cloud3DCarvedGlass) {
  auto rho = [](const Vec3& x) {
    return (x[0] - .5) * (x[0] - .5) + (x[1] - .5) * (x[1] - .5) + (x[2] - .5) * (x[2] - .5) < 0.0625 ? 10.0 : 1.0;
  };
  const Scene s = make_scene(3, 16, std::make_shared<LambdaIc>(rho, -1, false), "glass", 11);
  const ElementSet e = build_particles(s);
  expect_equal_masses_and_volumes(e, s);
  expect_in_box(e, s);
  const double Mc = 10 * 4.0 / 3.0 * kPi * std::pow(0.25, 3);
  std::size_t cloud = 0;
  for (const auto& x : e.x) cloud += rho(x) > 5;
  EXPECT_NEAR(cloud * e.mass[0], Mc, 0.02 * Mc);
  EXPECT_NEAR(double(e.size()), 4096, 0.02 * 4096);
  const auto est = sph_density(e, s, 40);
  auto inner = [&](const Vec3& x) {
    const double r = std::sqrt((x[0] - .5) * (x[0] - .5) + (x[1] - .5) * (x[1] - .5) + (x[2] - .5) * (x[2] - .5));
    return r < 0.25 - 0.09 || r > 0.25 + 0.2;
  };
  const auto sc = density_scatter(e, est, rho, inner);
  ASSERT_GT(sc.used, 500u);
  EXPECT_LT(sc.rms, 0.015);
  EXPECT_LT(std::abs(sc.bias), 0.01);
}

TEST(ParticlesDensity, WallsKeepTheDensityUpToTheWall) {
  auto rho = [](const Vec3&) { return 2.0; };
  const Scene s = make_scene(2, 48, std::make_shared<LambdaIc>(rho), "glass", 2, {-1, -1, 0}, {1, 1, 1}, true);
  const ElementSet e = build_particles(s);
  ASSERT_EQ(e.size(), 48u * 48u);
  expect_in_box(e, s);
  const auto est = sph_density(e, s, 32);  // with mirror images
  const auto sc = density_scatter(e, est, rho, [](const Vec3&) { return true; });
  EXPECT_LT(sc.rms, 0.01);
  EXPECT_LT(std::abs(sc.bias), 0.005);
}

TEST(ParticlesDensity, CloseToNAndUniformForHexAndFcc) {
  auto rho = [](const Vec3&) { return 1.0; };
  {
    const Scene s = make_scene(2, 64, std::make_shared<LambdaIc>(rho), "hex");
    const ElementSet e = build_particles(s);
    EXPECT_NEAR(double(e.size()), 4096, 0.02 * 4096);
    expect_in_box(e, s);
    EXPECT_NEAR(total_mass(e), 1.0, 1e-12);
    const auto sc = density_scatter(e, sph_density(e, s, 32), rho, [](const Vec3&) { return true; });
    EXPECT_LT(sc.rms, 0.01);
  }
  {
    const Scene s = make_scene(3, 16, std::make_shared<LambdaIc>(rho), "fcc");
    const ElementSet e = build_particles(s);
    EXPECT_NEAR(double(e.size()), 4096, 0.03 * 4096);
    expect_in_box(e, s);
    const auto sc = density_scatter(e, sph_density(e, s, 40), rho, [](const Vec3&) { return true; });
    EXPECT_LT(sc.rms, 0.01);
  }
}

// ---------------------------------------------------------------------------------------------- glass

TEST(ParticlesGlass, DeterministicForASeedDifferentForAnother) {
  auto rho = [](const Vec3& x) { return 1 + 0.5 * std::sin(2 * kPi * x[0]); };
  const auto ic = std::make_shared<LambdaIc>(rho, 0, true);
  for (int dim : {2, 3}) {
    const int n = dim == 2 ? 32 : 12;
    const ElementSet a = build_particles(make_scene(dim, n, ic, "glass", 42));
    const ElementSet b = build_particles(make_scene(dim, n, ic, "glass", 42));
    const ElementSet c = build_particles(make_scene(dim, n, ic, "glass", 43));
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.size(), c.size());
    EXPECT_EQ(std::memcmp(a.x.data(), b.x.data(), a.size() * sizeof(Vec3)), 0) << "same seed, same glass";
    std::size_t moved = 0;
    for (std::size_t i = 0; i < a.size(); ++i) moved += norm(a.x[i] - c.x[i]) > 0.05 / n;
    EXPECT_GT(moved, a.size() * 9 / 10) << "another seed gives another glass";
    // the lattice does not depend on the seed
    const ElementSet la = build_particles(make_scene(dim, n, ic, "lattice", 42));
    const ElementSet lc = build_particles(make_scene(dim, n, ic, "lattice", 43));
    EXPECT_EQ(std::memcmp(la.x.data(), lc.x.data(), la.size() * sizeof(Vec3)), 0);
  }
}

TEST(ParticlesGlass, NoCloseNeighbours) {
  // A relaxed glass has no pairs much closer than the mean spacing (random points would).
  auto rho = [](const Vec3&) { return 1.0; };
  const Scene s = make_scene(2, 40, std::make_shared<LambdaIc>(rho), "glass", 9);
  const ElementSet e = build_particles(s);
  double dmin = 1e9;
  for (std::size_t i = 0; i < e.size(); ++i)
    for (std::size_t j = i + 1; j < e.size(); ++j) {
      Vec3 r = e.x[i] - e.x[j];
      for (int a = 0; a < 2; ++a) r[a] -= std::round(r[a]);
      dmin = std::min(dmin, norm(r));
    }
  EXPECT_GT(dmin * 40, 0.5) << "closest pair in mean spacings";
}

// ---------------------------------------------------------------------------------------------- misc

TEST(ParticlesMisc, PositionsInTheBoxForEveryOption) {
  auto blob = [](const Vec3& x) { return x[0] * x[0] + x[1] * x[1] + x[2] * x[2] < 1 ? 5.0 : 1.0; };
  auto smooth = [](const Vec3& x) { return 2 + std::sin(x[0]) * std::cos(x[1]); };
  for (bool walls : {false, true})
    for (const char* lattice : {"glass", "lattice", "hex", "fcc"})
      for (int dim : {2, 3})
        for (int k = 0; k < 2; ++k) {
          auto ic = std::make_shared<LambdaIc>(k == 0 ? LambdaIc::Field(blob) : LambdaIc::Field(smooth), -1, k == 1);
          const Scene s = make_scene(dim, dim == 2 ? 24 : 10, ic, lattice, 3, {-3, -3, -3}, {3, 3, 6}, walls);
          const ElementSet e = build_particles(s);
          SCOPED_TRACE(std::string(lattice) + (walls ? " walls " : " periodic ") + std::to_string(dim) + "D");
          expect_in_box(e, s);
          expect_equal_masses_and_volumes(e, s);
        }
}

class MarkingIc : public LambdaIc {
 public:
  MarkingIc() : LambdaIc([](const Vec3&) { return 1.0; }) {}
  void finalize(ElementSet& e, const Scene&) const override { e.w[0].P = 1234; }
};

TEST(ParticlesMisc, FinalizeIsApplied) {
  const ElementSet e = build_particles(make_scene(2, 8, std::make_shared<MarkingIc>()));
  EXPECT_EQ(e.w[0].P, 1234);
}

TEST(ParticlesMisc, UnknownLatticeIsAConfigError) {
  const Scene s = make_scene(2, 8, std::make_shared<LambdaIc>([](const Vec3&) { return 1.0; }), "honeycomb");
  try {
    build_particles(s);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "particles");
  }
}

}  // namespace
}  // namespace hb
