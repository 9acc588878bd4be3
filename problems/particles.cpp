// Equal-mass particle initial conditions (ic_builders.hpp: build_particles).
//
// Count and mass. N = nx * ny * nz of scene.grid_shape() (1D: N = n): the same count as the cells
// (DESIGN.md "cells = particles"). Every particle has m = M / N, M = integral of rho dV by quadrature
// on a fine grid of 8^d (2D), 4^d (3D) or 64 (1D) cells per element (at most 2^21 cells): 2-point
// Gauss-Legendre per axis for smooth() ICs; otherwise the midpoint rule, and a cell whose centre
// density differs by > 1% from a neighbour's is sub-sampled (32 / 8^2 / 4^3 points). Carved sets (below) keep m = M / N
// for their spacing, and their count differs from N by what the clipping at region boundaries gives (glass: < 1%); the
// particle mass is then M / N_actual, so the total is M exactly.
//
// 1D: x_i = F^-1((i + 1/2) / N), F the normalised cumulative mass (sod at n = 320: 256 left, 64 right);
// with "particles": "lattice", N equally spaced particles of mass rho(x_i) L / N instead.
//
// 2D/3D, three cases, decided from the fine-grid density:
//  (a) uniform, weak (max/min <= 1.1: sound waves, cold flow) or smooth along one axis
//      (InitialCondition::stretch_axis() >= 0 and smooth(): McNally's KHI, Rayleigh-Taylor): a uniform
//      set in the box moved by a density map: along the stretch axis x_a -> F_a^-1 of the 1D cumulative
//      (a stretched glass/lattice; other coordinates unchanged), otherwise the Knothe-Rosenblatt map of
//      the fine-grid masses (x by the x-marginal, y by the fine column's conditional, z by the fine
//      pencil's): exact in density, and a 1e-6 wave is encoded in the positions.
//  (b) piecewise constant (<= 8 distinct values) with contrast > 1.1 (blob, square, 2D shock tubes):
//      "carved" sets: each density level gets its own uniform glass or lattice of spacing
//      (m / rho_k)^(1/d), built over that level's bounding box and kept where the IC has that density
//      (as Agertz et al. 2007 cut their cloud from a denser glass). Mapping would shear the set, and
//      relaxing across a jump drains particles from the dense side (measured: -2 to -8% of the blob's
//      cloud), thinning/rejection would add Poisson noise. Interfaces are left as cut.
//  (c) smooth multi-D with contrast > 1.1 (Yee vortex): (a)'s mapped glass, then 20 relaxation sweeps
//      in physical space toward the IC's density (weak uniform repulsion b = 0.2) to undo the shear.
// Options (scene.particle_lattice):
//  - "glass" (default): exactly the wanted number of seeded random points, one per cell of a grid
//    (stratified: no large-scale Poisson noise; surplus cells evenly spread stay empty), relaxed
//    (below; 30 sweeps in 2D, 20 in 3D) into a uniform glass in the box (or the level's region).
//  - "equal_volume" (any dimension; "lattice" in 1D): the cell-centred lattice of the mesh with
//    unequal masses rho(x_i) V, not moved by the density (the only option that is not equal-mass);
//  - "lattice" | "square" | "cubic": cell-centred square/cubic lattice (exactly N points in case (a));
//    "hex" (2D hexagonal) / "fcc" (3D face-centred cubic): close packed, counts per axis rounded to fit
//    the periodic box, so N is only approximately kept. Carved lattices are fitted to the whole box, so
//    a level region holds a whole number of lattice planes (the dense square's count can be off by a
//    layer: a few per cent).
// Relaxation: support H_i = (n_ngb V_i / omega_d)^(1/d) (n_ngb 20 in 2D, 32 in 3D, cubic spline) with
// target volume V_i = m / rho_t(x_i); psi_i = sum_j V_j W(r_ij, H_i) (the Shepard sum of the target
// volumes: 1 when every particle fills its target volume); displacement
// dx_i = -alpha s_i^2 sum_j V_j (psi_i - 1 + psi_j - 1 + 2 b) grad_i W(r_ij, H_i), s_i = V_i^(1/d),
// capped at 0.2 s_i; b = 1 for glasses (the uniform repulsion that orders them). One neighbour sweep
// per iteration (the displacement uses the previous sweep's psi); Jacobi updates, so the result does
// not depend on the thread count. Periodic axes see periodic images, the others mirror images (no
// pile-up at walls); positions stay in the box ([lo, hi) on periodic axes, [lo, hi] otherwise).
// Neighbours from a cell-linked list: O(N) per sweep.
// Deterministic given scene.seed: std::mt19937_64, doubles from its top 53 bits.
#include <algorithm>
#include <array>
#include <cmath>
#include <climits>
#include <cstdint>
#include <functional>
#include <numeric>
#include <random>
#include <string>
#include <vector>
#include <cstdlib>

#include "problems/ic_builders.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

constexpr double kPi = 3.14159265358979323846;

double uniform01(std::mt19937_64& g) { return double(g() >> 11) * 0x1.0p-53; }

struct Geometry {
  int dim = 1;
  Vec3 lo{0, 0, 0}, hi{0, 0, 0}, L{1, 1, 1};
  std::array<bool, 3> periodic{true, true, true};
  double volume() const {
    double v = 1;
    for (int a = 0; a < dim; ++a) v *= L[a];
    return v;
  }
};

