// The particle set of a scene's initial condition, for the particle solvers (and `exact` sampled at
// particles). It lives with the particle methods because a glass is relaxed with their own kernel and
// neighbour grid (solvers/common/kernels.hpp, neighbours.hpp); the method is described in
// particle_sets.cpp.
#pragma once
#include "problems/scene.hpp"

namespace hb {

// Equal-mass particles, scene.n in total for 1D and along x otherwise (see README), placed on a
// lattice whose spacing follows the density (or a relaxed glass, scene.particle_lattice),
// deterministic given scene.seed; then finalize().
ElementSet build_particles(const Scene& scene);

}  // namespace hb
