// 3D Voronoi mesh from CGAL's Delaunay_triangulation_3 with the exact-predicates, inexact-
// constructions kernel (degenerate inputs such as a perfect cubic lattice, eight co-spherical points
// per cube, are safe; the zero-area faces they produce are dropped).
//
// Every finite Delaunay edge with a real endpoint is dual to one Voronoi face: the polygon of the
// circumcentres of the tetrahedra around the edge (Springel 2010 §2). Its vector area and centroid
// come from a fan of triangles; each real endpoint p gets the pyramid (apex p, the face as base):
// volume A h / 3 with h the distance of the face plane from p, centroid p + 3/4 (c_face - p).
// The ghost layer is checked as in 2D: every tetrahedron incident to a real generator must have its
// circumsphere inside the box grown by the ghost width, else the width grows and the mesh is rebuilt.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <omp.h>
#ifdef CGAL_LINKED_WITH_TBB
#include <tbb/global_control.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "problems/vocabulary/errors.hpp"
#include "solvers/common/thread_part.hpp"
#include "solvers/voronoi/mesh.hpp"
#include "solvers/voronoi/point_grid.hpp"
#include "solvers/voronoi/slabs.hpp"

namespace hb::voronoi {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<int, K, CGAL::Delaunay_triangulation_cell_base_3<K>>;
using Point = K::Point_3;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
// |orientation determinant| below this fraction of |a||b||d| (a, b, d the edges from one vertex):
// the double-precision circumcentre is not trusted (its relative error is ~1e-16 / this ratio).
constexpr double kSliver = 1e-9;
inline EK::Point_3 to_exact(const Point& p) { return EK::Point_3(p.x(), p.y(), p.z()); }

inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec3 to_vec(const Point& p) { return {p.x(), p.y(), p.z()}; }

inline bool canonical(int a, int b, const GhostTransform& t) {
  if (a != b) return a < b;
  for (int k = 0; k < 3; ++k)
    if (t.shift[k] != 0) return t.shift[k] > 0;
  return true;
}

struct LocalSlab3D;  // tess3d_local.hpp

// Tag: CGAL::Sequential_tag, or CGAL::Parallel_tag (with TBB: the range insert runs on the OpenMP
// thread count's worth of TBB threads; the triangulation is the same, CGAL's Delaunay triangulation
// of a point set being unique under its symbolic perturbation, and the mesh does not depend on the
// order its cells are stored in, see try_build).
template <class Tag>
class Tessellator3D final : public Tessellator {
  using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb, Tag>;
  using DT = CGAL::Delaunay_triangulation_3<K, Tds>;
  using Cell_handle = typename DT::Cell_handle;
  using Vertex_handle = typename DT::Vertex_handle;
  using Cell = typename DT::Cell;
  using Vertex = typename DT::Vertex;

 public:
  explicit Tessellator3D(const Scene& scene) : scene_(scene), transforms_(boundary_transforms(scene)) {}

  void build(const std::vector<Vec3>& r, Mesh& m) override {
    const int n = int(r.size());
    if (ghost_width <= 0) ghost_width = 2.0 * std::cbrt(scene_.volume() / std::max(n, 1));
    for (int attempt = 0;; ++attempt) {
      if (try_build(r, m)) return;
      grow_ghosts(attempt);
    }
  }

 private:
  bool try_build(const std::vector<Vec3>& r, Mesh& m) {
    const int n = int(r.size());
    make_ghosts(scene_, transforms_, r, ghost_width, ghosts_);
    const int ng = int(ghosts_.x.size());
    pts_.clear();
    pts_.reserve(n + ng);
    for (int i = 0; i < n; ++i) pts_.emplace_back(Point(r[i][0], r[i][1], r[i][2]), i);
    for (int g = 0; g < ng; ++g) pts_.emplace_back(Point(ghosts_.x[g][0], ghosts_.x[g][1], ghosts_.x[g][2]), n + g);
    // A fresh triangulation each time: the iteration order of CGAL's compact containers depends on
    // the block sizes they grew in earlier builds; a new object makes a rebuild after a restart walk
    // the same structure. (The mesh below does not depend on that order anyway: cells are numbered
    // in it, but every face is built from its own tetrahedra and stored in the generators' order.)
    // The range insert sorts the points along a Hilbert curve first (CGAL's spatial_sort, Amenta,
    // Choi & Rote 2003's BRIO), generators and ghosts together.
    dt_ = DT();
    insert_points();
    if (int(dt_.number_of_vertices()) != n + ng) {
      FailureInfo f;
      f.quantity = "duplicate_generator";
      f.value = double(n + ng - int(dt_.number_of_vertices()));
      throw NumericalFailure(f);
    }
    const bool ok = extract(r, n, m);
    // The triangulation is not needed past this point: released now rather than held until the next
    // build (its memory is counted at its peak in triangulation_bytes all the same). The scratch
    // arrays of the extraction are kept for the next build: released and allocated again between the
    // triangulation's blocks they would fragment the heap (see the faces' capacity below).
    dt_ = DT();
    if (!ok) return false;
    finish_cells(r, m, nullptr);
    return true;
  }

