// The region a particle set is built in (the scene's box, or a density level's bounding box) and
// how a point is kept inside it. Shared by the particle-set builder (particle_sets.cpp), its density
// model and the glass relaxation (glass.cpp).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

#include "problems/scene.hpp"

namespace hb::psets {

struct Geometry {
  int dim = 1;
  Vec3 lo{0, 0, 0}, hi{0, 0, 0}, L{1, 1, 1};
  std::array<bool, 3> periodic{true, true, true};
  double volume() const {
    double v = 1;
    for (int a = 0; a < dim; ++a) v *= L[a];
    return v;
  }
};

inline Geometry geometry(const Scene& s) {
  Geometry g;
  g.dim = s.dim;
  for (int a = 0; a < s.dim; ++a) {
    g.lo[a] = s.box.lo[a];
    g.hi[a] = s.box.hi[a];
    g.L[a] = s.box.length(a);
    g.periodic[a] = s.boundary[a].periodic();
  }
  return g;
}

// Keeps x inside the box: periodic axes wrapped into [lo, hi), the others reflected and clamped.
inline void confine(Vec3& x, const Geometry& g) {
  for (int a = 0; a < g.dim; ++a) {
    double& c = x[a];
    if (g.periodic[a]) {
      if (c < g.lo[a] || c >= g.hi[a]) {
        double y = std::fmod(c - g.lo[a], g.L[a]);
        if (y < 0) y += g.L[a];
        c = g.lo[a] + y;
        if (c >= g.hi[a]) c = g.lo[a];
      }
    } else {
      if (c < g.lo[a]) c = 2 * g.lo[a] - c;
      if (c > g.hi[a]) c = 2 * g.hi[a] - c;
      c = std::clamp(c, g.lo[a], g.hi[a]);
    }
  }
}

}  // namespace hb::psets
