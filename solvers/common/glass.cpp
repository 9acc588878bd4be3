// Glass relaxation and uniform glasses (glass.hpp).
#include "solvers/common/glass.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "solvers/common/kernels.hpp"
#include "solvers/common/neighbours.hpp"

namespace hb::psets {

namespace {

// Doubles from the top 53 bits of std::mt19937_64.
double uniform01(std::mt19937_64& g) { return double(g() >> 11) * 0x1.0p-53; }

// ------------------------------------------------------------------ relaxation kernel

// The relaxation sums with the particle methods' cubic spline (kernels.hpp). Its repulsion is the
// spline's d f / d q, held at its extreme value -2 inside q < 1/3 (Thomas & Couchman 1992), so close
// pairs separate (the spline's own gradient vanishes at r = 0).
double df_repulsive(const Kernel& k, double q) { return q < 1.0 / 3.0 ? -2.0 : k.df(q); }

// The domain of a region (the box, or a level's bounding box): its periodic axes see periodic images,
// the others mirror images, as the solvers' walls.
ParticleDomain relaxation_domain(const Geometry& g) {
  ParticleDomain d;
  d.dim = g.dim;
  for (int a = 0; a < 3; ++a) {
    if (a >= g.dim) {
      d.lo[a] = d.hi[a] = 0;
      d.L[a] = 1;
      d.periodic[a] = true;
      continue;
    }
    d.lo[a] = g.lo[a];
    d.hi[a] = g.hi[a];
    d.L[a] = g.L[a];
    d.periodic[a] = g.periodic[a];
    d.lo_kind[a] = d.hi_kind[a] = g.periodic[a] ? BoundaryKind::periodic : BoundaryKind::reflective;
  }
  return d;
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

}  // namespace

// ------------------------------------------------------------------ relaxation

namespace {
double default_ngb(int dim) { return dim == 1 ? 5 : dim == 2 ? 20 : 32; }
}  // namespace

// Moves x toward uniform psi (see glass.hpp). rho_t: target density; nullptr = uniform M/V.
// One neighbour sweep per iteration: the displacement uses the psi of the previous sweep (the first
// iteration computes psi alone), which halves the cost and changes nothing at convergence.
void relax(std::vector<Vec3>& x, const Geometry& g, double m, const std::function<double(const Vec3&)>* rho_t,
           const RelaxParams& prm) {
  const std::size_t N = x.size();
  if (N < 2 || prm.iterations <= 0) return;
  const int d = g.dim;
  const double n_ngb = prm.n_ngb > 0 ? prm.n_ngb : default_ngb(d);
  const Kernel kernel(KernelKind::cubic, d);
  const ParticleDomain dom = relaxation_domain(g);
  const double rho_uniform = m * double(N) / g.volume();
  double Lmin = g.L[0];
  for (int a = 1; a < d; ++a) Lmin = std::min(Lmin, g.L[a]);
  const double H_cap = 0.45 * Lmin;
  std::vector<double> V(N), H(N), psi(N, 1.0), psi_new(N);
  std::vector<Vec3> dx(N);
  CellGrid grid;
  for (int it = 0; it <= prm.iterations; ++it) {
    const bool move = it > 0;  // sweep 0 only measures psi
    double Hmin = H_cap;
    for (std::size_t i = 0; i < N; ++i) {
      const double rho = rho_t ? (*rho_t)(x[i]) : rho_uniform;
      V[i] = m / rho;
      H[i] = std::min(H_cap, std::pow(n_ngb * V[i] / unit_ball_volume(d), 1.0 / d));
      Hmin = std::min(Hmin, H[i]);
    }
    // cells of half the smallest support, but not many more than there are points
    const double cell = std::max(0.5 * Hmin, std::pow(g.volume() / (4.0 * double(N)), 1.0 / d));
    grid.build(dom, x, cell);
    const double step = prm.alpha;
    const double bg2 = 2 * (1 - prm.background);
#pragma omp parallel for schedule(static)
    for (long long ii = 0; ii < (long long)N; ++ii) {
      const std::size_t i = std::size_t(ii);
      const double Hi = H[i], inv_i = 1.0 / Hi, H2 = Hi * Hi, psi_i = psi[i];  // gather: support H_i
      const Vec3 xi = x[i];
      double s = 0;
      Vec3 acc{0, 0, 0};
      grid.gather(xi, Hi, [&](std::uint32_t j, std::uint8_t code) {
        const Vec3 r = -1.0 * dom.displacement(xi, x[j], code);  // x_i - x_j' (an image carries j's V, psi)
        const double r2 = dot(r, r);
        if (r2 >= H2) return;
        s += V[j] * kernel.f(std::sqrt(r2) * inv_i);  // psi_i = sum_j V_j W(r_ij, H_i)
        if (!move || r2 <= 1e-24 * H2) return;
        const double rr = std::sqrt(r2);
        const double f = -V[j] * (psi_i + psi[j] - bg2) * df_repulsive(kernel, rr * inv_i) / rr;  // df < 0: repulsive
        acc = acc + f * r;
      });
      psi_new[i] = s * kernel.norm(Hi);
      if (!move) continue;
      const double s_i = std::pow(V[i], 1.0 / d), cap = prm.max_step * s_i;
      Vec3 disp = (step * s_i * s_i * kernel.norm(Hi) * inv_i) * acc;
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

// A relaxed uniform glass of exactly `count` points in the region g.
std::vector<Vec3> uniform_glass(const Geometry& g, std::size_t count, std::uint64_t seed) {
  auto x = stratified_random(g, count, seed, g.dim == 2 ? 4 : 8);
  RelaxParams prm;
  prm.iterations = g.dim == 2 ? 30 : 20;  // 3D: 20 keeps 64^3 within seconds
  prm.alpha = g.dim == 2 ? 0.3 : 0.25;    // about half the step at which the iteration oscillates
  relax(x, g, 1.0, nullptr, prm);
  return x;
}

}  // namespace hb::psets