  // The cells' volumes and centroids (of the active cells, or of all when active is null), summed from
  // their faces, and their radius hints.
  void finish_cells(const std::vector<Vec3>& r, Mesh& m, const std::vector<char>* active) {
    const int n = int(r.size());
    // The cells' volumes and centroids, summed from their faces. Each face adds the pyramid with apex
    // at each real generator it bounds (volume A h / 3, h the distance of the face plane from the
    // generator, centroid 3/4 of the way to the face centroid): to a always, to b where the face is
    // two-sided (interior and periodic; a periodic face seen from b is the face translated by -shift,
    // its apex b). A mirror image's cell has its own one-sided face. Faces dropped for a zero area add
    // nothing. Per cell in the order of its face list, which is face order: the sums are those of a
    // serial loop over the faces, whatever the number of threads.
    m.build_cell_lists();
    const std::vector<Face>& faces = m.faces;
    const std::vector<GhostTransform>& tr = transforms_;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) {
      if (active && !(*active)[i]) continue;
      double V = 0, amax = 0;
      Vec3 C{0, 0, 0};
      for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) {
        const Face& f = faces[m.cell_faces[e] >> 1];
        const Vec3 pa = r[f.a];
        const Vec3 pb = tr[f.t].apply(r[f.b]);  // b's generator as the face sees it
        const double dist = norm(pb - pa);
        const double angle = std::sqrt(f.area / M_PI) / (0.5 * dist);
        if ((m.cell_faces[e] & 1) == 0) {
          const double ha = dot(f.normal, f.centroid - pa), Va = f.area * ha / 3.0;
          V += Va;
          C = C + (0.75 * Va) * (f.centroid - pa);
        } else {
          const double hb = dot(f.normal, pb - f.centroid), Vb = f.area * hb / 3.0;
          V += Vb;
          C = C + (0.75 * Vb) * (f.centroid - pb);
        }
        if (angle > amax) amax = angle;
      }
      m.volume[i] = V;
      m.centroid[i] = C;
      m.max_face_angle[i] = amax;
    }
    radius_hint.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) {
      if (active && !(*active)[i]) continue;
      const double V = m.volume[i];
      if (!(V > 0)) fail_cell_volume(i, r[i], V);
      m.centroid[i] = r[i] + (1.0 / V) * m.centroid[i];
      radius_hint[i] = std::cbrt(3 * V / (4 * M_PI));
    }
  }

  // The circumcentre of a tetrahedron (a Voronoi vertex), from its vertices in the order of their
  // ids, so that the rounding does not depend on how CGAL happened to store the tetrahedron. Returns
  // false for a sliver, whose double-precision circumcentre is not trusted (x is then not set).
  void insert_points() {
#ifdef CGAL_LINKED_WITH_TBB
    if constexpr (std::is_same_v<Tag, CGAL::Parallel_tag>) {
      // CGAL's parallel insert locks the cells of a grid over the points' box (50^3, as CGAL's
      // examples) while a thread works in them.
      double lo[3], hi[3];
      for (int k = 0; k < 3; ++k) {
        lo[k] = scene_.box.lo[k] - 1.01 * ghost_width;
        hi[k] = scene_.box.hi[k] + 1.01 * ghost_width;
      }
      typename DT::Lock_data_structure lock(CGAL::Bbox_3(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]), 50);
      const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                        std::size_t(std::max(1, omp_get_max_threads())));
      dt_.set_lock_data_structure(&lock);
      dt_.insert(pts_.begin(), pts_.end());
      dt_.set_lock_data_structure(nullptr);
      return;
    }
