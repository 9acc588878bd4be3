// Ghost generators for the boundaries of the box (see mesh.hpp), the cell-face lists of a Mesh, and
// the choice of tessellator by dimension. No CGAL here.
#include <algorithm>

#include "problems/vocabulary/errors.hpp"
#include "solvers/voronoi/mesh.hpp"

namespace hb::voronoi {

namespace {

int digit(int c) { return c == 0 ? 0 : (c < 0 ? 1 : 2); }

}  // namespace

int transform_index(int dim, const std::array<int, 3>& c) {
  int idx = 0, p = 1;
  for (int k = 0; k < dim; ++k) {
    idx += digit(c[k]) * p;
    p *= 3;
  }
  return idx;
}

std::vector<GhostTransform> boundary_transforms(const Scene& scene) {
  const int dim = scene.dim;
  int count = 1;
  for (int k = 0; k < dim; ++k) count *= 3;
  std::vector<GhostTransform> t(count);
  for (int idx = 0; idx < count; ++idx) {
    GhostTransform g;
    int rest = idx;
    for (int k = 0; k < dim; ++k) {
      const int d = rest % 3;
      rest /= 3;
      if (d == 0) continue;
      const bool low = d == 1;  // the image lies below lo
      const AxisBoundary& ab = scene.boundary[k];
      const BoundarySide& side = low ? ab.lo : ab.hi;
      const double L = scene.box.length(k);
      if (ab.periodic()) {
        g.shift[k] = low ? -L : L;
      } else {
        // Mirror across the wall: x -> 2 wall - x.
        g.reflect |= 1u << k;
        g.shift[k] = 2 * (low ? scene.box.lo[k] : scene.box.hi[k]);
        if (side.kind == BoundaryKind::reflective) g.flip |= 1u << k;
        if (side.kind == BoundaryKind::inflow) {
          g.inflow = true;
          g.inflow_state = side.inflow;
        }
      }
    }
    t[idx] = g;
  }
  return t;
}

void make_ghosts(const Scene& scene, const std::vector<GhostTransform>& transforms, const std::vector<Vec3>& r,
                 double width, Ghosts& g) {
  const int dim = scene.dim;
  g.x.clear();
  g.source.clear();
  g.transform.clear();
  const Vec3 lo = scene.box.lo, hi = scene.box.hi;
  for (std::size_t i = 0; i < r.size(); ++i) {
    // Per axis, the images this point has: 0 always, -1 / +1 when its image lies within `width` of the box.
    int choices[3][3];
    int nc[3] = {1, 1, 1};
    for (int k = 0; k < 3; ++k) choices[k][0] = 0;
    for (int k = 0; k < dim; ++k) {
      const AxisBoundary& ab = scene.boundary[k];
      const double x = r[i][k];
      const bool near_lo = x<lo[k] + width, near_hi = x> hi[k] - width;
      if (ab.periodic()) {
        if (near_hi) choices[k][nc[k]++] = -1;  // shifted by -L, lands below lo
        if (near_lo) choices[k][nc[k]++] = 1;
      } else {
        if (near_lo) choices[k][nc[k]++] = -1;  // mirrored across lo
        if (near_hi) choices[k][nc[k]++] = 1;
      }
    }
    for (int a = 0; a < nc[0]; ++a)
      for (int b = 0; b < nc[1]; ++b)
        for (int c = 0; c < nc[2]; ++c) {
          const std::array<int, 3> ch{choices[0][a], choices[1][b], choices[2][c]};
          const int t = transform_index(dim, ch);
          if (t == 0) continue;
          g.x.push_back(transforms[t].apply(r[i]));
          g.source.push_back(int(i));
          g.transform.push_back(t);
        }
  }
}

void Mesh::build_cell_lists() {
  const int n = int(volume.size());
  cell_begin.assign(n + 1, 0);
  for (const Face& f : faces) {
    ++cell_begin[f.a + 1];
    if (two_sided(f)) ++cell_begin[f.b + 1];
  }
  for (int i = 0; i < n; ++i) cell_begin[i + 1] += cell_begin[i];
  cell_faces.resize(cell_begin[n]);
  std::vector<int> fill(cell_begin.begin(), cell_begin.end() - 1);
  for (std::size_t fi = 0; fi < faces.size(); ++fi) {
    const Face& f = faces[fi];
    cell_faces[fill[f.a]++] = int(2 * fi);
    if (two_sided(f)) cell_faces[fill[f.b]++] = int(2 * fi + 1);
  }
}

std::size_t Mesh::bytes() const {
  return volume.capacity() * sizeof(double) + centroid.capacity() * sizeof(Vec3) +
         max_face_angle.capacity() * sizeof(double) + faces.capacity() * sizeof(Face) +
         cell_begin.capacity() * sizeof(int) + cell_faces.capacity() * sizeof(int) + triangulation_bytes;
}

std::unique_ptr<Tessellator> make_tessellator(const Scene& scene) {
  switch (scene.dim) {
    case 1:
      return make_tessellator_1d(scene);
    case 2:
      return make_tessellator_2d(scene);
    case 3:
      return make_tessellator_3d(scene);
  }
  throw ConfigError(scene.file, "dimension", "1, 2 or 3");
}

}  // namespace hb::voronoi
