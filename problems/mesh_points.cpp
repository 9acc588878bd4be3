// Generating points of a moving mesh (voronoi): the scene's "mesh_points".
//  - "lattice" (default): the Cartesian cells of build_cells (cell averages at the cell centres).
//  - "polar" (2D): AREPO's Gresho set-up (examples/gresho_2d/create.py, "similar to Pakmor et al.
//    2016"): one point at the box centre and rings of radius i d, d = L_x / n, ring i holding
//    floor(2 pi i) equally spaced points from a random starting angle, out to the box's half-diagonal;
//    points outside the box are dropped. A vortex then shears its cells along the rings instead of
//    across a square lattice. States are point values at the points, as AREPO's ICs; volumes and
//    masses come from the solver's tessellation (left 0 here).
#include <cmath>
#include <numbers>
#include <random>

#include "problems/ic_builders.hpp"
#include "problems/initial_condition.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

ElementSet polar_points(const Scene& scene) {
  if (scene.dim != 2) throw ConfigError(scene.file, "mesh_points", "\"polar\" mesh points need a 2D scene");
  if (!scene.initial) throw ConfigError(scene.file, "initial", "an initial condition");
  const double lx = scene.box.length(0), ly = scene.box.length(1);
  const double d = lx / scene.n;
  const double cx = scene.box.lo[0] + 0.5 * lx, cy = scene.box.lo[1] + 0.5 * ly;
  const double reach = 0.5 * std::hypot(lx, ly);
  std::mt19937_64 rng(scene.seed);
  std::uniform_real_distribution<double> angle(0.0, 2 * std::numbers::pi);
  ElementSet e;
  auto add = [&](double x, double y) {
    const Vec3 p{x, y, 0};
    e.x.push_back(p);
    e.w.push_back(scene.initial->at(p));
  };
  add(cx, cy);
  for (int i = 1; d * i <= reach; ++i) {
    const double r = d * i;
    const int m = int(2 * std::numbers::pi * i);
    const double phi0 = angle(rng);
    for (int k = 0; k < m; ++k) {
      const double phi = phi0 + 2 * std::numbers::pi * k / m;
      const double x = cx + r * std::sin(phi), y = cy + r * std::cos(phi);
      if (x >= scene.box.lo[0] && x < scene.box.hi[0] && y >= scene.box.lo[1] && y < scene.box.hi[1]) add(x, y);
    }
  }
  e.volume.assign(e.x.size(), 0.0);
  e.mass.assign(e.x.size(), 0.0);
  return e;
}

}  // namespace

ElementSet build_mesh_points(const Scene& scene) {
  if (scene.mesh_points == "polar") return polar_points(scene);
  return build_cells(scene);
}

}  // namespace hb