Geometry geometry(const Scene& s) {
  Geometry g;
  g.dim = s.dim;
  for (int a = 0; a < s.dim; ++a) {
    g.lo[a] = s.box.lo[a];
    g.hi[a] = s.box.hi[a];
    g.L[a] = s.box.length(a);
    g.periodic[a] = s.boundary[a].periodic();
  }
  return g;
}

// Keeps x inside the box: periodic axes wrapped into [lo, hi), the others reflected and clamped.
void confine(Vec3& x, const Geometry& g) {
  for (int a = 0; a < g.dim; ++a) {
    double& c = x[a];
    if (g.periodic[a]) {
      if (c < g.lo[a] || c >= g.hi[a]) {
        double y = std::fmod(c - g.lo[a], g.L[a]);
        if (y < 0) y += g.L[a];
        c = g.lo[a] + y;
        if (c >= g.hi[a]) c = g.lo[a];
      }
    } else {
      if (c < g.lo[a]) c = 2 * g.lo[a] - c;
      if (c > g.hi[a]) c = 2 * g.hi[a] - c;
      c = std::clamp(c, g.lo[a], g.hi[a]);
    }
  }
}

// ------------------------------------------------------------------ cubic spline kernel, support H

double sigma(int dim) { return dim == 1 ? 4.0 / 3.0 : dim == 2 ? 40.0 / (7.0 * kPi) : 8.0 / kPi; }
double omega(int dim) { return dim == 1 ? 2.0 : dim == 2 ? kPi : 4.0 * kPi / 3.0; }
double w_shape(double q) {
  if (q >= 1) return 0;
  if (q <= 0.5) return 1 - 6 * q * q + 6 * q * q * q;
  const double t = 1 - q;
  return 2 * t * t * t;
}
double dw_shape(double q) {  // d w / d q
  if (q >= 1) return 0;
  if (q <= 0.5) return -12 * q + 18 * q * q;
  const double t = 1 - q;
  return -6 * t * t;
}
// The repulsion of the relaxation: d w / d q, held at its extreme value -2 inside q < 1/3 (Thomas &
// Couchman 1992), so close pairs separate (the spline's own gradient vanishes at r = 0).
double dw_repulsive(double q) { return q < 1.0 / 3.0 ? -2.0 : dw_shape(q); }

// ------------------------------------------------------------------ density on a fine grid

