// The faces of the 3D Voronoi mesh from its Delaunay triangulation (Tessellator3D::extract and
// ::faces_of). Part of the one translation unit tess3d.cpp, which includes it once, after the class.
#pragma once

namespace hb::voronoi {
namespace {

// The faces of the mesh from the triangulation, in their final order. Returns false if the ghost
// layer is too thin.
//
// Where the time went before (perf, sedov 32^3 bench lattice, 0.68 CPU s a build): 31% CGAL's
// insert, 14% circumcentres (each tetrahedron's recomputed at each of its 6 edges), ~40% walking
// the edges (CGAL's finite-edge iterator circulates around every edge of every cell to find the
// edge's canonical cell, then each face circulated again), 4% the sort of the faces. Now:
//   1. the tetrahedra with a real vertex are numbered (cell info) and their circumcentres computed
//      once, in parallel, into cc_ (24 B a tetrahedron, transient);
//   2. per real generator a, its star (the tetrahedra around it, a walk over neighbours) gives its
//      Delaunay edges; those to a ghost or to a real generator of larger id are a's faces, built by
//      one circulation each and emitted in key order: the faces come out in the order of (a, key)
//      the sort used to give them, with no sort, and generators in blocks over the threads.
// After (same bench, one thread): ~0.40 CPU s a build, ~0.2 of it CGAL's insert, ~0.13 the faces.
template <class Tag>
bool Tessellator3D<Tag>::extract(const std::vector<Vec3>& r, int n, Mesh& m) {
  // 1. Number the tetrahedra with a real vertex: exactly those around a Delaunay edge with a real
  // endpoint, i.e. the Voronoi vertices of the real cells. One of them infinite: a real cell is
  // unbounded, the ghost layer is too thin.
  vh_.assign(n, Vertex_handle());
  for (auto v = dt_.finite_vertices_begin(); v != dt_.finite_vertices_end(); ++v)
    if (v->info() < n) vh_[v->info()] = v;
  int nc = 0;
  for (auto c = dt_.all_cells_begin(); c != dt_.all_cells_end(); ++c) {
    bool real = false, inf = false;
    for (int i = 0; i < 4; ++i) {
      const Vertex_handle v = c->vertex(i);
      if (dt_.is_infinite(v))
        inf = true;
      else if (v->info() < n)
        real = true;
    }
    if (real && inf) return false;
    c->info() = real ? nc++ : -1;
  }
  // Until its circumcentre is computed, a tetrahedron's slot in cc_ holds its address (8 of the 24
  // bytes): the parallel loop below needs random access to the tetrahedra, and a separate vector of
  // handles would cost another 8 B a tetrahedron at the build's peak.
  static_assert(sizeof(Cell*) <= sizeof(Vec3) && std::is_trivially_copyable_v<Vec3>);
  if (cc_.capacity() < std::size_t(nc)) cc_.reserve(nc + nc / 16);
  cc_.resize(nc);
  for (auto c = dt_.all_cells_begin(); c != dt_.all_cells_end(); ++c)
    if (c->info() >= 0) {
      const Cell* p = &*c;
      std::memcpy(&cc_[c->info()], &p, sizeof p);
    }
  auto cell_at = [&](int k) {
    Cell* p;
    std::memcpy(&p, &cc_[k], sizeof p);
    return Cell_handle(p);
  };
  Vec3 plo, phi;
  for (int k = 0; k < 3; ++k) {
    plo[k] = scene_.box.lo[k] - ghost_width;
    phi[k] = scene_.box.hi[k] + ghost_width;
  }
  // The ghost check: every real cell's Voronoi vertex with its circumsphere inside the box grown by
  // the ghost width (then no generator beyond the ghost layer could be in conflict with it).
  auto inside = [&](const Vec3& x, Cell_handle c) {
    int i0 = 0;  // the radius from the vertex of least id, as the circumcentre is computed from it
    for (int i = 1; i < 4; ++i)
      if (c->vertex(i)->info() < c->vertex(i0)->info()) i0 = i;
    const double rad = norm(x - to_vec(c->vertex(i0)->point()));
    for (int k = 0; k < 3; ++k)
      if (!(x[k] - rad > plo[k] && x[k] + rad < phi[k])) return false;
    return true;
  };
  int bad = 0, slivers = 0;
#pragma omp parallel for schedule(static) reduction(+ : bad, slivers)
  for (int k = 0; k < nc; ++k) {
    const Cell_handle c = cell_at(k);
    Vec3 x;
    if (circumcentre(c, x)) {
      cc_[k] = x;
      if (!inside(x, c)) ++bad;
    } else {
      cc_[k][1] = std::numeric_limits<double>::quiet_NaN();  // marks a sliver (the address stays in [0])
      ++slivers;
    }
  }
  // Slivers one thread at a time (CGAL's lazy exact kernel), in cell order.
  if (slivers > 0)
    for (int k = 0; k < nc; ++k)
      if (std::isnan(cc_[k][1])) {
        const Cell_handle c = cell_at(k);
        cc_[k] = exact_circumcentre(c);
        if (!inside(cc_[k], c)) ++bad;
        ++exact_circumcentres;
      }
  m.triangulation_bytes = dt_.number_of_vertices() * sizeof(Vertex) + dt_.number_of_cells() * sizeof(Cell) +
                          pts_.capacity() * sizeof(pts_[0]) + ghosts_.x.capacity() * (sizeof(Vec3) + 2 * sizeof(int)) +
                          cc_.capacity() * sizeof(Vec3) + vh_.capacity() * sizeof(vh_[0]);
  if (bad > 0) return false;

  m.start(3, transforms_, n, ghosts_.x.size());
  // Room for 8 faces per cell (7.7 are stored per cell on random generators), kept from build to
  // build. Fitting the capacity to the count (3.1 per cell on the bench's near-lattice) cut the
  // reported bytes by ~300 per cell but raised the peak RSS of sedov 32^3 by ~450 per cell: each
  // release of the large array raises glibc's dynamic mmap threshold, after which the
  // triangulation's blocks come from the heap and fragment it.
  m.faces.reserve(std::size_t(8 * n) + 16);

  // 2. Faces per real generator, in blocks of generators: each thread takes a contiguous share of a
  // block into its own buffer, the buffers are appended in thread order, so m.faces is the same
  // sequence for any number of threads.
  const int threads = omp_get_max_threads();
  if (int(tbuf_.size()) < threads) {
    tbuf_.resize(threads);
    local_.resize(threads);
  }
  for (int t = 0; t < threads; ++t) {
    Local& L = local_[t];
    if (L.seen_cell.capacity() < std::size_t(nc)) L.seen_cell.reserve(nc + nc / 16);
    L.seen_cell.assign(nc, 0);
    L.seen_vertex.assign(dt_.number_of_vertices(), 0);
    m.triangulation_bytes += L.seen_cell.capacity() + L.seen_vertex.capacity();
  }
  constexpr int kBlock = 1024;
  for (int a0 = 0; a0 < n; a0 += kBlock) {
    const int a1 = std::min(n, a0 + kBlock);
    int used = 1;
#pragma omp parallel
    {
      const int tid = omp_get_thread_num(), nt = omp_get_num_threads();
#pragma omp single
      used = nt;
      ThreadPart<Face> part(tbuf_[tid]);  // not appended through the shared array (thread_part.hpp)
      std::vector<Face>& out = part.get();
      out.clear();
      const int lo = a0 + int((long long)(a1 - a0) * tid / nt), hi = a0 + int((long long)(a1 - a0) * (tid + 1) / nt);
      Local& L = local_[tid];
      for (int a = lo; a < hi; ++a) faces_of(a, n, L, out);
    }
    for (int t = 0; t < used; ++t) m.faces.insert(m.faces.end(), tbuf_[t].begin(), tbuf_[t].end());
  }
  for (const auto& buf : tbuf_) m.triangulation_bytes += buf.capacity() * sizeof(Face);
  return true;
}

// Real generator a's faces: to each ghost and each real generator of larger id it shares a Delaunay
// edge with, in the order of their keys. Reads the triangulation only (thread-safe).
template <class Tag>
void Tessellator3D<Tag>::faces_of(int a, int n, Local& L, std::vector<Face>& out) const {
  const Vertex_handle va = vh_[a];
  // The star of a: the tetrahedra around it, found by crossing the facets that contain a. All have
  // a real vertex (a), so all are numbered and finite.
  // Visited marks are per thread (the triangulation is shared, read only), one byte per tetrahedron
  // and per generator, cleared again after each generator: no search through the star.
  auto& star = L.star;
  star.clear();
  star.push_back(va->cell());
  L.seen_cell[va->cell()->info()] = 1;
  for (std::size_t s = 0; s < star.size(); ++s) {
    const Cell_handle c = star[s];
    const int ia = c->index(va);
    for (int j = 0; j < 4; ++j) {
      if (j == ia) continue;
      const Cell_handle nb = c->neighbor(j);
      unsigned char& seen = L.seen_cell[nb->info()];
      if (!seen) {
        seen = 1;
        star.push_back(nb);
      }
    }
  }
  auto& edges = L.edges;
  edges.clear();
  for (const Cell_handle c : star) {
    L.seen_cell[c->info()] = 0;
    for (int j = 0; j < 4; ++j) {
      const Vertex_handle w = c->vertex(j);
      const int iw = w->info();
      if (iw <= a) continue;  // a itself, or a real generator of smaller id: that face is w's
      unsigned char& seen = L.seen_vertex[iw];
      if (seen) continue;
      seen = 1;
      const long long key =
          iw < n ? (long long)iw * 64 : (long long)ghosts_.source[iw - n] * 64 + ghosts_.transform[iw - n];
      edges.push_back({key, w, c});
    }
  }
  for (const Edge& e : edges) L.seen_vertex[e.w->info()] = 0;
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.key < y.key; });
  for (const Edge& e : edges) {
    const int ib = e.w->info();
    int b = ib, t = 0;
    if (ib >= n) {
      b = ghosts_.source[ib - n];
      t = ghosts_.transform[ib - n];
    }
    // An edge between two real generators is visited once (from the smaller id); a periodic image
    // pair (a, T(b)) and (b, T^-1(a)) is the same face, kept from one side.
    const bool keep = t == 0 || !transforms_[t].translation() || canonical(a, b, transforms_[t]);
    Face f;
    if (keep && edge_face(va, e.w, e.c, n, L.q, f)) out.push_back(f);
  }
}

