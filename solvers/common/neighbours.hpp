// Neighbour search for the particle methods (MFM/MFV, SPH): a uniform cell grid (O(N) to build; a
// query scans the cells overlapping its box) that knows the boundaries of the domain, so every
// query also returns the *images* of particles:
//   - periodic axes: copies shifted by +-L (minimum-image and beyond, whatever lies within reach);
//   - non-periodic axes (reflective, outflow, inflow walls): mirror copies about the wall, the
//     ghost particles of the wall (as SWIFT and GIZMO place mirror particles at reflecting walls);
//     the caller decides what state a mirror carries (reflected velocity, copied, or the inflow state).
// The query is gather(q, R): candidates with |x_j' - q| < R (density, gradients with one's own H;
// the pair lists of MFM and SPH, r < max(H_i, H_j), are built by the solvers from such gathers).
// Queries report candidates with a small slack; callers decide membership with displacement(),
// which is exactly antisymmetric in floating point (displacement(i, j, c) == -displacement(j, i,
// inverse(c)) bit for bit for periodic images), so a pair test r^2 < max(H_i, H_j)^2 written with it
// gives the same answer from both sides and pair lists stay symmetric, as conservation needs.
//
// Image codes: per axis a, digit c_a in base 5 of the code: 0 the particle itself, 1 shifted by +L_a,
// 2 shifted by -L_a, 3 mirrored about the low wall (x -> 2 lo - x), 4 about the high wall.
//
// Proven against brute force over all images on random sets in tests/common/neighbours_test.cpp (the
// idea of SWIFT's tests/test27cells: optimised vs brute-force interactions).
#pragma once
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "problems/scene.hpp"
#include "problems/vocabulary/vec.hpp"

namespace hb {

// The box a particle set lives in and what happens at each side.
struct ParticleDomain {
  int dim = 3;
  Vec3 lo{0, 0, 0}, hi{1, 1, 1}, L{1, 1, 1};
  std::array<bool, 3> periodic{true, true, true};
  std::array<BoundaryKind, 3> lo_kind{BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic};
  std::array<BoundaryKind, 3> hi_kind{BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic};

  static ParticleDomain from_scene(const Scene& s);
  static ParticleDomain periodic_box(int dim, const Vec3& lo, const Vec3& hi);

  // x_j' - x_i for the image `code` of particle j (see the file comment for the exactness).
  Vec3 displacement(const Vec3& xi, const Vec3& xj, std::uint8_t code) const {
    Vec3 d{0, 0, 0};
    if (code == 0) {  // the particle itself, the common case
      for (int a = 0; a < dim; ++a) d[a] = xj[a] - xi[a];
      return d;
    }
    for (int a = 0; a < dim; ++a) {
      switch (image_digit(code, a)) {
        case 0:
          d[a] = xj[a] - xi[a];
          break;
        case 1:
          d[a] = (xj[a] - xi[a]) + L[a];
          break;
        case 2:
          d[a] = (xj[a] - xi[a]) - L[a];
          break;
        case 3:
          d[a] = 2 * lo[a] - (xi[a] + xj[a]);
          break;
        default:
          d[a] = 2 * hi[a] - (xi[a] + xj[a]);
          break;
      }
    }
    return d;
  }
  // Position of the image `code` of a point x.
  Vec3 image_position(const Vec3& x, std::uint8_t code) const {
    Vec3 y = x;
    for (int a = 0; a < dim; ++a) {
      switch (image_digit(code, a)) {
        case 0:
          break;
        case 1:
          y[a] = x[a] + L[a];
          break;
        case 2:
          y[a] = x[a] - L[a];
          break;
        case 3:
          y[a] = 2 * lo[a] - x[a];
          break;
        default:
          y[a] = 2 * hi[a] - x[a];
          break;
      }
    }
    return y;
  }

  static int image_digit(std::uint8_t code, int axis) { return tables().digit[code][axis]; }
  static bool mirrored(std::uint8_t code) { return tables().mirrored[code]; }
  // The image under which particle i appears to j when j appears to i under `code` (shifts change
  // sign; mirrors are their own inverse, though a mirror pair is not one interaction seen twice).
  static std::uint8_t inverse(std::uint8_t code) { return tables().inverse[code]; }