// Masses of the cells of a fine grid over the box (or along one axis), their total, and the
// Knothe-Rosenblatt map built from them.
class DensityModel {
 public:
  // axis < 0: full dim-dimensional grid; axis >= 0: 1D along `axis` (profile depends on it only).
  DensityModel(const Scene& s, const Geometry& g, int axis, std::size_t budget) : g_(g), axis_(axis) {
    const auto& ic = *s.initial;
    const auto shape = s.grid_shape();
    const int d = axis >= 0 ? 1 : g.dim;
    if (axis >= 0) {
      K_ = {1, 1, 1};
      K_[0] = int(std::clamp<std::size_t>(std::size_t(64) * std::max(1, shape[axis]), 4096, budget));
    } else {
      double cells = 1;
      for (int a = 0; a < d; ++a) cells *= shape[a];
      const double fmax = d == 1 ? 64 : d == 2 ? 8 : 4;
      const double f = std::min(fmax, std::pow(double(budget) / cells, 1.0 / d));  // < 1 only beyond 2^21 elements
      K_ = {1, 1, 1};
      for (int a = 0; a < d; ++a) K_[a] = std::max(1, int(std::lround(f * shape[a])));
      if (d == 1) K_[0] = std::max(K_[0], 4096);
    }
    const int Kx = K_[0], Ky = K_[1], Kz = K_[2];
    const std::size_t ncell = std::size_t(Kx) * Ky * Kz;
    // axes of the fine grid in physical space
    std::array<int, 3> phys{0, 1, 2};
    if (axis >= 0) phys = {axis, -1, -1};
    for (int a = 0; a < d; ++a) h_[a] = g.L[phys[a]] / K_[a];
    Vec3 centre{0, 0, 0};
    for (int a = 0; a < g.dim; ++a) centre[a] = 0.5 * (g.lo[a] + g.hi[a]);
    auto point = [&](double fx, double fy, double fz) {  // fine-grid coordinates -> physical point
      Vec3 x = centre;
      const double f[3] = {fx, fy, fz};
      for (int a = 0; a < d; ++a) x[phys[a]] = g.lo[phys[a]] + f[a] * h_[a];
      return x;
    };
    // centre values
    std::vector<double> c(ncell);
#pragma omp parallel for schedule(static)
    for (long long idx = 0; idx < (long long)ncell; ++idx) {
      const int i = int(idx % Kx), j = int((idx / Kx) % Ky), k = int(idx / (std::size_t(Kx) * Ky));
      c[idx] = ic.at(point(i + 0.5, j + 0.5, k + 0.5)).rho;
    }
    // levels and contrast
    rho_min_ = rho_max_ = c[0];
    for (double v : c) {
      rho_min_ = std::min(rho_min_, v);
      rho_max_ = std::max(rho_max_, v);
      if (levels_.size() <= kMaxLevels && std::find(levels_.begin(), levels_.end(), v) == levels_.end())
        levels_.push_back(v);
    }
    if (!(rho_min_ > 0) || !std::isfinite(rho_max_))
      throw ConfigError(s.file, "initial",
                        "a positive, finite density everywhere in the box (found rho = " +
                            std::to_string(rho_min_ > 0 ? rho_max_ : rho_min_) + ")");
    std::sort(levels_.begin(), levels_.end());
    if (piecewise_constant()) {  // bounding box of each level's fine cells, grown by one fine cell
      const std::size_t nl = levels_.size();
      std::vector<std::array<int, 3>> blo(nl, {INT32_MAX, INT32_MAX, INT32_MAX}), bhi(nl, {-1, -1, -1});
      for (std::size_t idx = 0; idx < ncell; ++idx) {
        const std::size_t l = std::size_t(std::lower_bound(levels_.begin(), levels_.end(), c[idx]) - levels_.begin());
        const int ijk[3] = {int(idx % Kx), int((idx / Kx) % Ky), int(idx / (std::size_t(Kx) * Ky))};
        for (int a = 0; a < 3; ++a) {
          blo[l][a] = std::min(blo[l][a], ijk[a]);
          bhi[l][a] = std::max(bhi[l][a], ijk[a]);
        }
      }
      level_lo_.assign(nl, g.lo);
      level_hi_.assign(nl, g.hi);
      for (std::size_t l = 0; l < nl; ++l)
        for (int a = 0; a < d; ++a) {
          const int ax = phys[a];
          level_lo_[l][ax] = std::max(g.lo[ax], g.lo[ax] + (blo[l][a] - 1) * h_[a]);
          level_hi_[l][ax] = std::min(g.hi[ax], g.lo[ax] + (bhi[l][a] + 2) * h_[a]);
        }
    }
    // masses: midpoint rule; a cell whose centre value differs by > 1% from a face neighbour's is
    // sub-sampled (s^d midpoints), which puts a jump into the right cell to 1/s of its width.
    const int sub = d == 1 ? 32 : d == 2 ? 8 : 4;
    const bool smooth = ic.smooth();
    const double vcell = h_[0] * (d > 1 ? h_[1] : 1) * (d > 2 ? h_[2] : 1);
    mass_.resize(ncell);
#pragma omp parallel for schedule(static)
    for (long long idx = 0; idx < (long long)ncell; ++idx) {
      const int ijk[3] = {int(idx % Kx), int((idx / Kx) % Ky), int(idx / (std::size_t(Kx) * Ky))};
      const long long stride[3] = {1, Kx, (long long)Kx * Ky};
      if (smooth) {  // 2-point Gauss-Legendre per axis: 4th order
        constexpr double gl[2] = {0.5 - 0.28867513459481287, 0.5 + 0.28867513459481287};
        const int ny = d > 1 ? 2 : 1, nz = d > 2 ? 2 : 1;
        double sum = 0;
        for (int kk = 0; kk < nz; ++kk)
          for (int jj = 0; jj < ny; ++jj)
            for (int ii = 0; ii < 2; ++ii)
              sum +=
                  ic.at(point(ijk[0] + gl[ii], ijk[1] + (d > 1 ? gl[jj] : 0.5), ijk[2] + (d > 2 ? gl[kk] : 0.5))).rho;
        mass_[idx] = sum / double(2 * ny * nz) * vcell;
        continue;
      }
      const double v = c[idx];
      bool rough = false;
      for (int a = 0; a < d && !rough; ++a) {
        if (ijk[a] > 0 && std::abs(c[idx - stride[a]] - v) > 1e-2 * std::min(v, c[idx - stride[a]])) rough = true;
        if (ijk[a] + 1 < K_[a] && std::abs(c[idx + stride[a]] - v) > 1e-2 * std::min(v, c[idx + stride[a]]))
          rough = true;
      }
      if (!rough) {
        mass_[idx] = v * vcell;
        continue;
      }
      const int sy = d > 1 ? sub : 1, sz = d > 2 ? sub : 1;
      double sum = 0;
      for (int kk = 0; kk < sz; ++kk)
        for (int jj = 0; jj < sy; ++jj)
          for (int ii = 0; ii < sub; ++ii)
            sum += ic.at(point(ijk[0] + (ii + 0.5) / sub, ijk[1] + (d > 1 ? (jj + 0.5) / sub : 0.5),
                               ijk[2] + (d > 2 ? (kk + 0.5) / sub : 0.5)))
                       .rho;
      mass_[idx] = sum / (double(sub) * sy * sz) * vcell;
    }
    long double total = 0;
    for (double m : mass_) total += m;
    // a 1D model along an axis of a multi-D box: the mass of the whole box
    double cross = 1;
    if (axis >= 0)
      for (int a = 0; a < g.dim; ++a)
        if (a != axis) cross *= g.L[a];
    total_ = double(total) * cross;
    if (rho_max_ > rho_min_) build_cumulatives(d);  // a uniform density needs no map
  }

