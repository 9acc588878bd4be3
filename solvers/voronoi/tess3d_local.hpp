// The 3D mesh of the active cells only (Tessellator3D::build_local), for individual time steps: AREPO
// builds the mesh of its active cells plus a ghost search around them (Springel 2010 §7), not of the
// whole box, at each synchronisation point. Part of the one translation unit tess3d.cpp, which
// includes it once, after tess3d_faces.hpp.
//
// The points of the full build (generators and the ghost layer) within a search radius rho_p of each
// active point p (an active generator or a ghost image of one) are triangulated alone. The result is
// certified, not assumed: a tetrahedron around p has p on its circumsphere, so every point of the full
// set inside that sphere lies within |x_c - p| + R_c of p; if that is at most rho_p for every
// tetrahedron around p, every such point was triangulated, and p's tetrahedra are those of the full
// build. Where it fails (or a tetrahedron around p is infinite) rho_p grows by 1.5 and the set is
// triangulated again. The faces are then the full build's: each is computed from the same side, from
// the same tetrahedra with circumcentres from the vertices in id order, so the same bits:
//   - a face between real generators from the smaller id (an inactive cell's face with an active one
//     from the inactive side, around the same edge);
//   - a periodic face (a, T(b)) from the side canonical() picks: where that is an inactive b, around
//     its edge to the ghost T^-1(a), whose tetrahedra with such inactive generators are certified too;
//   - a mirror face from its real cell.
// They are sorted by (cell, key) as the full build emits them, and the active cells' volumes and
// centroids are summed over the same face lists in the same order.
//
// With several threads the active cells are split into slabs along x, one per thread, each slab
// triangulated and certified alone (its own search, triangulation and records): every face still
// comes from certified tetrahedra, so the faces, and the run, do not depend on the split.
#pragma once

