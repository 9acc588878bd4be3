// Equal-mass particle initial conditions (particle_sets.hpp: build_particles).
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
//    (glass.cpp; 30 sweeps in 2D, 20 in 3D) into a uniform glass in the box (or the level's region).
//  - "equal_volume" (any dimension; "lattice" in 1D): the cell-centred lattice of the mesh with
//    unequal masses rho(x_i) V, not moved by the density (the only option that is not equal-mass);
//  - "lattice" | "square" | "cubic": cell-centred square/cubic lattice (exactly N points in case (a));
//    "hex" (2D hexagonal) / "fcc" (3D face-centred cubic): close packed, counts per axis rounded to fit
//    the periodic box, so N is only approximately kept. Carved lattices are fitted to the whole box, so
//    a level region holds a whole number of lattice planes (the dense square's count can be off by a
//    layer: a few per cent).
// Deterministic given scene.seed: std::mt19937_64, doubles from its top 53 bits.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "problems/ic_builders.hpp"
#include "problems/vocabulary/errors.hpp"
#include "solvers/common/density_model.hpp"
#include "solvers/common/glass.hpp"
#include "solvers/common/particle_sets.hpp"

namespace hb {

namespace {

using psets::confine;
using psets::DensityModel;
using psets::Geometry;
using psets::RelaxParams;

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
  const Geometry g = psets::geometry(scene);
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
          pts = psets::uniform_glass(r, count, scene.seed + 0x9E3779B97F4A7C15ull * l);
        } else {
          pts = lattice_points(g, kind, spacing, r.lo, r.hi);
        }
        for (const auto& p : pts)
          if (dm.level_of(ic.at(p).rho) == l) x.push_back(p);
      }
    } else {
      if (glass) {
        x = psets::uniform_glass(g, N, scene.seed);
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
        psets::relax(x, g, m, &target, phys);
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