  double total_mass() const { return total_; }
  double contrast() const { return rho_max_ / rho_min_; }
  // Piecewise constant: at most kMaxLevels distinct values at the fine-cell centres.
  bool piecewise_constant() const { return levels_.size() <= kMaxLevels; }
  const std::vector<double>& levels() const { return levels_; }
  // Region of level l (piecewise-constant ICs): a box containing every point of that density.
  const Vec3& level_lo(std::size_t l) const { return level_lo_[l]; }
  const Vec3& level_hi(std::size_t l) const { return level_hi_[l]; }
  // The level nearest to rho (in log rho; exact for a piecewise-constant IC).
  std::size_t level_of(double rho) const {
    std::size_t best = 0;
    for (std::size_t l = 1; l < levels_.size(); ++l)
      if (std::abs(std::log(rho / levels_[l])) < std::abs(std::log(rho / levels_[best]))) best = l;
    return best;
  }

  // Uniform point (in the box) -> point of the IC's density. Keeps the faces of the box.
  Vec3 map(const Vec3& x) const {
    Vec3 y = x;
    if (cum_x_.empty()) return y;  // uniform
    if (axis_ >= 0) {
      const double u = (x[axis_] - g_.lo[axis_]) / g_.L[axis_];
      y[axis_] = g_.lo[axis_] + h_[0] * invert(cum_x_.data(), K_[0], u);
      return y;
    }
    const int d = g_.dim;
    double u[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) u[a] = std::clamp((x[a] - g_.lo[a]) / g_.L[a], 0.0, 1.0);
    const double fx = invert(cum_x_.data(), K_[0], u[0]);
    y[0] = g_.lo[0] + h_[0] * fx;
    if (d == 1) return y;
    const int i = std::min(K_[0] - 1, int(fx));
    const double fy = invert(cum_y_.data() + std::size_t(i) * (K_[1] + 1), K_[1], u[1]);
    y[1] = g_.lo[1] + h_[1] * fy;
    if (d == 2) return y;
    const int j = std::min(K_[1] - 1, int(fy));
    const double fz = invert(cum_z_.data() + (std::size_t(i) + std::size_t(K_[0]) * j) * (K_[2] + 1), K_[2], u[2]);
    y[2] = g_.lo[2] + h_[2] * fz;
    return y;
  }

 private:
  static constexpr std::size_t kMaxLevels = 8;

  // c[0..K] ascending cumulative, normalised to c[K] = 1; returns the fine-grid coordinate in [0, K].
  static double invert(const double* c, int K, double u) {
    if (u <= 0) return 0;
    if (u >= 1) return K;
    const double* it = std::upper_bound(c, c + K + 1, u);
    int i = int(it - c) - 1;
    i = std::clamp(i, 0, K - 1);
    const double dm = c[i + 1] - c[i];
    const double f = dm > 0 ? (u - c[i]) / dm : 0.5;
    return i + std::clamp(f, 0.0, 1.0);
  }
  static void cumulate(const double* m, std::size_t stride, int K, double* out) {
    long double s = 0;
    out[0] = 0;
    for (int i = 0; i < K; ++i) {
      s += m[std::size_t(i) * stride];
      out[i + 1] = double(s);
    }
    const double tot = out[K];
    for (int i = 1; i <= K; ++i) out[i] = tot > 0 ? out[i] / tot : double(i) / K;
    out[K] = 1;
  }
  void build_cumulatives(int d) {
    const int Kx = K_[0], Ky = K_[1], Kz = K_[2];
    // marginal along x
    std::vector<double> mx(Kx, 0.0);
    for (std::size_t idx = 0; idx < mass_.size(); ++idx) mx[idx % Kx] += mass_[idx];
    cum_x_.resize(Kx + 1);
    cumulate(mx.data(), 1, Kx, cum_x_.data());
    if (d == 1) return;
    // y given the x-column i
    std::vector<double> mxy(std::size_t(Kx) * Ky, 0.0);  // index i + Kx*j
    for (std::size_t idx = 0; idx < mass_.size(); ++idx) mxy[idx % (std::size_t(Kx) * Ky)] += mass_[idx];
    cum_y_.resize(std::size_t(Kx) * (Ky + 1));
    for (int i = 0; i < Kx; ++i) cumulate(mxy.data() + i, Kx, Ky, cum_y_.data() + std::size_t(i) * (Ky + 1));
    if (d == 2) return;
    cum_z_.resize(std::size_t(Kx) * Ky * (Kz + 1));
    for (int j = 0; j < Ky; ++j)
      for (int i = 0; i < Kx; ++i)
        cumulate(mass_.data() + i + std::size_t(Kx) * j, std::size_t(Kx) * Ky, Kz,
                 cum_z_.data() + (std::size_t(i) + std::size_t(Kx) * j) * (Kz + 1));
  }

  Geometry g_;
  int axis_;
  std::array<int, 3> K_{1, 1, 1};
  Vec3 h_{1, 1, 1};
  std::vector<double> mass_;
  std::vector<double> cum_x_, cum_y_, cum_z_;
  std::vector<double> levels_;
  std::vector<Vec3> level_lo_, level_hi_;
  double total_ = 0, rho_min_ = 0, rho_max_ = 0;
};

// ------------------------------------------------------------------ relaxation

struct RelaxParams {
  int iterations = 30;
  double n_ngb = 0;       // neighbours within the support (0: default of the dimension)
  double alpha = 0.25;    // step, in units of (local mean spacing)^2
  double max_step = 0.2;  // cap, in local mean spacings
  double background = 1;  // b in (psi_i - 1) + (psi_j - 1) + 2 b: the uniform repulsion that makes a glass
};

