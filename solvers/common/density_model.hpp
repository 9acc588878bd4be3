// The IC's density on a fine grid over a region: cell masses by quadrature, their total, the density
// levels of a piecewise-constant IC, and the Knothe-Rosenblatt map of a uniform point set onto the
// IC's density (the method: particle_sets.cpp). Used by the particle-set builder only.
#pragma once
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "problems/vocabulary/errors.hpp"
#include "solvers/common/particle_region.hpp"

namespace hb::psets {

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

}  // namespace hb::psets
