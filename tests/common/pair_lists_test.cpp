// The symmetric pair lists both particle families build (solvers/common/pair_lists.hpp), from gather
// lists split over 1, 2 and 3 threads, against brute force over every image: nb(i) must be exactly
// { j' : |x_j' - x_i| < max(H_i, H_j) }, sorted, self excluded, and the same for every thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "tests/common/image_codes.hpp"
#include "solvers/common/pair_lists.hpp"

namespace hb {
namespace {

ParticleDomain box(int dim, bool periodic_x) {
  ParticleDomain d;
  d.dim = dim;
  for (int a = 0; a < 3; ++a) {
    d.lo[a] = 0;
    d.hi[a] = a < dim ? 1 : 0;
    d.L[a] = 1;
    d.periodic[a] = a >= dim || a > 0 || periodic_x;
    d.lo_kind[a] = d.hi_kind[a] = d.periodic[a] ? BoundaryKind::periodic : BoundaryKind::reflective;
  }
  return d;
}

struct Lists {
  std::vector<std::uint32_t> off;
  std::vector<NeighbourEntry> nb;
};

// The gather lists as the families make them (thread t takes particles [n t / nth, n (t+1) / nth)).
Lists build(const ParticleDomain& d, const std::vector<Vec3>& x, const std::vector<double>& H, int nth) {
  const std::size_t n = x.size();
  CellGrid grid;
  grid.build(d, x, 0.5);
  std::vector<std::vector<NeighbourEntry>> parts(nth);
  std::vector<std::uint32_t> glen(n + 1, 0);
  for (int t = 0; t < nth; ++t)
    for (std::size_t i = n * t / nth; i < n * (t + 1) / nth; ++i) {
      std::vector<NeighbourEntry> g;
      grid.gather(x[i], H[i], [&](std::uint32_t j, std::uint8_t code) {
        const Vec3 dx = d.displacement(x[i], x[j], code);
        if (dot(dx, dx) < H[i] * H[i] && !(j == i && code == 0)) g.push_back(pack_neighbour(j, code));
      });
      std::sort(g.begin(), g.end());
      parts[t].insert(parts[t].end(), g.begin(), g.end());
      glen[i + 1] = std::uint32_t(g.size());
    }
  std::size_t total = 0;
  for (auto& p : parts) total += p.size();
  PairLists p;
  p.build(nth, parts, glen, false);
  EXPECT_EQ(glen[n], total);  // the lengths became offsets
  return {p.off, p.nb};
}

void check(int dim, bool periodic_x, std::size_t n, std::uint64_t seed) {
  const ParticleDomain d = box(dim, periodic_x);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> x(n, Vec3{0, 0, 0});
  std::vector<double> H(n);
  const double h0 = 2.2 * std::pow(1.0 / double(n), 1.0 / dim);
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < dim; ++a) x[i][a] = u(rng);
    H[i] = h0 * std::exp(std::log(2.0) * (2 * u(rng) - 1));  // supports over a factor 4
  }
  const Lists one = build(d, x, H, 1);
  const auto codes = test::all_image_codes(d);
  std::size_t entries = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<NeighbourEntry> brute;
    for (std::uint32_t j = 0; j < n; ++j)
      for (std::uint8_t code : codes) {
        if (j == i && code == 0) continue;
        const Vec3 dx = d.displacement(x[i], x[j], code);
        const double hm = std::max(H[i], H[j]);
        if (dot(dx, dx) < hm * hm) brute.push_back(pack_neighbour(j, code));
      }
    std::sort(brute.begin(), brute.end());
    const std::vector<NeighbourEntry> got(one.nb.begin() + one.off[i], one.nb.begin() + one.off[i + 1]);
    ASSERT_EQ(got, brute) << "particle " << i << ", dim " << dim;
    entries += got.size();
  }
  EXPECT_GT(entries, 4 * n);  // not trivially empty
  for (int nth : {2, 3}) {
    const Lists many = build(d, x, H, nth);
    EXPECT_EQ(many.off, one.off) << nth << " threads";
    EXPECT_EQ(many.nb, one.nb) << nth << " threads";
  }
}

TEST(PairLists, MatchBruteForce1DWithWalls) { check(1, false, 60, 1); }
TEST(PairLists, MatchBruteForce2DPeriodic) { check(2, true, 300, 2); }
TEST(PairLists, MatchBruteForce2DWithWalls) { check(2, false, 300, 3); }
TEST(PairLists, MatchBruteForce3DWithWalls) { check(3, false, 400, 4); }

}  // namespace
}  // namespace hb