double default_ngb(int dim) { return dim == 1 ? 5 : dim == 2 ? 20 : 32; }

// Cell-linked list over the box extended by a margin, with periodic or mirror images in the margin.
class NeighbourGrid {
 public:
  struct Point {
    Vec3 x;
    double V, H, psi;
  };

  void build(const std::vector<Vec3>& x, const std::vector<double>& V, const std::vector<double>& H,
             const std::vector<double>& psi, const Geometry& g, double margin, double cell) {
    dim_ = g.dim;
    pts_.clear();
    pts_.reserve(x.size() + x.size() / 4);
    for (std::size_t i = 0; i < x.size(); ++i) pts_.push_back({x[i], V[i], H[i], psi[i]});
    // images, axis by axis (so corners and edges are covered)
    for (int a = 0; a < g.dim; ++a) {
      const std::size_t n = pts_.size();
      for (std::size_t p = 0; p < n; ++p) {
        const Point q = pts_[p];
        if (q.x[a] < g.lo[a] + margin) {
          Point r = q;
          r.x[a] = g.periodic[a] ? q.x[a] + g.L[a] : 2 * g.lo[a] - q.x[a];
          pts_.push_back(r);
        }
        if (q.x[a] > g.hi[a] - margin) {
          Point r = q;
          r.x[a] = g.periodic[a] ? q.x[a] - g.L[a] : 2 * g.hi[a] - q.x[a];
          pts_.push_back(r);
        }
      }
    }
    cell_ = cell;
    for (int a = 0; a < 3; ++a) {
      if (a < g.dim) {
        o_[a] = g.lo[a] - margin;
        n_[a] = std::max(1, int(std::ceil((g.L[a] + 2 * margin) / cell)));
      } else {
        o_[a] = 0;
        n_[a] = 1;
      }
    }
    const std::size_t ncell = std::size_t(n_[0]) * n_[1] * n_[2];
    start_.assign(ncell + 1, 0);
    std::vector<std::uint32_t> key(pts_.size());
    for (std::size_t p = 0; p < pts_.size(); ++p) {
      key[p] = std::uint32_t(cell_index(pts_[p].x));
      ++start_[key[p] + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
    sorted_.resize(pts_.size());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t p = 0; p < pts_.size(); ++p) sorted_[fill[key[p]]++] = pts_[p];
  }

  // Calls f(point) for every point within distance `radius` of x (a superset: whole cells).
  template <class F>
  void for_each_near(const Vec3& x, double radius, F&& f) const {
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      if (a < dim_) {
        lo[a] = std::max(0, int(std::floor((x[a] - radius - o_[a]) / cell_)));
        hi[a] = std::min(n_[a] - 1, int(std::floor((x[a] + radius - o_[a]) / cell_)));
      } else {
        lo[a] = hi[a] = 0;
      }
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j) {
        const std::size_t row = std::size_t(n_[0]) * (j + std::size_t(n_[1]) * k);
        const std::uint32_t b = start_[row + lo[0]], e = start_[row + hi[0] + 1];
        for (std::uint32_t p = b; p < e; ++p) f(sorted_[p]);
      }
  }

 private:
  std::size_t cell_index(const Vec3& x) const {
    std::size_t idx = 0, mul = 1;
    for (int a = 0; a < 3; ++a) {
      const int c = std::clamp(int(std::floor((x[a] - o_[a]) / cell_)), 0, n_[a] - 1);
      idx += mul * std::size_t(c);
      mul *= std::size_t(n_[a]);
    }
    return idx;
  }
  int dim_ = 1;
  double cell_ = 1;
  Vec3 o_{0, 0, 0};
  int n_[3] = {1, 1, 1};
  std::vector<Point> pts_, sorted_;
  std::vector<std::uint32_t> start_;
};

