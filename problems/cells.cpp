// Cell averages for mesh solvers: the conserved state averaged over each cell, so the discrete
// initial state is exact in the finite-volume sense. Smooth ICs: tensor Gauss-Legendre quadrature
// (3 points per axis, exact to 5th order). Discontinuous ICs: midpoint sub-sampling (shrinks the error
// of a cut cell to the sub-cell size).
#include <algorithm>

#include "problems/ic_builders.hpp"

namespace hb {

namespace {

constexpr double kGauss3x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
constexpr double kGauss3w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};

int subsamples_per_axis(int dim) { return dim == 1 ? 32 : dim == 2 ? 8 : 4; }

}  // namespace

Conserved cell_average(const Scene& scene, const Vec3& lo, const Vec3& hi) {
  const auto& ic = *scene.initial;
  const int dim = scene.dim;
  Conserved sum;
  auto add = [&](const Vec3& x, double w) {
    const Conserved u = to_conserved(ic.at(x), scene.gamma);
    sum.mass += w * u.mass;
    sum.mom = sum.mom + w * u.mom;
    sum.energy += w * u.energy;
  };
  const bool smooth = ic.smooth();
  const int q = smooth ? 3 : subsamples_per_axis(dim);
  const int qy = dim > 1 ? q : 1, qz = dim > 2 ? q : 1;
  Vec3 x = lo;
  for (int a = dim; a < 3; ++a) x[a] = 0.5 * (lo[a] + hi[a]);
  for (int k = 0; k < qz; ++k)
    for (int j = 0; j < qy; ++j)
      for (int i = 0; i < q; ++i) {
        const int idx[3] = {i, j, k};
        double w = 1;
        for (int a = 0; a < dim; ++a) {
          const double c = 0.5 * (lo[a] + hi[a]), h = 0.5 * (hi[a] - lo[a]);
          if (smooth) {
            x[a] = c + h * kGauss3x[idx[a]];
            w *= 0.5 * kGauss3w[idx[a]];
          } else {
            x[a] = lo[a] + (idx[a] + 0.5) * (hi[a] - lo[a]) / q;
            w *= 1.0 / q;
          }
        }
        add(x, w);
      }
  return sum;
}

ElementSet build_cells(const Scene& scene) {
  const auto n = scene.grid_shape();
  Vec3 dx{1, 1, 1};
  for (int a = 0; a < scene.dim; ++a) dx[a] = scene.box.length(a) / n[a];
  double vol = 1;
  for (int a = 0; a < scene.dim; ++a) vol *= dx[a];
  const std::size_t N = std::size_t(n[0]) * n[1] * n[2];
  ElementSet e;
  e.x.resize(N);
  e.volume.assign(N, vol);
  e.mass.resize(N);
  e.w.resize(N);
#pragma omp parallel for schedule(static)
  for (long long idx = 0; idx < (long long)N; ++idx) {
    const int i = int(idx % n[0]), j = int((idx / n[0]) % n[1]), k = int(idx / (std::size_t(n[0]) * n[1]));
    const int ijk[3] = {i, j, k};
    Vec3 lo{0, 0, 0}, hi{0, 0, 0}, c{0, 0, 0};
    for (int a = 0; a < scene.dim; ++a) {
      lo[a] = scene.box.lo[a] + ijk[a] * dx[a];
      hi[a] = lo[a] + dx[a];
      c[a] = 0.5 * (lo[a] + hi[a]);
    }
    const Conserved u = cell_average(scene, lo, hi);
    e.x[idx] = c;
    e.w[idx] = to_primitive(u, scene.gamma);
    e.mass[idx] = u.mass * vol;
  }
  scene.initial->finalize(e, scene);
  return e;
}

}  // namespace hb
