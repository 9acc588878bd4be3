// Glass relaxation: moves a point set toward uniform Shepard sums of its target volumes, with the
// particle methods' cubic spline and cell grid; and the relaxed uniform glass of a region.
// Relaxation: support H_i = (n_ngb V_i / omega_d)^(1/d) (n_ngb 20 in 2D, 32 in 3D, the particle
// methods' cubic spline, kernels.hpp) with
// target volume V_i = m / rho_t(x_i); psi_i = sum_j V_j W(r_ij, H_i) (the Shepard sum of the target
// volumes: 1 when every particle fills its target volume); displacement
// dx_i = -alpha s_i^2 sum_j V_j (psi_i - 1 + psi_j - 1 + 2 b) grad_i W(r_ij, H_i), s_i = V_i^(1/d),
// capped at 0.2 s_i; b = 1 for glasses (the uniform repulsion that orders them). One neighbour sweep
// per iteration (the displacement uses the previous sweep's psi); Jacobi updates, so the result does
// not depend on the thread count. Periodic axes see periodic images, the others mirror images (no
// pile-up at walls); positions stay in the box ([lo, hi) on periodic axes, [lo, hi] otherwise).
// Neighbours from the particle methods' cell grid (neighbours.hpp, with its images): O(N) per sweep.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "solvers/common/particle_region.hpp"

namespace hb::psets {

struct RelaxParams {
  int iterations = 30;
  double n_ngb = 0;       // neighbours within the support (0: default of the dimension)
  double alpha = 0.25;    // step, in units of (local mean spacing)^2
  double max_step = 0.2;  // cap, in local mean spacings
  double background = 1;  // b in (psi_i - 1) + (psi_j - 1) + 2 b: the uniform repulsion that makes a glass
};

// Moves x toward uniform psi. rho_t: target density; nullptr = uniform M/V (m: the particle mass).
void relax(std::vector<Vec3>& x, const Geometry& g, double m, const std::function<double(const Vec3&)>* rho_t,
           const RelaxParams& prm);

// A relaxed uniform glass of exactly `count` points in the region g, deterministic given seed.
std::vector<Vec3> uniform_glass(const Geometry& g, std::size_t count, std::uint64_t seed);

}  // namespace hb::psets
