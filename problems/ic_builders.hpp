// Turning a Scene's initial condition into elements for a solver.
#pragma once
#include <array>

#include "problems/scene.hpp"

namespace hb {

// Uniform Cartesian cells of the scene's grid_shape(), holding exact cell averages of the
// conserved variables (quadrature for smooth ICs, sub-sampling otherwise), then finalize().
// Order: x fastest, then y, then z: index = i + nx*(j + ny*k).
ElementSet build_cells(const Scene& scene);

// Generating points of a moving mesh, scene.mesh_points: "lattice" = build_cells, or "polar" (2D):
// AREPO's Gresho rings of spacing L_x / n around the box centre, point values (problems/mesh_points.cpp).
ElementSet build_mesh_points(const Scene& scene);

// Cell average of the conserved state over [lo, hi] (the unused axes of lo/hi are ignored).
Conserved cell_average(const Scene& scene, const Vec3& lo, const Vec3& hi);

// Particle sets are built on the solvers' floor, with their kernel and neighbour grid:
// solvers/common/particle_sets.hpp (build_particles).

}  // namespace hb