#endif
    dt_.insert(pts_.begin(), pts_.end());
  }

  template <class CH>
  static bool circumcentre(CH c, Vec3& x) {
    std::array<decltype(c->vertex(0)), 4> vs{c->vertex(0), c->vertex(1), c->vertex(2), c->vertex(3)};
    std::sort(vs.begin(), vs.end(), [](auto u, auto w) { return u->info() < w->info(); });
    const Vec3 p0 = to_vec(vs[0]->point());
    const Vec3 a = to_vec(vs[1]->point()) - p0;
    const Vec3 b = to_vec(vs[2]->point()) - p0;
    const Vec3 d = to_vec(vs[3]->point()) - p0;
    const Vec3 bxd = cross(b, d), dxa = cross(d, a), axb = cross(a, b);
    const double den = 2 * dot(a, bxd);
    if (!(std::abs(den) > kSliver * norm(a) * norm(b) * norm(d))) return false;
    x = p0 + (1.0 / den) * (dot(a, a) * bxd + dot(b, b) * dxa + dot(d, d) * axb);
    return true;
  }
  // A sliver: four generators coplanar and co-circular up to rounding, which symmetric flows make
  // (noh_3d: mirror-image pairs z, -z on a compressed lattice). Its orientation determinant is then
  // rounding noise, and the formula above can put the Voronoi vertex anywhere (radius 38 to 700 box
  // lengths measured, so the ghost check failed at every width). The exact circumcentre is well
  // defined (the tetrahedron has positive exact orientation, CGAL's predicates are exact) and lies
  // within the empty sphere's bounds, so it is constructed exactly here, rounded once.
  template <class CH>
  static Vec3 exact_circumcentre(CH c) {
    std::array<decltype(c->vertex(0)), 4> vs{c->vertex(0), c->vertex(1), c->vertex(2), c->vertex(3)};
    std::sort(vs.begin(), vs.end(), [](auto u, auto w) { return u->info() < w->info(); });
    const EK::Point_3 e0 = to_exact(vs[0]->point()), e1 = to_exact(vs[1]->point()), e2 = to_exact(vs[2]->point()),
                      e3 = to_exact(vs[3]->point());
    const EK::Point_3 ce = CGAL::circumcenter(e0, e1, e2, e3);
    return {CGAL::to_double(ce.x()), CGAL::to_double(ce.y()), CGAL::to_double(ce.z())};
  }

  // The faces of the mesh from the triangulation, in their final order. Returns false if the ghost
  // layer is too thin (tess3d_faces.hpp).
  bool extract(const std::vector<Vec3>& r, int n, Mesh& m);

  struct Edge {
    long long key;  // the face key (b * 64 + t) of the generator at its far end
    Vertex_handle w;
    Cell_handle c;  // a tetrahedron around the edge
  };
  struct alignas(64) Local {  // a cache line of its own per thread (thread_part.hpp)
    std::vector<Cell_handle> star;
    std::vector<Edge> edges;
    std::vector<Vec3> q;
    std::vector<unsigned char> seen_cell, seen_vertex;  // by cell number, by generator id
  };

  bool try_build_local(const std::vector<Vec3>& r, const std::vector<char>& active, Mesh& m);  // tess3d_local.hpp

 public:
  void build_local(const std::vector<Vec3>& r, const std::vector<char>& active, Mesh& m) override {
    local_or_whole(r, m, scene_, 3, [&] { return try_build_local(r, active, m); });
  }

 private:
  void grow_ghosts(int attempt) { grow_ghost_width(attempt, scene_, 3); }

  // Real generator a's faces (tess3d_faces.hpp). Reads the triangulation only (thread-safe).
  void faces_of(int a, int n, Local& L, std::vector<Face>& out) const;
  bool edge_face(Vertex_handle va, Vertex_handle vb, Cell_handle c0, int n, std::vector<Vec3>& q, Face& out) const {
    return edge_face_in(cc_, va, vb, c0, n, q, out);
  }
  // The same of any triangulation's handles, its circumcentres in cc by cell info (a local build's).
  template <class VH, class CH>
  bool edge_face_in(const std::vector<Vec3>& cc, VH va, VH vb, CH c0, int n, std::vector<Vec3>& q, Face& out) const;

  // Rotates the polygon to start at its least vertex (lexicographic), and, where the least vertex
  // occurs more than once (degenerate inputs such as lattices give bit-equal Voronoi vertices), at
  // the occurrence that makes the whole sequence least: the fan, and so the rounding of the area,
  // then depends on the polygon only, not on where the circulation started.
  static void rotate_to_least(std::vector<Vec3>& q) {
    const std::size_t m = q.size();
    std::size_t best = 0;
    for (std::size_t k = 1; k < m; ++k) {
      if (q[k] < q[best]) {
        best = k;
      } else if (q[k] == q[best]) {
        for (std::size_t s = 1; s < m; ++s) {
          const Vec3& x = q[(k + s) % m];
          const Vec3& y = q[(best + s) % m];
          if (x != y) {
            if (x < y) best = k;
            break;
          }
        }
      }
    }
    std::rotate(q.begin(), q.begin() + best, q.end());
  }

  Scene scene_;
  std::vector<GhostTransform> transforms_;
  Ghosts ghosts_;
  std::vector<std::pair<Point, int>> pts_;
  DT dt_;
  // Scratch of one build, released after it (cc_, cells_) or small (the rest).
  std::vector<Vec3> cc_;                 // circumcentre of each numbered tetrahedron
  std::vector<Vertex_handle> vh_;        // real generator id -> vertex
  std::vector<std::vector<Face>> tbuf_;  // per thread, one block's faces
  std::vector<Local> local_;             // per thread, a generator's star, edges and polygon
  // Scratch of a local build (tess3d_local.hpp): the active points, the grid over all points, the
  // search radii and factors, the slabs, the active cells' periodic images.
  std::vector<int> act_pts_, slab_of_;
  PointGrid grid_;
  std::vector<double> search_, search_factor_;
  std::vector<LocalSlab3D> slabs_;
  SlabFaceOrder face_order_;
  ActiveImages images_;
};

}  // namespace
}  // namespace hb::voronoi