// Moves x toward uniform psi (see the file comment). rho_t: target density; nullptr = uniform M/V.
// One neighbour sweep per iteration: the displacement uses the psi of the previous sweep (the first
// iteration computes psi alone), which halves the cost and changes nothing at convergence.
void relax(std::vector<Vec3>& x, const Geometry& g, double m, const std::function<double(const Vec3&)>* rho_t,
           const RelaxParams& prm) {
  const std::size_t N = x.size();
  if (N < 2 || prm.iterations <= 0) return;
  const int d = g.dim;
  const double n_ngb = prm.n_ngb > 0 ? prm.n_ngb : default_ngb(d);
  const double sig = sigma(d), rho_uniform = m * double(N) / g.volume();
  double Lmin = g.L[0];
  for (int a = 1; a < d; ++a) Lmin = std::min(Lmin, g.L[a]);
  const double H_cap = 0.45 * Lmin;
  std::vector<double> V(N), H(N), psi(N, 1.0), psi_new(N);
  std::vector<Vec3> dx(N);
  NeighbourGrid grid;
  for (int it = 0; it <= prm.iterations; ++it) {
    const bool move = it > 0;  // sweep 0 only measures psi
    double Hmin = H_cap, Hmax = 0;
    for (std::size_t i = 0; i < N; ++i) {
      const double rho = rho_t ? (*rho_t)(x[i]) : rho_uniform;
      V[i] = m / rho;
      H[i] = std::min(H_cap, std::pow(n_ngb * V[i] / omega(d), 1.0 / d));
      Hmin = std::min(Hmin, H[i]);
      Hmax = std::max(Hmax, H[i]);
    }
    // cells of half the smallest support, but not many more than there are points
    double cell = 0.5 * Hmin;
    {
      double ext = 1;
      for (int a = 0; a < d; ++a) ext *= g.L[a] + 2 * Hmax;
      cell = std::max(cell, std::pow(ext / (4.0 * double(N)), 1.0 / d));
    }
    grid.build(x, V, H, psi, g, Hmax, cell);
    const double step = prm.alpha;
    const double bg2 = 2 * (1 - prm.background);
#pragma omp parallel for schedule(static)
    for (long long ii = 0; ii < (long long)N; ++ii) {
      const std::size_t i = std::size_t(ii);
      const double Hi = H[i], inv_i = 1.0 / Hi, H2 = Hi * Hi, psi_i = psi[i];  // gather: support H_i
      const Vec3 xi = x[i];
      double s = 0;
      Vec3 acc{0, 0, 0};
      grid.for_each_near(xi, Hi, [&](const NeighbourGrid::Point& p) {
        const Vec3 r = xi - p.x;
        const double r2 = dot(r, r);
        if (r2 >= H2) return;
        s += p.V * w_shape(std::sqrt(r2) * inv_i);  // psi_i = sum_j V_j W(r_ij, H_i)
        if (!move || r2 <= 1e-24 * H2) return;
        const double rr = std::sqrt(r2);
        const double f = -p.V * (psi_i + p.psi - bg2) * dw_repulsive(rr * inv_i) / rr;  // dw < 0: repulsive
        acc = acc + f * r;
      });
      psi_new[i] = s * sig * std::pow(inv_i, d);
      if (!move) continue;
      const double s_i = std::pow(V[i], 1.0 / d), cap = prm.max_step * s_i;
      Vec3 disp = (step * s_i * s_i * sig * std::pow(inv_i, d + 1)) * acc;
      const double len = norm(disp);
      if (len > cap) disp = (cap / len) * disp;
      dx[i] = disp;
    }
    psi.swap(psi_new);
    if (!move) continue;
    for (std::size_t i = 0; i < N; ++i) {
      x[i] = x[i] + dx[i];
      confine(x[i], g);
    }
  }
}

// ------------------------------------------------------------------ uniform point sets

// Exactly `count` seeded random points, `per_cell` in each cell of a c[0] x c[1] x c[2] grid over the
// region (stratified: the count in any union of cells is exact, so there is no large-scale Poisson
// noise; several points per cell so that the relaxed set keeps no memory of the grid). The surplus
// of prod c * per_cell over count is taken from cells evenly spread in index order.
std::vector<Vec3> stratified_random(const Geometry& g, std::size_t count, std::uint64_t seed, int per_cell) {
  std::array<int, 3> c{1, 1, 1};
  const double per = std::pow(g.volume() * per_cell / double(count), 1.0 / g.dim);  // cell side
  std::size_t cells = 1;
  for (int a = 0; a < g.dim; ++a) {
    c[a] = std::max(1, int(std::ceil(g.L[a] / per - 1e-9)));
    cells *= std::size_t(c[a]);
  }
  while (cells * per_cell < count) {  // rounding: grow the axis with the largest cells
    int best = 0;
    for (int a = 1; a < g.dim; ++a)
      if (g.L[a] / c[a] > g.L[best] / c[best]) best = a;
    cells = cells / std::size_t(c[best]) * std::size_t(c[best] + 1);
    ++c[best];
  }
  const std::size_t slots = cells * std::size_t(per_cell), skip = slots - count;
  std::mt19937_64 rng(seed);
  std::vector<Vec3> x;
  x.reserve(count);
  std::size_t slot = 0, next_skip = 0;
  for (int k = 0; k < c[2]; ++k)
    for (int j = 0; j < c[1]; ++j)
      for (int i = 0; i < c[0]; ++i)
        for (int q = 0; q < per_cell; ++q, ++slot) {
          const int ijk[3] = {i, j, k};
          Vec3 p{0, 0, 0};
          for (int a = 0; a < g.dim; ++a) p[a] = g.lo[a] + (ijk[a] + uniform01(rng)) * g.L[a] / c[a];
          if (next_skip < skip && slot == std::size_t((double(next_skip) + 0.5) * double(slots) / double(skip))) {
            ++next_skip;
            continue;
          }
          confine(p, g);
          x.push_back(p);
        }
  return x;
}

// A relaxed uniform glass of exactly `count` points in the region g.
std::vector<Vec3> uniform_glass(const Geometry& g, std::size_t count, std::uint64_t seed) {
  auto x = stratified_random(g, count, seed, g.dim == 2 ? 4 : 8);
  RelaxParams prm;
  prm.iterations = g.dim == 2 ? 30 : 20;  // 3D: 20 keeps 64^3 within seconds
  prm.alpha = g.dim == 2 ? 0.3 : 0.25;    // about half the step at which the iteration oscillates
  relax(x, g, 1.0, nullptr, prm);
  return x;
}

enum class LatticeKind { cubic, hex, fcc };

