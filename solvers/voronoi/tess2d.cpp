// 2D Voronoi mesh from CGAL's Delaunay_triangulation_2 with the exact-predicates, inexact-
// constructions kernel (exact predicates make degenerate inputs such as a perfect square lattice,
// four co-circular points per square, safe; the zero-length Voronoi edges they produce are dropped).
//
// The generators and their ghost images (ghosts.cpp) are inserted in one range insert (CGAL's spatial
// sort, whose shuffle uses a fixed seed: deterministic). The Voronoi cell of a real generator v is the
// polygon of the circumcentres of its incident triangles, in counter-clockwise order; its edge between
// the circumcentres of two consecutive triangles is the face dual to their shared Delaunay edge
// (Springel 2010 §2). Area and centroid come from the fan of triangles (v, c_k, c_{k+1}).
//
// Canonical, so that any certified triangulation holding a cell's triangles gives the same bits (the
// local and slab builds of tess2d_local.hpp): CGAL's flips use symbolic perturbation, so the
// triangulation of a point set is unique even where four points are co-circular (a lattice); each
// circumcentre is computed from its vertex of least id; a cell's fan starts at the triangle whose far
// vertex has the least id; a cell's faces are stored in key order (mesh.hpp).
//
// Ghost layer check: a triangle incident to a real generator is certainly Delaunay for the full
// (periodic or mirrored) point set if its circumdisc lies inside the box grown by the ghost width,
// because every point of the full set inside that region is present. Otherwise the width grows by
// 1.5 and the mesh is rebuilt.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "problems/vocabulary/errors.hpp"
#include "solvers/voronoi/mesh.hpp"
#include "solvers/voronoi/point_grid.hpp"
#include "solvers/voronoi/slabs.hpp"

namespace hb::voronoi {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fb = CGAL::Triangulation_face_base_with_info_2<int, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using DT = CGAL::Delaunay_triangulation_2<K, Tds>;
using Point = K::Point_2;

constexpr int kGroupMin2D = 256;  // active points a slab of its own thread needs at least (tess2d_local.hpp)
constexpr int kSlabMin2D = 2048;  // cells from which a whole build goes in slabs (below, a thread's wake-up costs more)
constexpr double kSearch2D = 3.5;  // a local build's first search radius, in cell radii

inline int ccw(int i) { return (i + 1) % 3; }
inline int cw(int i) { return (i + 2) % 3; }

// A periodic face seen from both of its cells is stored once: from the lower index, or for a cell
// next to its own image, from the side whose image lies in the positive direction.
inline bool canonical(int a, int b, const GhostTransform& t) {
  if (a != b) return a < b;
  for (int k = 0; k < 3; ++k)
    if (t.shift[k] != 0) return t.shift[k] > 0;
  return true;
}

// The circumcentre of a finite triangle and its radius {x, y, R}, from its vertex of least id (for
// precision, relative to that vertex): a pure function of the triangle, whichever build holds it.
template <class FH>
std::array<double, 3> circumcentre(FH f) {
  int i0 = 0;
  for (int i = 1; i < 3; ++i)
    if (f->vertex(i)->info() < f->vertex(i0)->info()) i0 = i;
  const auto& p0 = f->vertex(i0)->point();
  const auto& p1 = f->vertex(ccw(i0))->point();
  const auto& p2 = f->vertex(cw(i0))->point();
  const double ax = p1.x() - p0.x(), ay = p1.y() - p0.y();
  const double bx = p2.x() - p0.x(), by = p2.y() - p0.y();
  const double d = 2 * (ax * by - ay * bx);
  const double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by;
  const double ux = (by * a2 - ay * b2) / d, uy = (ax * b2 - bx * a2) / d;
  return {p0.x() + ux, p0.y() + uy, std::sqrt(ux * ux + uy * uy)};
}

// Where a cell's fan of triangles starts: the triangle whose far vertex (cw of v) has the least id
// among the finite ones, so the order a cell's area and centroid are summed in is the triangulation's
// and not CGAL's storage order.
template <class T>
typename T::Face_handle fan_start(const T& dt, typename T::Vertex_handle v) {
  typename T::Face_circulator fc = dt.incident_faces(v), done = fc;
  typename T::Face_handle best = fc;
  int least = std::numeric_limits<int>::max();
  do {
    const auto u = fc->vertex(cw(fc->index(v)));
    if (!dt.is_infinite(u) && u->info() < least) {
      least = u->info();
      best = fc;
    }
  } while (++fc != done);
  return best;
}

// The faces of one cell, faces[first..], in key order (b * 64 + t, the local builds' order): a cell has
// a handful, so an insertion sort.
inline void sort_by_key(std::vector<Face>& faces, std::size_t first) {
  auto key = [](const Face& f) { return (long long)f.b * 64 + f.t; };
  for (std::size_t k = first + 1; k < faces.size(); ++k)
    for (std::size_t q = k; q > first && key(faces[q - 1]) > key(faces[q]); --q) std::swap(faces[q - 1], faces[q]);
}

// One slab's local build (tess2d_local.hpp): its own triangulation (the slabs are the parallelism),
// search, certificate, face records and cells.
struct alignas(64) LocalSlab2D {  // a cache line of its own per slab (thread_part.hpp)
  DT dt;
  std::vector<int> act;  // indices into the build's active points
  std::vector<int> sel;
  std::vector<char> picked, grew;
  std::vector<DT::Vertex_handle> vh;
  std::vector<std::pair<Point, int>> pts;
  std::vector<std::array<double, 3>> cc;
  struct Rec {
    long long owner, key;
    Face f;
  };
  std::vector<Rec> faces;
  struct Cell {
    int i;
    double area;
    Vec3 centroid;
    double amax;
  };
  std::vector<Cell> cells;
  std::int64_t points = 0, rounds = 0;
  bool certified = false, ghosts_ok = true, edges_ok = true;
  double lo = 0, hi = 0, margin = 0;  // the whole mesh in slabs: the slab's x range and its margin
};

// What every slab of a local build reads (tess2d_local.hpp).
struct LocalInput2D {
  const std::vector<Vec3>* r;
  const std::vector<char>* active;
  int n, np;
  bool band;                  // every cell active: a slab takes the points within a margin of its x range
  double lo0, hi0, lo1, hi1;  // the box grown by the ghost width
  double spacing;             // a mean spacing
};

class Tessellator2D final : public Tessellator {
 public:
  explicit Tessellator2D(const Scene& scene) : scene_(scene), transforms_(boundary_transforms(scene)) {}

