// The Voronoi mesh as the moving-mesh hydro scheme sees it: cell volumes and centroids, and one record
// per face with its area, centroid and unit normal (Springel 2010, MNRAS 401, 791, §2-3). Built every
// step from the mesh-generating points by a Tessellator: in 1D from sorted intervals, in 2D and 3D
// from a CGAL Delaunay triangulation (tess2d.cpp, tess3d.cpp, the only files that include CGAL).
//
// Boundaries are handled with ghost copies of the generators (DESIGN.md; MEASURED.md: the plain
// triangulation with ghosts beats CGAL's periodic one here). A ghost is the image T(r_b) of a real
// generator b under a GhostTransform T: x -> R x + shift, R = diag(+-1). Periodic images are pure
// translations; reflective, outflow and inflow walls mirror the point across the wall.
//
// Faces: a face separates real cell `a` from the image T_t(b) of cell `b` (t = 0: the identity, an
// interior face). Each physical face is stored once:
//   - interior faces and periodic faces (T a translation) are two-sided: the flux leaves a and enters
//     b, so mass, momentum and energy are conserved to round-off;
//   - faces with a mirror image are walls: one-sided, they act on a only.
// The normal points from a towards T(b). `cell_faces` lists, per cell, its faces as 2 f + side
// (side 1: the cell is the face's b, seen from which the neighbour is T^-1(a) and the normal is -n).
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "problems/scene.hpp"
#include "problems/vocabulary/errors.hpp"
#include "problems/vocabulary/vec.hpp"

namespace hb::voronoi {

struct GhostTransform {
  unsigned reflect = 0;  // bit k: x_k -> -x_k before the shift
  Vec3 shift{0, 0, 0};
  unsigned flip = 0;    // bit k: velocity component k changes sign (reflective walls)
  bool inflow = false;  // the ghost carries this fixed state instead of its source cell's
  Primitive inflow_state;
  bool translation() const { return reflect == 0; }
  Vec3 apply(const Vec3& x) const {
    Vec3 y = x;
    for (int k = 0; k < 3; ++k) y[k] = ((reflect >> k) & 1u ? -x[k] : x[k]) + shift[k];
    return y;
  }
  // A displacement or gradient (no shift).
  Vec3 rotate(const Vec3& d) const {
    Vec3 y = d;
    for (int k = 0; k < 3; ++k)
      if ((reflect >> k) & 1u) y[k] = -d[k];
    return y;
  }
};

// 64 bytes: b and t share a word (at most 2^26 cells, 3^3 = 27 transforms), which in 3D, with about
// 7.7 faces stored per cell, saves 60 bytes per cell.
struct Face {
  static constexpr int kMaxCells = 1 << 26;
  int a = 0;  // real cells; the far side is transforms[t] applied to b
  int b : 27 = 0;
  unsigned t : 5 = 0;
  double area = 0;  // length in 2D, 1 in 1D
  Vec3 centroid{0, 0, 0};
  Vec3 normal{0, 0, 0};  // unit, from generator a towards the image of generator b
};

struct Mesh {
  int dim = 2;
  std::vector<double> volume;
  std::vector<Vec3> centroid;
  std::vector<double> max_face_angle;  // max over faces of (A/pi)^{1/(d-1)} / h (AREPO's roundness measure)
  std::vector<Face> faces;
  std::vector<GhostTransform> transforms;  // [0] is the identity
  std::vector<int> cell_begin;             // size n + 1
  std::vector<int> cell_faces;             // 2 f + side
  std::size_t ghosts = 0;                  // ghost generators used by the last build
  std::size_t triangulation_bytes = 0;     // estimate of the Delaunay triangulation's memory at its peak
  std::size_t size() const { return volume.size(); }
  static_assert(sizeof(Face) == 64);
  bool two_sided(const Face& f) const { return transforms[f.t].translation(); }
  // The start of a build: n cells with zero volume, centroid and face angle, no faces (their capacity
  // kept), the boundary's transforms and the ghost count.
  void start(int d, const std::vector<GhostTransform>& t, int n, std::size_t ng) {
    dim = d;
    transforms = t;
    volume.assign(std::size_t(n), 0.0);
    centroid.assign(std::size_t(n), Vec3{0, 0, 0});
    max_face_angle.assign(std::size_t(n), 0.0);
    faces.clear();
    ghosts = ng;
  }
  void build_cell_lists();
  std::size_t bytes() const;
};

// Builds the mesh of the generators r (all inside the box). Deterministic: the same r and the same
// ghost width give bit-identical meshes. Throws NumericalFailure if the tessellation is degenerate.
class Tessellator {
 public:
  virtual ~Tessellator() = default;
  virtual void build(const std::vector<Vec3>& r, Mesh& mesh) = 0;
  // The mesh as far as the cells with active[i] != 0 need it (individual time steps): every face with
  // an active side, the same bits in the same order as build() gives, and the active cells' volumes,
  // centroids and face angles (the other cells' are 0). The default builds the whole mesh.
  virtual void build_local(const std::vector<Vec3>& r, const std::vector<char>& active, Mesh& mesh) {
    (void)active;
    build(r, mesh);
  }
  // Per cell, its radius at the last build that computed it: where a local build searches (only the
  // speed of a local build depends on it).
  std::vector<double> radius_hint;

