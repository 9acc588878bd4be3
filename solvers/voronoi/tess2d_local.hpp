// The 2D mesh of the active cells only (Tessellator2D::build_local), for individual time steps, as the
// 3D one (tess3d_local.hpp, whose comment has the argument): the points within a search radius of the
// active generators and of their periodic images are triangulated alone, and the result is certified
// (every triangle around an active point has its circumcircle inside the point's search disc, else
// the disc grows by 1.5 and the new points are added). As in 3D, the faces are the whole build's
// bits: both compute each circumcentre from its vertex of least id and sum a cell's fan from the same
// triangle (tess2d.cpp), every face is taken from the side the whole build takes it from, and the faces
// are in (cell, key) order as the whole build stores them.
//
// With several threads the active cells are split into slabs along x, one per thread, each
// triangulated and certified alone; the faces and cells do not depend on the split. With every cell
// active this is the whole mesh built in parallel (CGAL's 2D triangulation has no parallel insert):
// Tessellator2D::build uses it from the second build on. Part of the one translation unit tess2d.cpp,
// included after the class and tess2d_slab.hpp (one slab's build).
#pragma once

namespace hb::voronoi {
namespace {

bool Tessellator2D::try_build_local(const std::vector<Vec3>& r, const std::vector<char>& active, Mesh& m) {
  const int n = int(r.size());
  make_ghosts(scene_, transforms_, r, ghost_width, ghosts_);
  const int ng = int(ghosts_.x.size()), np = n + ng;
  auto source = [&](int id) { return id < n ? id : ghosts_.source[id - n]; };
  std::vector<int>& act = act_pts_;
  std::vector<double>& rho = search_;
  // Every cell active (the whole mesh in slabs): a slab takes every point within a margin of its x range,
  // and no image of a cell needs its triangles (no face is taken from an inactive side). Otherwise the
  // points within a search radius of each active point (point_grid.hpp).
  const bool band = std::find(active.begin(), active.end(), 0) == active.end();
  if (band) {
    act.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) act[i] = i;
  } else {
    start_local_search(2, scene_, transforms_, ghosts_, r, active, ghost_width, radius_hint, kSearch2D, search_factor_,
                       act, rho, grid_);
  }
  const int na = int(act.size());
  const double spacing = std::sqrt(scene_.volume() / std::max(n, 1));
  // Slabs along x by the active cells' generators (an image goes with its cell).
  const int ns = std::max(1, std::min(omp_get_max_threads(), na / kGroupMin2D));
  if (int(slabs_.size()) < ns) slabs_.resize(std::size_t(ns));
  {
    // the slab boundaries at the (x, index) quantiles of the active generators
    std::vector<std::pair<double, int>>& xs = slab_x_;
    xs.clear();
    for (int i = 0; i < n; ++i)
      if (active[i]) xs.push_back({r[i][0], i});
    slab_of_.resize(std::size_t(n));
    std::size_t lo = 0;
    for (int g = 0; g < ns; ++g) {
      const std::size_t hi = xs.size() * std::size_t(g + 1) / std::size_t(ns);
      if (hi < xs.size()) std::nth_element(xs.begin() + std::ptrdiff_t(lo), xs.begin() + std::ptrdiff_t(hi), xs.end());
      for (std::size_t q = lo; q < hi; ++q) slab_of_[xs[q].second] = g;
      lo = hi;
    }
    for (int g = 0; g < ns; ++g) slabs_[g].act.clear();
    for (int k = 0; k < na; ++k) slabs_[slab_of_[source(act[k])]].act.push_back(k);
  }
  if (!band) images_.build(ghosts_, transforms_, active);  // the periodic faces taken from an inactive side
  const double lo0 = scene_.box.lo[0] - ghost_width, hi0 = scene_.box.hi[0] + ghost_width;
  const double lo1 = scene_.box.lo[1] - ghost_width, hi1 = scene_.box.hi[1] + ghost_width;
  ++local_builds;
  radius_hint.resize(std::size_t(n));
  const LocalInput2D in{&r, &active, n, np, band, lo0, hi0, lo1, hi1, spacing};
#pragma omp parallel for schedule(static, 1) num_threads(ns) if (ns > 1)
  for (int g = 0; g < ns; ++g) slab_build(slabs_[g], in);
  const auto [ok, ghosts_ok] = slabs_outcome(slabs_, ns, *this);
  if (!ok) return try_build(r, m);  // a search kept growing, or an unexpected edge: the whole mesh
  if (!ghosts_ok) return false;     // the ghost layer grows, as for the whole build
  m.start(2, transforms_, n, std::size_t(ng));
  int bad = -1;  // the cell of least index with no positive area, whatever the split
  for (int g = 0; g < ns; ++g)
    for (const LocalSlab2D::Cell& c : slabs_[g].cells)
      if (!(c.area > 0) && (bad < 0 || c.i < bad)) bad = c.i;
  if (bad >= 0)
    for (const LocalSlab2D::Cell& c : slabs_[slab_of_[bad]].cells)
      if (c.i == bad) fail_cell_volume(c.i, r[c.i], c.area);
  face_order_.build(n, slabs_, ns, band, m.faces);  // in a band build each cell's faces come from its slab
#pragma omp parallel for schedule(static, 1) num_threads(ns) if (ns > 1)
  for (int g = 0; g < ns; ++g)
    for (const LocalSlab2D::Cell& c : slabs_[g].cells) {
      m.volume[c.i] = c.area;
      m.centroid[c.i] = c.centroid;
      m.max_face_angle[c.i] = c.amax;
      radius_hint[c.i] = std::sqrt(c.area / M_PI);
    }
  m.triangulation_bytes = grid_.bytes() + face_order_.bytes() + ghosts_.x.capacity() * (sizeof(Vec3) + 2 * sizeof(int));
  for (int g = 0; g < ns; ++g) {
    const LocalSlab2D& S = slabs_[g];
    m.triangulation_bytes += S.dt.number_of_vertices() * sizeof(DT::Vertex) +
                             S.dt.number_of_faces() * sizeof(DT::Face) + S.pts.capacity() * sizeof(S.pts[0]) +
                             S.picked.capacity() + S.vh.capacity() * sizeof(S.vh[0]) +
                             S.cc.capacity() * sizeof(S.cc[0]) + S.faces.capacity() * sizeof(S.faces[0]);
  }
  m.build_cell_lists();
  return true;
}

}  // namespace
}  // namespace hb::voronoi