  void build(const std::vector<Vec3>& r, Mesh& m) override {
    const int n = int(r.size());
    if (ghost_width <= 0) {
      const double h = std::sqrt(scene_.volume() / std::max(n, 1));
      ghost_width = 2.5 * h;
    }
    // From the second build on, with several threads: the whole mesh as a local build of every cell,
    // one slab per thread (tess2d_local.hpp), the same bits.
    if (omp_get_max_threads() > 1 && n >= kSlabMin2D && radius_hint.size() == r.size()) {
      all_active_.assign(std::size_t(n), 1);
      local_or_whole(r, m, scene_, 2, [&] { return try_build_local(r, all_active_, m); });
      return;
    }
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
    for (int i = 0; i < n; ++i) pts_.emplace_back(Point(r[i][0], r[i][1]), i);
    for (int g = 0; g < ng; ++g) pts_.emplace_back(Point(ghosts_.x[g][0], ghosts_.x[g][1]), n + g);
    // A fresh triangulation each time: the iteration order of CGAL's compact containers depends on
    // the block sizes they grew in earlier builds, and the faces (and the order the volumes are summed
    // in) follow that order; a new object makes a rebuild after a restart bit-identical.
    dt_ = DT();
    dt_.insert(pts_.begin(), pts_.end());
    if (int(dt_.number_of_vertices()) != n + ng) {
      FailureInfo f;
      f.quantity = "duplicate_generator";
      f.value = double(n + ng - int(dt_.number_of_vertices()));
      throw NumericalFailure(f);
    }
    m.triangulation_bytes = dt_.number_of_vertices() * sizeof(DT::Vertex) + dt_.number_of_faces() * sizeof(DT::Face) +
                            pts_.capacity() * sizeof(pts_[0]) + ghosts_.x.capacity() * (sizeof(Vec3) + 2 * sizeof(int));
    vh_.assign(n, DT::Vertex_handle());
    for (auto v = dt_.finite_vertices_begin(); v != dt_.finite_vertices_end(); ++v)
      if (v->info() < n) vh_[v->info()] = v;
    for (auto f = dt_.all_faces_begin(); f != dt_.all_faces_end(); ++f) f->info() = -1;
    cc_.clear();

    const double lo0 = scene_.box.lo[0] - ghost_width, hi0 = scene_.box.hi[0] + ghost_width;
    const double lo1 = scene_.box.lo[1] - ghost_width, hi1 = scene_.box.hi[1] + ghost_width;
    // Circumcentre of a finite face, computed once (from its vertex of least id); the ghost check.
    bool ok = true;
    auto centre = [&](DT::Face_handle f) -> int {
      if (f->info() >= 0) return f->info();
      const std::array<double, 3> c = circumcentre(f);
      if (!(c[0] - c[2] > lo0 && c[0] + c[2] < hi0 && c[1] - c[2] > lo1 && c[1] + c[2] < hi1)) ok = false;
      f->info() = int(cc_.size());
      cc_.push_back(c);
      return f->info();
    };

    m.start(2, transforms_, n, std::size_t(ng));
    m.faces.reserve(std::size_t(3.2 * n) + 16);
    const auto inf = dt_.infinite_vertex();
    for (int i = 0; i < n; ++i) {
      const DT::Vertex_handle v = vh_[i];
      const double px = r[i][0], py = r[i][1];
      const DT::Face_handle f0 = fan_start(dt_, v);
      DT::Face_handle f = f0;
      const std::size_t first = m.faces.size();
      double area = 0, sx = 0, sy = 0, amax = 0;
      int guard = 0;
      do {
        const int iv = f->index(v);
        const DT::Face_handle next = f->neighbor(ccw(iv));
        const DT::Vertex_handle u = f->vertex(cw(iv));
        if (u == inf || next->has_vertex(inf) || f->has_vertex(inf) || ++guard > 10000) return false;
        const int c0 = centre(f), c1 = centre(next);
        const double x0 = cc_[c0][0] - px, y0 = cc_[c0][1] - py;
        const double x1 = cc_[c1][0] - px, y1 = cc_[c1][1] - py;
        const double a = 0.5 * (x0 * y1 - x1 * y0);
        area += a;
        sx += a * (x0 + x1) * (1.0 / 3.0);
        sy += a * (y0 + y1) * (1.0 / 3.0);
        // The face dual to the Delaunay edge (v, u).
        const double ex = x1 - x0, ey = y1 - y0;
        const double len = std::sqrt(ex * ex + ey * ey);
        const double dx = u->point().x() - px, dy = u->point().y() - py;
        const double dist = std::sqrt(dx * dx + dy * dy);
        amax = std::max(amax, len / dist);  // AREPO's face angle: (L/2) / (dist/2)
        const int j = u->info();
        int b = j, t = 0;
        if (j >= n) {
          b = ghosts_.source[j - n];
          t = ghosts_.transform[j - n];
        }
        const bool keep = t == 0 ? i < b : (transforms_[t].translation() ? canonical(i, b, transforms_[t]) : true);
        if (keep && len > 1e-10 * dist) {
          Face fc;
          fc.a = i;
          fc.b = b;
          fc.t = t;
          fc.area = len;
          fc.centroid = {px + 0.5 * (x0 + x1), py + 0.5 * (y0 + y1), 0};
          fc.normal = {dx / dist, dy / dist, 0};
          m.faces.push_back(fc);
        }
        f = next;
      } while (f != f0);
      if (!ok) return false;
      sort_by_key(m.faces, first);
      if (!(area > 0)) fail_cell_volume(i, r[i], area);
      m.volume[i] = area;
      m.centroid[i] = {px + sx / area, py + sy / area, 0};
      m.max_face_angle[i] = amax;
    }
    if (!ok) return false;
    m.build_cell_lists();
    radius_hint.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) radius_hint[i] = std::sqrt(m.volume[i] / M_PI);
    return true;
  }

