// kd-tree neighbour search with periodic and mirror images (see neighbours.hpp).
#include "solvers/common/neighbours.hpp"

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
  lo_ = hi_ = Vec3{0, 0, 0};
  for (int a = 0; a < dim; ++a) {
    lo_[a] = std::numeric_limits<double>::infinity();
    hi_[a] = -lo_[a];
  }
  for (const Vec3& p : x)
    for (int a = 0; a < dim; ++a) {
      lo_[a] = std::min(lo_[a], p[a]);
      hi_[a] = std::max(hi_[a], p[a]);
    }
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
  std::vector<std::uint32_t>& cell_of = cell_of_;
  cell_of.resize(n);
  start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t c = 0, mul = 1;
    for (int a = 0; a < dim; ++a) {
      const int k = std::min(n_[a] - 1, std::max(0, int((x[i][a] - lo_[a]) * inv_cell_)));
      c += mul * std::size_t(k);
      mul *= std::size_t(n_[a]);
    }
    cell_of[i] = std::uint32_t(c);
    ++start_[c + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  order_.resize(n);
  xs_.resize(n);
  std::vector<std::uint32_t>& fill = fill_;
  fill.assign(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t s = fill[cell_of[i]]++;
    order_[s] = std::uint32_t(i);
    xs_[s] = x[i];
  }
}

}  // namespace hb