// The face dual to the Delaunay edge from va (a real generator) to vb, c a tetrahedron around it: the
// polygon of the circumcentres around the edge, its area and centroid from a fan. False for a face of
// (near) zero area, which is dropped.
template <class Tag>
template <class VH, class CH>
bool Tessellator3D<Tag>::edge_face_in(const std::vector<Vec3>& cc, VH va, VH vb, CH c0, int n, std::vector<Vec3>& q,
                                      Face& out) const {
  const int ib = vb->info();
  // Around the edge oriented from a to the far generator (the turning sense of CGAL's
  // Cell_circulator: next cell across the facet opposite vertex next_around_edge(i, j)).
  q.clear();
  CH c = c0;
  do {
    q.push_back(cc[c->info()]);
    c = c->neighbor(CGAL::Triangulation_utils_3::next_around_edge(c->index(va), c->index(vb)));
  } while (c != c0);
  rotate_to_least(q);
  const Vec3 p0 = to_vec(va->point()), p1 = to_vec(vb->point());
  const Vec3 dp = p1 - p0;
  const double dist = norm(dp);
  const Vec3 nrm = (1.0 / dist) * dp;
  // Fan from q[0]: vector area and area-weighted centroid, relative to q[0].
  double asum = 0;
  Vec3 C{0, 0, 0};
  for (std::size_t k = 1; k + 1 < q.size(); ++k) {
    const Vec3 e1 = q[k] - q[0], e2 = q[k + 1] - q[0];
    const Vec3 s = 0.5 * cross(e1, e2);
    const double ak = dot(s, nrm);  // signed area (the polygon is planar, normal along nrm)
    asum += ak;
    C = C + (ak / 3.0) * (e1 + e2);
  }
  const double A = std::abs(asum);
  if (!(A > 1e-14 * dist * dist)) return false;
  out.a = va->info();
  out.b = ib < n ? ib : ghosts_.source[ib - n];
  out.t = ib < n ? 0 : ghosts_.transform[ib - n];
  out.area = A;
  out.centroid = A > 0 ? q[0] + (1.0 / asum) * C : q[0];
  out.normal = nrm;
  return true;
}

}  // namespace
}  // namespace hb::voronoi