  bool try_build_local(const std::vector<Vec3>& r, const std::vector<char>& active, Mesh& m);  // tess2d_local.hpp
  void slab_build(LocalSlab2D& S, const LocalInput2D& in);                                     // tess2d_slab.hpp
  template <class Centre>
  bool cells_and_faces(LocalSlab2D& S, const LocalInput2D& in, Centre& centre);

 public:
  void build_local(const std::vector<Vec3>& r, const std::vector<char>& active, Mesh& m) override {
    local_or_whole(r, m, scene_, 2, [&] { return try_build_local(r, active, m); });
  }

 private:
  void grow_ghosts(int attempt) { grow_ghost_width(attempt, scene_, 2); }

  Scene scene_;
  std::vector<GhostTransform> transforms_;
  Ghosts ghosts_;
  std::vector<std::pair<Point, int>> pts_;
  std::vector<DT::Vertex_handle> vh_;
  std::vector<std::array<double, 3>> cc_;  // circumcentres and radii
  DT dt_;
  // Scratch of a local build (tess2d_local.hpp).
  std::vector<int> act_pts_, slab_of_;
  std::vector<double> search_, search_factor_;
  std::vector<char> all_active_;
  std::vector<LocalSlab2D> slabs_;
  std::vector<std::pair<double, int>> slab_x_;
  SlabFaceOrder face_order_;
  PointGrid grid_;
  ActiveImages images_;
};

}  // namespace

}  // namespace hb::voronoi

#include "solvers/voronoi/tess2d_slab.hpp"
#include "solvers/voronoi/tess2d_local.hpp"

namespace hb::voronoi {

std::unique_ptr<Tessellator> make_tessellator_2d(const Scene& scene) { return std::make_unique<Tessellator2D>(scene); }

}  // namespace hb::voronoi