#include "solvers/voronoi/tess3d_faces.hpp"
#include "solvers/voronoi/tess3d_local.hpp"

namespace hb::voronoi {

// With more than one OpenMP thread (and TBB), the triangulation is built in parallel; with one, by the
// sequential triangulation (the parallel one's concurrent containers cost 4-6% there). The ghost width
// and the counters are the base's state, handed to whichever builds and taken back.
class ThreadedTessellator3D final : public Tessellator {
 public:
  explicit ThreadedTessellator3D(const Scene& scene) : scene_(scene) {}
  void build(const std::vector<Vec3>& r, Mesh& m) override {
    run([&](Tessellator& t) { t.build(r, m); });
  }
  void build_local(const std::vector<Vec3>& r, const std::vector<char>& active, Mesh& m) override {
    run([&](Tessellator& t) { t.build_local(r, active, m); });
  }

 private:
  template <class F>
  void run(F&& f) {
    Tessellator& t = pick();
    t.ghost_width = ghost_width;
    t.ghost_retries = ghost_retries;
    t.exact_circumcentres = exact_circumcentres;
    t.radius_hint.swap(radius_hint);
    t.local_builds = local_builds;
    t.local_points = local_points;
    t.local_rounds = local_rounds;
    auto take_back = [&] {
      local_builds = t.local_builds;
      local_points = t.local_points;
      local_rounds = t.local_rounds;
      ghost_width = t.ghost_width;
      ghost_retries = t.ghost_retries;
      exact_circumcentres = t.exact_circumcentres;
      radius_hint.swap(t.radius_hint);
    };
    try {
      f(t);
    } catch (...) {
      take_back();
      throw;
    }
    take_back();
  }

  Tessellator& pick() {
#ifdef CGAL_LINKED_WITH_TBB
    if (omp_get_max_threads() > 1) {
      if (!parallel_) parallel_ = std::make_unique<Tessellator3D<CGAL::Parallel_tag>>(scene_);
      return *parallel_;
    }
#endif
    if (!sequential_) sequential_ = std::make_unique<Tessellator3D<CGAL::Sequential_tag>>(scene_);
    return *sequential_;
  }
  Scene scene_;
  std::unique_ptr<Tessellator> sequential_, parallel_;
};

std::unique_ptr<Tessellator> make_tessellator_3d(const Scene& scene) {
  return std::make_unique<ThreadedTessellator3D>(scene);
}

}  // namespace hb::voronoi