  struct CodeTables {
    std::uint8_t digit[128][3];
    std::uint8_t inverse[128];
    bool mirrored[128];
    constexpr CodeTables() : digit{}, inverse{}, mirrored{} {
      for (int c = 0; c < 125; ++c) {
        int inv = 0, p = 1;
        bool m = false;
        for (int a = 0; a < 3; ++a, p *= 5) {
          int d = (c / p) % 5;
          digit[c][a] = std::uint8_t(d);
          m = m || d >= 3;
          if (d == 1)
            d = 2;
          else if (d == 2)
            d = 1;
          inv += d * p;
        }
        inverse[c] = std::uint8_t(inv);
        mirrored[c] = m;
      }
    }
  };
  static const CodeTables& tables() {
    static constexpr CodeTables t{};
    return t;
  }
  // Wraps x back into [lo, hi) along the periodic axes (after a drift); other axes are left alone.
  void wrap(Vec3& x) const;
  // Wraps x on periodic axes and folds a crossing of a wall back into the box (x -> 2 wall - x; the
  // velocity or momentum *v, if given, reversed at reflective walls). With fold_outflow false a
  // crossing of an outflow wall is left outside (for a solver that removes such particles).
  // Returns the number of crossings folded.
  // Inline for the test that spares the drift loops over every particle the call for all but the few
  // that crossed a side.
  int fold(Vec3& x, Vec3* v, bool fold_outflow = true) const {
    return inside(x) ? 0 : fold_outside(x, v, fold_outflow);
  }
  int fold_outside(Vec3& x, Vec3* v, bool fold_outflow) const;  // fold() of a point not inside()
  // Whether x lies in [lo, hi) along every axis: then wrap() and fold() leave it as it is.
  bool inside(const Vec3& x) const {
    bool in = true;
    for (int a = 0; a < dim; ++a) in = in && x[a] >= lo[a] && x[a] < hi[a];
    return in;
  }
};

// A neighbour entry packs a particle index and an image code: (index << 7) | code. Sorting entries
// sorts by index, then image. Up to 2^25 particles.
using NeighbourEntry = std::uint32_t;
inline NeighbourEntry pack_neighbour(std::uint32_t j, std::uint8_t code) { return (j << 7) | code; }
inline std::uint32_t neighbour_index(NeighbourEntry e) { return e >> 7; }
inline std::uint8_t neighbour_image(NeighbourEntry e) { return std::uint8_t(e & 127u); }
inline constexpr std::size_t kMaxNeighbourParticles = std::size_t(1) << 25;

// A uniform cell-linked grid (Hockney & Eastwood 1988): correct for any query radius (a large one
// scans more cells). Images: the query point is transformed, then a plain range search runs in the
// grid.
class CellGrid {
 public:
  // cell: the cell side (typically the median query radius); the grid covers the particles' bounds.
  void build(const ParticleDomain& domain, const std::vector<Vec3>& x, double cell);
  const ParticleDomain& domain() const { return dom_; }
  std::size_t bytes() const {
    return (start_.capacity() + order_.capacity() + cell_of_.capacity() + fill_.capacity()) * sizeof(std::uint32_t) +
           xs_.capacity() * sizeof(Vec3);
  }
  template <class F>
  void gather(const Vec3& q, double R, F&& f) const {
    switch (dom_.dim) {
      case 1:
        gather_dim<1, false>(q, R, f);
        break;
      case 2:
        gather_dim<2, false>(q, R, f);
        break;
      default:
        gather_dim<3, false>(q, R, f);
        break;
    }
  }
  // f(j, code, x_j, near) for every image of every particle in the cells gather() scans, in the same
  // order; near is gather()'s test. For callers that keep or drop a candidate without a branch (the
  // test fails for about half of the scanned particles, at random, so a branch on it is mispredicted
  // often); x_j is the particle's position, read from the grid's own contiguous copy.
  template <class F>
  void gather_each(const Vec3& q, double R, F&& f) const {
    switch (dom_.dim) {
      case 1:
        gather_dim<1, true>(q, R, f);
        break;
      case 2:
        gather_dim<2, true>(q, R, f);
        break;
      default:
        gather_dim<3, true>(q, R, f);
        break;
    }
  }