// The points of a uniform lattice of mean spacing `spacing` fitted to the whole box g (per-axis
// counts rounded so that periodic images match), restricted to the region [blo, bhi].
std::vector<Vec3> lattice_points(const Geometry& g, LatticeKind kind, double spacing, const Vec3& blo,
                                 const Vec3& bhi) {
  std::vector<Vec3> x;
  const int d = g.dim;
  auto inside = [&](const Vec3& p) {
    for (int a = 0; a < d; ++a)
      if (p[a] < blo[a] || p[a] > bhi[a]) return false;
    return true;
  };
  // index range [lo, hi] of cells of width w (origin g.lo) that can hold points in [blo, bhi]
  auto range = [&](int a, double w, int n, int& lo, int& hi) {
    lo = std::max(0, int(std::floor((blo[a] - g.lo[a]) / w)) - 1);
    hi = std::min(n - 1, int(std::ceil((bhi[a] - g.lo[a]) / w)) + 1);
  };
  if (kind == LatticeKind::cubic || d == 1) {
    int c[3] = {1, 1, 1}, lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) {
      c[a] = std::max(1, int(std::lround(g.L[a] / spacing)));
      range(a, g.L[a] / c[a], c[a], lo[a], hi[a]);
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i) {
          const int ijk[3] = {i, j, k};
          Vec3 p{0, 0, 0};
          for (int a = 0; a < d; ++a) p[a] = g.lo[a] + (ijk[a] + 0.5) * g.L[a] / c[a];
          if (inside(p)) x.push_back(p);
        }
    return x;
  }
  if (kind == LatticeKind::hex) {
    // rows along x at distance a sqrt(3)/2, alternate rows shifted by a/2; an even number of rows
    // (periodic in y); area per point a^2 sqrt(3)/2 = spacing^2
    const double a = spacing * std::sqrt(2 / std::sqrt(3.0));
    const int cx = std::max(1, int(std::lround(g.L[0] / a)));
    const int ry = std::max(2, 2 * int(std::lround(g.L[1] / (a * std::sqrt(3.0)))));  // nearest even
    int i0, i1, j0, j1;
    range(0, g.L[0] / cx, cx, i0, i1);
    range(1, g.L[1] / ry, ry, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Vec3 p{g.lo[0] + (i + 0.25 + 0.5 * (j % 2)) * g.L[0] / cx, g.lo[1] + (j + 0.5) * g.L[1] / ry, 0};
        if (inside(p)) x.push_back(p);
      }
    return x;
  }
  // fcc: conventional cubic cells of side b holding 4 points, b^3 = 4 spacing^3
  const double b = std::cbrt(4.0) * spacing;
  int c[3], lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    c[a] = std::max(1, int(std::lround(g.L[a] / b)));
    range(a, g.L[a] / c[a], c[a], lo[a], hi[a]);
  }
  static const double basis[4][3] = {{0.25, 0.25, 0.25}, {0.75, 0.75, 0.25}, {0.75, 0.25, 0.75}, {0.25, 0.75, 0.75}};
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i)
        for (const auto& bb : basis) {
          const Vec3 p{g.lo[0] + (i + bb[0]) * g.L[0] / c[0], g.lo[1] + (j + bb[1]) * g.L[1] / c[1],
                       g.lo[2] + (k + bb[2]) * g.L[2] / c[2]};
          if (inside(p)) x.push_back(p);
        }
  return x;
}

// ------------------------------------------------------------------ 1D

std::vector<Vec3> positions_1d(const Scene& s, const Geometry& g, std::size_t N, double* total_mass) {
  DensityModel dm(s, g, -1, std::size_t(1) << 22);
  *total_mass = dm.total_mass();
  std::vector<Vec3> x(N);
  for (std::size_t i = 0; i < N; ++i) {
    Vec3 u{g.lo[0] + (double(i) + 0.5) / double(N) * g.L[0], 0, 0};
    x[i] = dm.map(u);
    confine(x[i], g);
  }
  return x;
}

}  // namespace

