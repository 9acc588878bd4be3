#pragma once
// Particles for a scene with outflow walls. A particle code has no cells beyond the box to hold a
// zero-gradient state: mirror images at an outflow wall close in on a particle as it nears the wall,
// so the wall compresses the leaving fluid as a solid wall would (Einfeldt 1-2-3 with mirror images:
// L1(rho) = 0.74, the leaving mass piled up at the walls). Instead the box is extended beyond each
// outflow wall by a buffer of the wall's own initial state, thick enough that no signal from the
// buffer's far edge reaches the box before t_end: b = (|v_n| + c_s) t_end at the wall, plus a margin
// of kernel supports. Fluid then leaves the box into the buffer and enters it from the buffer (Toro's
// test 1 inflow on the left) as it would across a mesh's outflow boundary. The solver evolves the
// extended domain and reports only the particles inside the scene's box (the measured region), so
// metrics and conservation see what a mesh would: mass leaves through an outflow wall.
// 1D only (every outflow scene of PROBLEMS.md is a 1D Riemann problem); in 2D/3D outflow walls keep
// their mirror images, a documented limit.
#include <vector>

#include "problems/initial_condition.hpp"
#include "problems/scene.hpp"

namespace hb {

struct BufferedParticles {
  Scene scene;   // the scene the solver evolves: the box extended by the buffers (== input if none)
  Box measured;  // the scene's own box: the particles reported are those inside it
  ElementSet e;  // box particles first (as build_particles makes them), then the buffers'
  bool buffered = false;
  double buffer_lo = 0, buffer_hi = 0;  // thickness along x on each side
  bool inside(const Vec3& x) const { return !buffered || (x[0] >= measured.lo[0] && x[0] <= measured.hi[0]); }
  // Indices of the positions inside the measured region, in order: what a solver's view() reports.
  std::vector<std::size_t> shown(const std::vector<Vec3>& x) const {
    std::vector<std::size_t> s;
    s.reserve(x.size());
    for (std::size_t i = 0; i < x.size(); ++i)
      if (inside(x[i])) s.push_back(i);
    return s;
  }
};

BufferedParticles build_particles_with_outflow_buffers(const Scene& scene);

}  // namespace hb
