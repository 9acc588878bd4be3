#include "solvers/common/outflow_buffer.hpp"

#include <algorithm>
#include <cmath>

#include "problems/ic_builders.hpp"
#include "solvers/common/particle_sets.hpp"

namespace hb {

namespace {

// Margin beyond the signal distance: the kernel support of the buffer's outermost particles (a few
// mean spacings in 1D) plus the half-step drift, so the far wall's mirror images stay out of reach.
constexpr double kMarginSpacings = 8;

}  // namespace

BufferedParticles build_particles_with_outflow_buffers(const Scene& scene) {
  BufferedParticles b;
  b.scene = scene;
  b.measured = scene.box;
  b.e = build_particles(scene);
  if (scene.dim != 1 || scene.boundary[0].periodic()) return b;
  const bool out_lo = scene.boundary[0].lo.kind == BoundaryKind::outflow;
  const bool out_hi = scene.boundary[0].hi.kind == BoundaryKind::outflow;
  if (!out_lo && !out_hi) return b;
  if (!scene.initial) return b;
  const std::size_t n_box = b.e.size();
  if (n_box == 0) return b;
  // The buffer continues the box's particle spacing at each wall: its particles get the mass of the
  // box particle nearest that wall (equal masses: every particle's; "lattice": rho dx at the wall).
  auto edge_mass = [&](int side) {
    std::size_t k = 0;
    for (std::size_t i = 1; i < n_box; ++i)
      if (side == 0 ? b.e.x[i][0] < b.e.x[k][0] : b.e.x[i][0] > b.e.x[k][0]) k = i;
    return b.e.mass[k];
  };

  // Thickness of the buffer at one wall: the wall state's fastest inward signal over the run.
  const double tiny = 1e-9 * scene.box.length(0);
  auto thickness = [&](int side) {
    const Vec3 at{side == 0 ? scene.box.lo[0] + tiny : scene.box.hi[0] - tiny, 0, 0};
    const Primitive w = scene.initial->at(at);
    const double c = std::sqrt(scene.gamma * std::max(w.P, 0.0) / std::max(w.rho, 1e-300));
    const double spacing = edge_mass(side) / std::max(w.rho, 1e-300);
    return (std::abs(w.v[0]) + c) * scene.t_end + kMarginSpacings * spacing;
  };
  b.buffer_lo = out_lo ? thickness(0) : 0;
  b.buffer_hi = out_hi ? thickness(1) : 0;

  // Each buffer is built as a scene of its own (same IC, the state beyond the wall extended as the
  // IC gives it, the same particle placement), with as many particles as keep the edge mass m.
  auto add_buffer = [&](double lo, double hi, double m) {
    Scene s = scene;
    s.box.lo[0] = lo;
    s.box.hi[0] = hi;
    // the buffer's mass by the midpoint rule on a fine grid (the IC is piecewise smooth)
    const int K = 4096;
    double mass = 0;
    for (int k = 0; k < K; ++k) mass += scene.initial->at(Vec3{lo + (k + 0.5) * (hi - lo) / K, 0, 0}).rho;
    mass *= (hi - lo) / K;
    s.n = std::max(1, int(std::lround(mass / m)));
    ElementSet e = build_particles(s);
    b.e.x.insert(b.e.x.end(), e.x.begin(), e.x.end());
    b.e.volume.insert(b.e.volume.end(), e.volume.begin(), e.volume.end());
    b.e.mass.insert(b.e.mass.end(), e.mass.begin(), e.mass.end());
    b.e.w.insert(b.e.w.end(), e.w.begin(), e.w.end());
  };
  if (out_lo) add_buffer(scene.box.lo[0] - b.buffer_lo, scene.box.lo[0], edge_mass(0));
  if (out_hi) add_buffer(scene.box.hi[0], scene.box.hi[0] + b.buffer_hi, edge_mass(1));
  b.scene.box.lo[0] -= b.buffer_lo;
  b.scene.box.hi[0] += b.buffer_hi;
  b.buffered = true;
  return b;
}

}  // namespace hb