namespace hb::voronoi {
namespace {

constexpr double kSearch = 3.5;  // the first search radius, in cell radii
constexpr int kGroupMin = 64;    // active points a slab of its own thread needs at least (256: sedov 32^3 individual
                                 // 1.38x on two threads, 64: 1.47x; below 2 x 64 active points one thread)

// One slab's local build: its own triangulation (sequential: the slabs are the parallelism), search,
// certificate and face records.
struct alignas(64) LocalSlab3D {  // a cache line of its own per slab (thread_part.hpp)
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;
  using Cb = CGAL::Triangulation_cell_base_with_info_3<int, K, CGAL::Delaunay_triangulation_cell_base_3<K>>;
  using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Sequential_tag>;
  using DT = CGAL::Delaunay_triangulation_3<K, Tds>;
  DT dt;
  std::vector<int> act;  // indices into the build's active points
  std::vector<int> sel;
  std::vector<char> picked, grew;
  std::vector<DT::Vertex_handle> vh;
  std::vector<DT::Cell_handle> star;
  std::vector<std::pair<Point, int>> pts;
  std::vector<Vec3> cc, q;
  struct Rec {
    long long owner, key;
    Face f;
  };
  std::vector<Rec> faces;
  std::int64_t exact = 0, points = 0, rounds = 0;
  bool certified = false, ghosts_ok = true, edges_ok = true;
};

template <class Tag>
bool Tessellator3D<Tag>::try_build_local(const std::vector<Vec3>& r, const std::vector<char>& active, Mesh& m) {
  const int n = int(r.size());
  make_ghosts(scene_, transforms_, r, ghost_width, ghosts_);
  const int ng = int(ghosts_.x.size()), np = n + ng;
  auto pos = [&](int id) -> const Vec3& { return id < n ? r[id] : ghosts_.x[id - n]; };
  auto source = [&](int id) { return id < n ? id : ghosts_.source[id - n]; };
  // The active points, the grid, the search radii (point_grid.hpp). Each cell's search factor is kept
  // from build to build, so one that needed a larger search (next to larger cells) starts there next
  // time instead of costing a second triangulation each tick.
  std::vector<int>& act = act_pts_;
  std::vector<double>& rho = search_;
  start_local_search(3, scene_, transforms_, ghosts_, r, active, ghost_width, radius_hint, kSearch, search_factor_, act,
                     rho, grid_);
  const int na = int(act.size());
  // Slabs along x by the active cells' generators (an image goes with its cell).
  const int threads = omp_get_max_threads();
  const int ns = std::max(1, std::min(threads, na / kGroupMin));
  if (int(slabs_.size()) < ns) slabs_.resize(std::size_t(ns));
  {
    std::vector<std::pair<double, int>> xs;
    for (int i = 0; i < n; ++i)
      if (active[i]) xs.push_back({r[i][0], i});
    std::sort(xs.begin(), xs.end());
    slab_of_.resize(std::size_t(n));
    for (std::size_t q = 0; q < xs.size(); ++q) slab_of_[xs[q].second] = int(q * std::size_t(ns) / xs.size());
    for (int g = 0; g < ns; ++g) slabs_[g].act.clear();
    for (int k = 0; k < na; ++k) slabs_[slab_of_[source(act[k])]].act.push_back(k);
  }
  Vec3 plo, phi;
  for (int k = 0; k < 3; ++k) {
    plo[k] = scene_.box.lo[k] - ghost_width;
    phi[k] = scene_.box.hi[k] + ghost_width;
  }
  images_.build(ghosts_, transforms_, active);  // for the periodic faces taken from an inactive side
  ++local_builds;
#pragma omp parallel for schedule(static, 1) num_threads(ns) if (ns > 1)
  for (int g = 0; g < ns; ++g) {
    LocalSlab3D& S = slabs_[g];
    using SDT = LocalSlab3D::DT;
    using CH = SDT::Cell_handle;
    using VH = SDT::Vertex_handle;
    const int nsa = int(S.act.size());
    reset_slab(S, np);
    constexpr int kRounds = 12;
    for (int round = 0; round < kRounds && !S.certified; ++round) {
      // The points within rho_p of the slab's active points p whose search grew (all of them at
      // first), added to its triangulation: it is unique, whatever the order the points came in.
      const std::size_t before = S.sel.size();
      for (int q = 0; q < nsa; ++q)
        if (round == 0 || S.grew[q]) grid_.gather(pos(act[S.act[q]]), rho[S.act[q]], S.picked, S.sel);
      std::sort(S.sel.begin() + std::ptrdiff_t(before), S.sel.end());
      if (!insert_round(S, before, round, pos, [](const Vec3& x) { return Point(x[0], x[1], x[2]); })) break;
      for (auto c = S.dt.all_cells_begin(); c != S.dt.all_cells_end(); ++c) c->info() = -1;
      // Number the tetrahedra around the active points; their circumcentres; the certificate.
      S.cc.clear();
      S.certified = true;
      for (int q = 0; q < nsa; ++q) {
        const int k = S.act[q];
        const VH vp = S.vh[act[k]];
        const Vec3& xp = pos(act[k]);
        // A ghost image T(a) of an active cell needs only its tetrahedra with an inactive generator s
        // whose face with it is taken from s's side (canonical(s, a, T)).
        const int pa = source(act[k]);
        const GhostTransform* Tp = act[k] >= n ? &transforms_[ghosts_.transform[act[k] - n]] : nullptr;
        auto needed = [&](CH c) {
          if (!Tp) return true;
          for (int i = 0; i < 4; ++i) {
            if (S.dt.is_infinite(c->vertex(i))) continue;
            const int sv = c->vertex(i)->info();
            if (sv < n && !active[sv] && canonical(sv, pa, *Tp)) return true;
          }
          return false;
        };
        S.star.clear();
        S.dt.incident_cells(vp, std::back_inserter(S.star));
        bool ok = true;
        for (const CH c : S.star) {
          if (!needed(c)) continue;
          if (S.dt.is_infinite(c)) {
            ok = false;
            break;
          }
          if (c->info() < 0) {
            c->info() = int(S.cc.size());
            Vec3 x;
            if (!circumcentre(c, x)) {
              x = exact_circumcentre(c);
              ++S.exact;
            }
            S.cc.push_back(x);
          }
          const Vec3& x = S.cc[c->info()];
          int i0 = 0;  // the radius from the vertex of least id, as the ghost check measures it
          for (int i = 1; i < 4; ++i)
            if (c->vertex(i)->info() < c->vertex(i0)->info()) i0 = i;
          const double R = norm(x - to_vec(c->vertex(i0)->point()));
          if (!(norm(x - xp) + R <= rho[k])) ok = false;
        }
        grow_search(S, q, ok, rho[k], search_factor_[pa]);
      }
    }
    for (const int id : S.sel) S.picked[id] = 0;
    if (!S.certified || !S.edges_ok) continue;
    // The ghost check of the whole build, on the tetrahedra used here.
    for (auto c = S.dt.finite_cells_begin(); c != S.dt.finite_cells_end() && S.ghosts_ok; ++c) {
      if (c->info() < 0) continue;
      bool real = false;
      int i0 = 0;
      for (int i = 0; i < 4; ++i) {
        real = real || c->vertex(i)->info() < n;
        if (c->vertex(i)->info() < c->vertex(i0)->info()) i0 = i;
      }
      if (!real) continue;
      const Vec3& x = S.cc[c->info()];
      const double rad = norm(x - to_vec(c->vertex(i0)->point()));
      for (int k = 0; k < 3; ++k)
        if (!(x[k] - rad > plo[k] && x[k] + rad < phi[k])) S.ghosts_ok = false;
    }
    if (!S.ghosts_ok) continue;
    // The faces of the slab's active cells, each from the side the whole build takes it from.
    std::vector<char>& seen = S.picked;  // reused: by point id, cleared after each generator
    std::vector<int> touched;
    auto emit = [&](long long owner, long long key, VH va, VH vb, CH c) {
      LocalSlab3D::Rec rec{owner, key, Face{}};
      if (edge_face_in(S.cc, va, vb, c, n, S.q, rec.f)) S.faces.push_back(rec);
    };
    for (int q = 0; q < nsa && S.edges_ok; ++q) {
      const int a = act[S.act[q]];
      if (a >= n) continue;
      const VH va = S.vh[a];
      S.star.clear();
      S.dt.incident_cells(va, std::back_inserter(S.star));
      touched.clear();
      for (const CH c : S.star)
        for (int j = 0; j < 4; ++j) {
          const VH w = c->vertex(j);
          const int iw = w->info();
          if (iw == a || seen[iw]) continue;
          seen[iw] = 1;
          touched.push_back(iw);
          if (iw < n) {
            if (iw > a)
              emit(a, (long long)iw * 64, va, w, c);
            else if (!active[iw])
              emit(iw, (long long)a * 64, w, va, c);
            continue;
          }
          const int sv = ghosts_.source[iw - n], t = ghosts_.transform[iw - n];
          if (!transforms_[t].translation() || canonical(a, sv, transforms_[t])) {
            emit(a, (long long)sv * 64 + t, va, w, c);
          } else if (!active[sv]) {
            // Stored from sv's side, around its edge to a's image under T^-1.
            const auto [key, img] = images_.inverse_image(a, t);
            CH ce;
            int i1, i2;
            if (img < 0 || !S.dt.is_edge(S.vh[sv], S.vh[img], ce, i1, i2)) {
              S.edges_ok = false;  // not expected: the whole build has this face around that edge
              break;
            }
            emit(sv, key, S.vh[sv], S.vh[img], ce);
          }
        }
      for (const int id : touched) seen[id] = 0;
    }
  }
  const auto [ok, ghosts_ok] = slabs_outcome(slabs_, ns, *this);
  if (!ok) return try_build(r, m);  // a search kept growing, or an unexpected edge: the whole mesh
  if (!ghosts_ok) return false;     // the ghost layer grows, as for the whole build
  m.start(3, transforms_, n, std::size_t(ng));
  // the slabs' faces in (cell, key) order, as the whole build emits them (an inactive owner's may come
  // from several slabs)
  face_order_.build(n, slabs_, ns, false, m.faces);
  m.triangulation_bytes = grid_.bytes() + face_order_.bytes() + ghosts_.x.capacity() * (sizeof(Vec3) + 2 * sizeof(int));
  for (int g = 0; g < ns; ++g) {
    const LocalSlab3D& S = slabs_[g];
    m.triangulation_bytes += S.dt.number_of_vertices() * sizeof(LocalSlab3D::DT::Vertex) +
                             S.dt.number_of_cells() * sizeof(LocalSlab3D::DT::Cell) + S.picked.capacity() +
                             S.vh.capacity() * sizeof(S.vh[0]) + S.cc.capacity() * sizeof(Vec3) +
                             S.faces.capacity() * sizeof(S.faces[0]);
  }
  for (int g = 0; g < ns; ++g) slabs_[g].dt = LocalSlab3D::DT();
  finish_cells(r, m, &active);
  return true;
}

}  // namespace
}  // namespace hb::voronoi
