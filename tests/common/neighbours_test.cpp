// The cell-grid neighbour search (solvers/common/neighbours.hpp) against brute force over
// every image, on random sets with widely varying support radii, in 1D/2D/3D with periodic, reflective
// and mixed boundaries (the idea of SWIFT's tests/test27cells: the optimised search must find exactly the
// interactions the brute-force loop finds), plus the exact antisymmetry that keeps pair lists
// symmetric.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "tests/common/image_codes.hpp"
#include "solvers/common/neighbours.hpp"

namespace hb {
namespace {

struct Case {
  int dim;
  std::array<bool, 3> periodic;
  std::size_t n;
  double h_spread;  // H in [h0 / spread, h0 * spread]
};

ParticleDomain domain_for(const Case& c) {
  ParticleDomain d;
  d.dim = c.dim;
  d.lo = {0, -1, 0.5};
  d.hi = {1, 1, 2.0};
  for (int a = 0; a < 3; ++a) {
    if (a >= c.dim) {
      d.lo[a] = d.hi[a] = 0;
      d.L[a] = 1;
      d.periodic[a] = true;
      continue;
    }
    d.L[a] = d.hi[a] - d.lo[a];
    d.periodic[a] = c.periodic[a];
    d.lo_kind[a] = d.hi_kind[a] = c.periodic[a] ? BoundaryKind::periodic : BoundaryKind::reflective;
  }
  return d;
}

using Found = std::set<std::pair<std::uint32_t, std::uint8_t>>;

void check_case(const Case& c, std::uint64_t seed) {
  const ParticleDomain d = domain_for(c);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> x(c.n);
  std::vector<double> H(c.n);
  double vol = 1;
  for (int a = 0; a < c.dim; ++a) vol *= d.L[a];
  const double spacing = std::pow(vol / double(c.n), 1.0 / c.dim);
  const double h0 = 2.0 * spacing;
  for (std::size_t i = 0; i < c.n; ++i) {
    for (int a = 0; a < c.dim; ++a) x[i][a] = d.lo[a] + u(rng) * d.L[a];
    H[i] = h0 * std::exp(std::log(c.h_spread) * (2 * u(rng) - 1));
  }
  // a few particles exactly on the walls and corners
  x[0] = d.lo;
  for (int a = 0; a < c.dim; ++a) x[1][a] = d.periodic[a] ? d.lo[a] : d.hi[a];
  CellGrid grid;
  grid.build(d, x, 0.7 * h0);
  const double hmax = *std::max_element(H.begin(), H.end());
  const auto codes = test::all_image_codes(d);
  std::size_t total_gather = 0, total_sym = 0;
  for (std::size_t i = 0; i < c.n; ++i) {
    Found g_grid, s_grid, g_brute, s_brute;
    grid.gather(x[i], H[i], [&](std::uint32_t j, std::uint8_t code) {
      const Vec3 dx = d.displacement(x[i], x[j], code);
      if (dot(dx, dx) < H[i] * H[i]) g_grid.insert({j, code});
    });
    // symmetric membership r < max(H_i, H_j): a gather with the largest support, filtered
    grid.gather(x[i], std::max(H[i], hmax), [&](std::uint32_t j, std::uint8_t code) {
      const Vec3 dx = d.displacement(x[i], x[j], code);
      const double hm = std::max(H[i], H[j]);
      if (dot(dx, dx) < hm * hm) s_grid.insert({j, code});
    });
    for (std::uint32_t j = 0; j < c.n; ++j)
      for (std::uint8_t code : codes) {
        const Vec3 dx = d.displacement(x[i], x[j], code);
        const double r2 = dot(dx, dx);
        if (r2 < H[i] * H[i]) g_brute.insert({j, code});
        const double hm = std::max(H[i], H[j]);
        if (r2 < hm * hm) s_brute.insert({j, code});
      }
    ASSERT_EQ(g_grid, g_brute) << "grid gather, particle " << i << " dim " << c.dim;
    ASSERT_EQ(s_grid, s_brute) << "symmetric, particle " << i << " dim " << c.dim;
    total_gather += g_grid.size();
    total_sym += s_grid.size();
    // pair symmetry: j sees i under the inverse image, with the exactly negated displacement
    for (auto [j, code] : s_grid) {
      if (ParticleDomain::mirrored(code)) continue;
      const std::uint8_t inv = ParticleDomain::inverse(code);
      const Vec3 a = d.displacement(x[i], x[j], code), b = d.displacement(x[j], x[i], inv);
      for (int k = 0; k < 3; ++k) ASSERT_EQ(a[k], -b[k]);
    }
  }
  EXPECT_GT(total_gather, c.n);  // not trivially empty
  EXPECT_GE(total_sym, total_gather);
}

TEST(Neighbours, GridMatchesBruteForce1D) {
  check_case({1, {true, true, true}, 300, 3.0}, 1);
  check_case({1, {false, true, true}, 300, 3.0}, 2);
}

TEST(Neighbours, GridMatchesBruteForce2D) {
  check_case({2, {true, true, true}, 600, 2.5}, 3);
  check_case({2, {false, false, true}, 600, 2.5}, 4);
  check_case({2, {true, false, true}, 600, 4.0}, 5);
}

TEST(Neighbours, GridMatchesBruteForce3D) {
  check_case({3, {true, true, true}, 700, 2.0}, 6);
  check_case({3, {false, true, false}, 700, 2.0}, 7);
  check_case({3, {false, false, false}, 500, 3.0}, 8);
}

// Supports larger than half the box: a particle meets several images of the same neighbour, and
// its own images.
TEST(Neighbours, LargeSupportsSeeSeveralImages) {
  check_case({2, {true, true, true}, 12, 1.5}, 9);
  check_case({1, {true, true, true}, 5, 1.2}, 10);
}

TEST(Neighbours, ImageCodes) {
  for (int c = 0; c < 125; ++c) {
    const auto code = std::uint8_t(c);
    EXPECT_EQ(ParticleDomain::inverse(ParticleDomain::inverse(code)), code);
  }
  EXPECT_EQ(ParticleDomain::inverse(1), 2);
  EXPECT_EQ(ParticleDomain::inverse(3), 3);
  EXPECT_TRUE(ParticleDomain::mirrored(4 * 5));
  EXPECT_FALSE(ParticleDomain::mirrored(1 + 2 * 5 + 1 * 25));
  const auto e = pack_neighbour(123456, 77);
  EXPECT_EQ(neighbour_index(e), 123456u);
  EXPECT_EQ(neighbour_image(e), 77);
  ParticleDomain d = ParticleDomain::periodic_box(2, {0, 0, 0}, {1, 2, 0});
  Vec3 p{1.25, -0.5, 0};
  d.wrap(p);
  EXPECT_DOUBLE_EQ(p[0], 0.25);
  EXPECT_DOUBLE_EQ(p[1], 1.5);
}

}  // namespace
}  // namespace hb
