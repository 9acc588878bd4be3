// kd-tree neighbour search with periodic and mirror images (see neighbours.hpp).
#include "solvers/common/neighbours.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "problems/vocabulary/errors.hpp"

namespace hb {

ParticleDomain ParticleDomain::from_scene(const Scene& s) {
  ParticleDomain d;
  d.dim = s.dim;
  for (int a = 0; a < 3; ++a) {
    if (a < s.dim) {
      d.lo[a] = s.box.lo[a];
      d.hi[a] = s.box.hi[a];
      d.L[a] = s.box.length(a);
      d.periodic[a] = s.boundary[a].periodic();
      d.lo_kind[a] = s.boundary[a].lo.kind;
      d.hi_kind[a] = s.boundary[a].hi.kind;
    } else {
      d.lo[a] = d.hi[a] = 0;
      d.L[a] = 1;
      d.periodic[a] = true;
    }
  }
  return d;
}

ParticleDomain ParticleDomain::periodic_box(int dim, const Vec3& lo, const Vec3& hi) {
  ParticleDomain d;
  d.dim = dim;
  for (int a = 0; a < 3; ++a) {
    d.lo[a] = a < dim ? lo[a] : 0;
    d.hi[a] = a < dim ? hi[a] : 0;
    d.L[a] = a < dim ? hi[a] - lo[a] : 1;
  }
  return d;
}

void ParticleDomain::wrap(Vec3& x) const {
  for (int a = 0; a < dim; ++a) {
    if (!periodic[a]) continue;
    if (x[a] >= hi[a] || x[a] < lo[a]) {
      double y = std::fmod(x[a] - lo[a], L[a]);
      if (y < 0) y += L[a];
      x[a] = lo[a] + y;
      if (x[a] >= hi[a]) x[a] = lo[a];
    }
  }
}

int ParticleDomain::fold_outside(Vec3& x, Vec3* v, bool fold_outflow) const {
  int folds = 0;
  wrap(x);
  for (int a = 0; a < dim; ++a) {
    if (periodic[a]) continue;
    for (int side = 0; side < 2; ++side) {
      const double wall = side == 0 ? lo[a] : hi[a];
      const bool out = side == 0 ? x[a] < wall : x[a] > wall;
      if (!out) continue;
      const BoundaryKind k = side == 0 ? lo_kind[a] : hi_kind[a];
      if (k == BoundaryKind::outflow && !fold_outflow) continue;
      x[a] = 2 * wall - x[a];
      if (v && k == BoundaryKind::reflective) (*v)[a] = -(*v)[a];
      ++folds;
    }
  }
  return folds;
}

void CellGrid::build(const ParticleDomain& domain, const std::vector<Vec3>& x, double cell) {
  dom_ = domain;
  const std::size_t n = x.size();
  if (n >= kMaxNeighbourParticles)
    throw ConfigError("scene", "n", "fewer than 2^25 particles for the neighbour search");
  const int dim = dom_.dim;
  // Threaded over contiguous blocks of particles (the grid of every particle is rebuilt each step or
  // tick: on one core it held the other waiting, sph sedov 32^3 with individual steps 0.12 s of 4.3):
  // each block counts its particles per cell, and block t's particles go after blocks < t's in each
  // cell, so the order is the serial one's, index order within a cell, for any number of threads.
  const int nt = n >= kParallelGrid && !omp_in_parallel() ? omp_get_max_threads() : 1;
  Vec3 lo{0, 0, 0}, hi{0, 0, 0};
  for (int a = 0; a < dim; ++a) {
    lo[a] = std::numeric_limits<double>::infinity();
    hi[a] = -lo[a];
  }
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    Vec3 l = lo, h = hi;
#pragma omp for schedule(static) nowait
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < dim; ++a) {
        l[a] = std::min(l[a], x[i][a]);
        h[a] = std::max(h[a], x[i][a]);
      }
#pragma omp critical(cellgrid_bounds)
    for (int a = 0; a < dim; ++a) {
      lo[a] = std::min(lo[a], l[a]);
      hi[a] = std::max(hi[a], h[a]);
    }
  }
  lo_ = lo;
  hi_ = hi;
  if (n == 0) {
    order_.clear();
    return;
  }
  // cell side: the requested one, but no more cells than about 2 per particle (and at most 2^26)
  double vol = 1;
  for (int a = 0; a < dim; ++a) vol *= std::max(hi_[a] - lo_[a], 1e-300);
  const double cmin = std::pow(vol / (2.0 * double(n)), 1.0 / dim);
  cell_ = std::max(cell, cmin);
  inv_cell_ = 1 / cell_;
  std::size_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    n_[a] = a < dim ? std::max(1, int(std::floor((hi_[a] - lo_[a]) * inv_cell_)) + 1) : 1;
    cells *= std::size_t(n_[a]);
  }
  cell_of_.resize(n);
  order_.resize(n);
  xs_.resize(n);
  start_.assign(cells + 1, 0);
  if (nt == 1) {
    for (std::size_t i = 0; i < n; ++i) {
      cell_of_[i] = cell_index(x[i]);
      ++start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    fill_.assign(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t s = fill_[cell_of_[i]]++;
      order_[s] = std::uint32_t(i);
      xs_[s] = x[i];
    }
    return;
  }
  // block t's count of cell c at fill_[t * cells + c], then its first slot there
  fill_.assign(std::size_t(nt) * cells, 0);
#pragma omp parallel num_threads(nt)
  {
    const std::size_t t = std::size_t(omp_get_thread_num());
    std::uint32_t* cnt = fill_.data() + t * cells;
    for (std::size_t i = n * t / nt; i < n * (t + 1) / nt; ++i) {
      cell_of_[i] = cell_index(x[i]);
      ++cnt[cell_of_[i]];
    }
#pragma omp barrier
#pragma omp for schedule(static)
    for (std::size_t c = 0; c < cells; ++c) {
      std::uint32_t s = 0;
      for (int u = 0; u < nt; ++u) s += fill_[std::size_t(u) * cells + c];
      start_[c + 1] = s;
    }
#pragma omp single
    for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
#pragma omp for schedule(static)
    for (std::size_t c = 0; c < cells; ++c) {
      std::uint32_t s = start_[c];
      for (int u = 0; u < nt; ++u) {
        const std::uint32_t k = fill_[std::size_t(u) * cells + c];
        fill_[std::size_t(u) * cells + c] = s;
        s += k;
      }
    }
    for (std::size_t i = n * t / nt; i < n * (t + 1) / nt; ++i) {
      const std::uint32_t s = cnt[cell_of_[i]]++;
      order_[s] = std::uint32_t(i);
      xs_[s] = x[i];
    }
  }
}

std::uint32_t CellGrid::cell_index(const Vec3& p) const {
  std::size_t c = 0, mul = 1;
  for (int a = 0; a < dom_.dim; ++a) {
    const int k = std::min(n_[a] - 1, std::max(0, int((p[a] - lo_[a]) * inv_cell_)));
    c += mul * std::size_t(k);
    mul *= std::size_t(n_[a]);
  }
  return std::uint32_t(c);
}

}  // namespace hb