 private:
  template <int D, bool Each, class F>
  void gather_dim(const Vec3& q, double R, F& f) const;

  ParticleDomain dom_;
  double cell_ = 1, inv_cell_ = 1;
  Vec3 lo_{0, 0, 0}, hi_{0, 0, 0};  // particle bounds
  int n_[3] = {1, 1, 1};
  std::vector<std::uint32_t> start_;  // cell c holds slots start_[c] .. start_[c + 1]
  std::vector<std::uint32_t> order_;  // particle index of each slot
  std::vector<Vec3> xs_;              // positions by slot
  // build()'s scratch, kept between builds: a grid rebuilt every tick over every particle took fresh
  // pages for them each time
  std::vector<std::uint32_t> cell_of_, fill_;
  std::uint32_t cell_index(const Vec3& p) const;  // the cell holding p (clamped to the grid)
  static constexpr std::size_t kParallelGrid = 16384;  // fewer particles: one thread builds
};

template <int D, bool Each, class F>
void CellGrid::gather_dim(const Vec3& q, double R, F& f) const {
  if (order_.empty()) return;
  const double R2 = R * R * (1 + 1e-9);
  int ncode[3] = {1, 1, 1};
  int codes[3][3];
  double qa[3][3];
  for (int a = 0; a < 3; ++a) {
    codes[a][0] = 0;
    qa[a][0] = q[a];
  }
  for (int a = 0; a < D; ++a) {
    const int base[2] = {dom_.periodic[a] ? 1 : 3, dom_.periodic[a] ? 2 : 4};
    for (int k = 0; k < 2; ++k) {
      const int c = base[k];
      double p;
      switch (c) {
        case 1:
          p = q[a] - dom_.L[a];
          break;
        case 2:
          p = q[a] + dom_.L[a];
          break;
        case 3:
          p = 2 * dom_.lo[a] - q[a];
          break;
        default:
          p = 2 * dom_.hi[a] - q[a];
          break;
      }
      const double t = p < lo_[a] ? lo_[a] - p : (p > hi_[a] ? p - hi_[a] : 0.0);
      if (t * t < R2) {
        codes[a][ncode[a]] = c;
        qa[a][ncode[a]] = p;
        ++ncode[a];
      }
    }
  }
  static constexpr int pw[3] = {1, 5, 25};
  for (int i2 = 0; i2 < ncode[2]; ++i2)
    for (int i1 = 0; i1 < ncode[1]; ++i1)
      for (int i0 = 0; i0 < ncode[0]; ++i0) {
        const double p[3] = {qa[0][i0], qa[1][i1], qa[2][i2]};
        const std::uint8_t code = std::uint8_t(codes[0][i0] * pw[0] + codes[1][i1] * pw[1] + codes[2][i2] * pw[2]);
        int c0[3] = {0, 0, 0}, c1[3] = {0, 0, 0};
        bool empty = false;
        for (int a = 0; a < D; ++a) {
          const double l = (p[a] - R - lo_[a]) * inv_cell_, h = (p[a] + R - lo_[a]) * inv_cell_;
          if (h < 0 || l >= n_[a]) {
            empty = true;
            break;
          }
          c0[a] = l < 0 ? 0 : int(l);
          c1[a] = h >= n_[a] ? n_[a] - 1 : int(h);
        }
        if (empty) continue;
        for (int k = c0[2]; k <= c1[2]; ++k)
          for (int j = c0[1]; j <= c1[1]; ++j) {
            const std::size_t row = std::size_t(n_[0]) * (std::size_t(j) + std::size_t(n_[1]) * std::size_t(k));
            const std::uint32_t b = start_[row + std::size_t(c0[0])], e = start_[row + std::size_t(c1[0]) + 1];
            for (std::uint32_t s = b; s < e; ++s) {
              double r2 = 0;
              for (int a = 0; a < D; ++a) {
                const double t = xs_[s][a] - p[a];
                r2 += t * t;
              }
              if constexpr (Each)
                f(order_[s], code, xs_[s], r2 < R2);
              else if (r2 < R2)
                f(order_[s], code);
            }
          }
      }
}

}  // namespace hb