  // Ghost layer thickness; grows by itself when a cell near the boundary reaches beyond it. Part of
  // a checkpoint so that a restart rebuilds the same ghosts.
  double ghost_width = 0;
  std::int64_t ghost_retries = 0;
  // 3D: tetrahedra whose circumcentre was constructed exactly (slivers, tess3d.cpp); diagnostic only,
  // counted since the run (or its restart) started.
  std::int64_t exact_circumcentres = 0;
  // Local builds (build_local): how many, the points they triangulated, their rounds (a round more for
  // each growth of the search radius); diagnostics, counted since the run (or its restart) started.
  std::int64_t local_builds = 0, local_points = 0, local_rounds = 0;

 protected:
  // build_local of a tessellator that has a local build (try_local, false where the ghost layer is too
  // thin): a whole build while there are no radius hints yet, else local attempts, the ghost layer
  // growing as for the whole build.
  template <class TryLocal>
  void local_or_whole(const std::vector<Vec3>& r, Mesh& mesh, const Scene& scene, int dim, TryLocal&& try_local) {
    if (radius_hint.size() != r.size() || ghost_width <= 0) return build(r, mesh);
    for (int attempt = 0;; ++attempt) {
      if (try_local()) return;
      grow_ghost_width(attempt, scene, dim);
    }
  }
  // After a build whose ghost layer was too thin: the layer 1.5 times wider; more than 40 attempts, or
  // wider than 4 box spans, stops the run (exit 3).
  void grow_ghost_width(int attempt, const Scene& scene, int dim) {
    ghost_width *= 1.5;
    ++ghost_retries;
    double span = 0;
    for (int k = 0; k < dim; ++k) span = std::max(span, scene.box.length(k));
    if (attempt > 40 || ghost_width > 4 * span) {
      FailureInfo f;
      f.quantity = "ghost_width";
      f.value = ghost_width;
      throw NumericalFailure(f);
    }
  }
};

std::unique_ptr<Tessellator> make_tessellator(const Scene& scene);
std::unique_ptr<Tessellator> make_tessellator_1d(const Scene& scene);
std::unique_ptr<Tessellator> make_tessellator_2d(const Scene& scene);
std::unique_ptr<Tessellator> make_tessellator_3d(const Scene& scene);

// --- ghost generation, shared by the 2D and 3D tessellators (ghosts.cpp) ---------------------------
struct Ghosts {
  std::vector<Vec3> x;
  std::vector<int> source;  // real cell
  std::vector<int> transform;
};

// The transforms of a box's boundaries: for each combination of per-axis images (low side, none, high
// side) other than "none" everywhere, the composition of the axes' images. transforms[0] = identity.
std::vector<GhostTransform> boundary_transforms(const Scene& scene);
// Every image of every generator that lands within `width` of the box (and outside it).
void make_ghosts(const Scene& scene, const std::vector<GhostTransform>& transforms, const std::vector<Vec3>& r,
                 double width, Ghosts& g);
// Index of the transform for the per-axis image choice c[k] in {-1, 0, 1}.
int transform_index(int dim, const std::array<int, 3>& c);

// A tessellation that leaves cell i (generator r) without a positive volume stops the run (exit 3).
[[noreturn]] void fail_cell_volume(int i, const Vec3& r, double V);

}  // namespace hb::voronoi