ElementSet build_particles(const Scene& scene) {
  if (!scene.initial) throw ConfigError(scene.file, "initial", "an initial condition");
  if (scene.dim < 1 || scene.dim > 3) throw ConfigError(scene.file, "dimension", "1, 2 or 3");
  const Geometry g = geometry(scene);
  const auto shape = scene.grid_shape();
  std::size_t N = 1;
  for (int a = 0; a < scene.dim; ++a) {
    if (shape[a] < 1) throw ConfigError(scene.file, "n", "at least one element per axis");
    N *= std::size_t(shape[a]);
  }
  const auto& ic = *scene.initial;
  std::vector<Vec3> x;
  double M = 0;

  if ((scene.dim == 1 && scene.particle_lattice != "glass") || scene.particle_lattice == "equal_volume") {
    // Equal volumes instead of equal masses: the cell-centred lattice of the mesh (shape), particle i
    // of mass rho(x_i) V, V = box volume / N. In 1D ("lattice"): resolves a low-density side that
    // equal masses leave nearly empty (Leblanc's 1e-3 gas: at N = 450 equal masses put 0.9 particles
    // there). In 2D/3D ("equal_volume"): a square/cubic lattice stays isotropic where the density
    // varies, where a lattice stretched to equal masses has rows closer than columns on the dense side
    // and farther on the light one (hydrostatic_box: 0.58 to 2 times the column spacing), and that
    // anisotropy alone drives standing waves of 3e-3 c_s.
    std::array<double, 3> d{1, 1, 1};
    double V = 1;
    for (int a = 0; a < scene.dim; ++a) {
      d[a] = g.L[a] / double(shape[a]);
      V *= d[a];
    }
    const std::size_t nx = std::size_t(shape[0]), ny = scene.dim > 1 ? std::size_t(shape[1]) : 1;
    ElementSet e;
    for (std::size_t i = 0; i < N; ++i) {
      const std::size_t idx[3] = {i % nx, (i / nx) % ny, i / (nx * ny)};
      Vec3 p{0, 0, 0};
      for (int a = 0; a < scene.dim; ++a) p[a] = g.lo[a] + (double(idx[a]) + 0.5) * d[a];
      const Primitive w = ic.at(p);
      e.x.push_back(p);
      e.w.push_back(w);
      e.mass.push_back(w.rho * V);
      e.volume.push_back(V);
    }
    ic.finalize(e, scene);
    return e;
  }
  if (scene.dim == 1) {
    x = positions_1d(scene, g, N, &M);
  } else {
    const std::string& opt = scene.particle_lattice;
    const bool glass = opt == "glass";
    LatticeKind kind = LatticeKind::cubic;
    if (opt == "hex" || opt == "hexagonal")
      kind = LatticeKind::hex;
    else if (opt == "fcc" || opt == "close_packed")
      kind = LatticeKind::fcc;
    else if (!glass && opt != "lattice" && opt != "square" && opt != "cubic")
      throw ConfigError(scene.file, "particles",
                        "glass, lattice (square/cubic), hex (2D) or fcc (3D), found \"" + opt + "\"");
    if (kind == LatticeKind::hex && scene.dim != 2) kind = LatticeKind::cubic;
    if (kind == LatticeKind::fcc && scene.dim != 3) kind = LatticeKind::cubic;

    int axis = ic.stretch_axis();
    if (axis >= scene.dim) axis = -1;
    const std::size_t budget = std::size_t(1) << 21;  // fine cells: ~50 MB at most
    const DensityModel dm(scene, g, axis, budget);
    M = dm.total_mass();
    const double m = M / double(N);
    const bool uniform = dm.contrast() <= 1 + 1e-12;
    const bool strong = dm.contrast() > 1.1;          // weaker variations: map only (sound waves)
    const bool stretched = axis >= 0 && ic.smooth();  // smooth one-axis profiles: map only (KHI, RT)
    const bool carve = strong && !stretched && dm.piecewise_constant();

    if (carve) {
      // One uniform glass or lattice per density level, of spacing (m / rho_k)^(1/d), generated over
      // the level's bounding box and kept where the IC has that density (blob cloud, square).
      for (std::size_t l = 0; l < dm.levels().size(); ++l) {
        const double rk = dm.levels()[l], spacing = std::pow(m / rk, 1.0 / scene.dim);
        // The level's region, two spacings wider, clipped to the box. Its glass is periodic in the
        // region (no wall layering inside; the seams lie in the margin, which is cut away) except at
        // the walls of a non-periodic box axis, where it sees mirror images as the box does.
        Geometry r = g;
        for (int a = 0; a < scene.dim; ++a) {
          r.lo[a] = std::max(g.lo[a], dm.level_lo(l)[a] - 2 * spacing);
          r.hi[a] = std::min(g.hi[a], dm.level_hi(l)[a] + 2 * spacing);
          const bool at_wall = !g.periodic[a] && (r.lo[a] == g.lo[a] || r.hi[a] == g.hi[a]);
          r.periodic[a] = !at_wall;
          r.L[a] = r.hi[a] - r.lo[a];
        }
        std::vector<Vec3> pts;
        if (glass) {
          const auto count = std::size_t(std::llround(r.volume() / std::pow(spacing, scene.dim)));
          if (count == 0) continue;
          pts = uniform_glass(r, count, scene.seed + 0x9E3779B97F4A7C15ull * l);
        } else {
          pts = lattice_points(g, kind, spacing, r.lo, r.hi);
        }
        for (const auto& p : pts)
          if (dm.level_of(ic.at(p).rho) == l) x.push_back(p);
      }
    } else {
      if (glass) {
        x = uniform_glass(g, N, scene.seed);
      } else {
        x = lattice_points(g, kind, g.L[0] / shape[0], g.lo, g.hi);
      }
      if (!uniform)
        for (auto& p : x) {
          p = dm.map(p);
          confine(p, g);
        }
      if (glass && strong && axis < 0) {
        // a smooth multi-D profile (Yee vortex): the map shears the glass; relax it toward the IC's
        // density with a weak uniform repulsion (b = 0.2)
        std::function<double(const Vec3&)> target = [&ic](const Vec3& p) { return ic.at(p).rho; };
        RelaxParams phys;
        phys.iterations = 20;
        phys.background = 0.2;
        relax(x, g, m, &target, phys);
      }
    }
  }

  const std::size_t n = x.size();
  const double m = M / double(n);
  ElementSet e;
  e.x = std::move(x);
  e.mass.assign(n, m);
  e.volume.resize(n);
  e.w.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    e.w[i] = ic.at(e.x[i]);
    e.volume[i] = m / e.w[i].rho;
  }
  ic.finalize(e, scene);
  return e;
}

}  // namespace hb
