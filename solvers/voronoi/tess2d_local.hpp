// The 2D mesh of the active cells only (Tessellator2D::build_local), for individual time steps, as the
// 3D one (tess3d_local.hpp, whose comment has the argument): the points within a search radius of the
// active generators and of their periodic images are triangulated alone, and the result is certified
// (every triangle around an active point has its circumcircle inside the point's search disc, else
// the disc grows by 1.5 and the new points are added). As in 3D, the faces are the whole build's
// bits: both compute each circumcentre from its vertex of least id and sum a cell's fan from the same
// triangle (tess2d.cpp), every face is taken from the side the whole build takes it from, and the faces
// are in (cell, key) order as the whole build stores them. Part of the one translation unit tess2d.cpp, included after the class.
#pragma once

namespace hb::voronoi {
namespace {

constexpr double kSearch2D = 3.5;  // the first search radius, in cell radii

bool Tessellator2D::try_build_local(const std::vector<Vec3>& r, const std::vector<char>& active, Mesh& m) {
  const int n = int(r.size());
  make_ghosts(scene_, transforms_, r, ghost_width, ghosts_);
  const int ng = int(ghosts_.x.size()), np = n + ng;
  auto pos = [&](int id) -> const Vec3& { return id < n ? r[id] : ghosts_.x[id - n]; };
  auto source = [&](int id) { return id < n ? id : ghosts_.source[id - n]; };
  std::vector<int>& act = act_pts_;
  std::vector<double>& rho = search_;
  start_local_search(2, scene_, transforms_, ghosts_, r, active, ghost_width, radius_hint, kSearch2D, search_factor_,
                     act, rho, grid_);
  const int na = int(act.size());
  picked_.assign(std::size_t(np), 0);
  selected_.clear();
  grew_.assign(std::size_t(na), 0);
  vhl_.resize(std::size_t(np));
  // The circumcentre of a finite triangle (tess2d.cpp), computed once per round: {x, y, R}.
  auto centre = [&](DT::Face_handle f) -> const std::array<double, 3>& {
    if (f->info() < 0) {
      f->info() = int(cc_.size());
      cc_.push_back(circumcentre(f));
    }
    return cc_[f->info()];
  };
  constexpr int kRounds = 12;
  ++local_builds;
  bool certified = false;
  for (int round = 0; round < kRounds && !certified; ++round) {
    std::vector<int>& sel = selected_;
    const std::size_t before = sel.size();
    for (int k = 0; k < na; ++k)
      if (round == 0 || grew_[k]) grid_.gather(pos(act[k]), rho[k], picked_, sel);
    std::sort(sel.begin() + std::ptrdiff_t(before), sel.end());
    ++local_rounds;
    local_points += std::int64_t(sel.size() - before);
    pts_.clear();
    for (std::size_t q = before; q < sel.size(); ++q) pts_.emplace_back(Point(pos(sel[q])[0], pos(sel[q])[1]), sel[q]);
    if (round == 0) dt_ = DT();
    dt_.insert(pts_.begin(), pts_.end());
    if (dt_.number_of_vertices() != sel.size()) {
      FailureInfo f;
      f.quantity = "duplicate_generator";
      f.value = double(sel.size() - dt_.number_of_vertices());
      throw NumericalFailure(f);
    }
    for (auto v = dt_.finite_vertices_begin(); v != dt_.finite_vertices_end(); ++v) vhl_[v->info()] = v;
    for (auto f = dt_.all_faces_begin(); f != dt_.all_faces_end(); ++f) f->info() = -1;
    cc_.clear();
    certified = true;
    for (int k = 0; k < na; ++k) {
      const DT::Vertex_handle vp = vhl_[act[k]];
      const Vec3& xp = pos(act[k]);
      // A ghost image T(a) of an active cell needs only its triangles with an inactive generator s
      // whose face with it is taken from s's side (canonical(s, a, T)).
      const int pa = source(act[k]);
      const GhostTransform* Tp = act[k] >= n ? &transforms_[ghosts_.transform[act[k] - n]] : nullptr;
      bool ok = true;
      DT::Face_circulator fc = dt_.incident_faces(vp), done = fc;
      do {
        bool needed = !Tp;
        for (int i = 0; i < 3 && !needed; ++i) {
          if (dt_.is_infinite(fc->vertex(i))) continue;
          const int s = fc->vertex(i)->info();
          needed = s < n && !active[s] && canonical(s, pa, *Tp);
        }
        if (!needed) continue;
        if (dt_.is_infinite(fc)) {
          ok = false;
          break;
        }
        const std::array<double, 3>& c = centre(fc);
        if (!(std::hypot(c[0] - xp[0], c[1] - xp[1]) + c[2] <= rho[k])) ok = false;
      } while (++fc != done);
      grew_[k] = !ok;
      if (!ok) {
        rho[k] *= 1.5;
        search_factor_[pa] *= 1.5;
        certified = false;
      }
    }
  }
  for (const int id : selected_) picked_[id] = 0;
  if (!certified) return try_build(r, m);  // the search kept growing: the whole mesh instead
  // The ghost check of the whole build, on the triangles with a real vertex used here.
  const double lo0 = scene_.box.lo[0] - ghost_width, hi0 = scene_.box.hi[0] + ghost_width;
  const double lo1 = scene_.box.lo[1] - ghost_width, hi1 = scene_.box.hi[1] + ghost_width;
  for (auto f = dt_.finite_faces_begin(); f != dt_.finite_faces_end(); ++f) {
    if (f->info() < 0) continue;
    if (!(f->vertex(0)->info() < n || f->vertex(1)->info() < n || f->vertex(2)->info() < n)) continue;
    const std::array<double, 3>& c = cc_[f->info()];
    const double rad = c[2];
    if (!(c[0] - rad > lo0 && c[0] + rad < hi0 && c[1] - rad > lo1 && c[1] + rad < hi1)) return false;
  }
  images_.build(ghosts_, transforms_, active);
  // Face records: the owner's vertex, the far vertex, and the owner's triangle f with the far vertex
  // at cw of the owner (the face runs from f's circumcentre to that of the triangle across the edge).
  struct Rec {
    long long owner, key;
    DT::Vertex_handle vo, vf;
    DT::Face_handle f;
  };
  std::vector<Rec> recs;
  auto owner_face = [&](DT::Vertex_handle vo, DT::Vertex_handle vf, DT::Face_handle& out) {
    DT::Face_handle fr;
    int i;
    if (!dt_.is_edge(vo, vf, fr, i)) return false;
    for (DT::Face_handle g : {fr, fr->neighbor(i)}) {
      const int j = g->index(vo);
      if (g->vertex(cw(j)) == vf) {
        out = g;
        return true;
      }
    }
    return false;
  };
  for (int a = 0; a < n; ++a) {
    if (!active[a]) continue;
    const DT::Vertex_handle va = vhl_[a];
    DT::Face_circulator fc = dt_.incident_faces(va), done = fc;
    do {
      const DT::Face_handle f = fc;
      const int iv = f->index(va);
      const DT::Vertex_handle u = f->vertex(cw(iv));
      const int iu = u->info();
      if (iu < n) {
        if (iu > a) {
          recs.push_back({a, (long long)iu * 64, va, u, f});
        } else if (!active[iu]) {
          recs.push_back({iu, (long long)a * 64, u, va, f->neighbor(ccw(iv))});
        }
        continue;
      }
      const int s = ghosts_.source[iu - n], t = ghosts_.transform[iu - n];
      if (!transforms_[t].translation() || canonical(a, s, transforms_[t])) {
        recs.push_back({a, (long long)s * 64 + t, va, u, f});
      } else if (!active[s]) {
        const auto [key, img] = images_.inverse_image(a, t);
        DT::Face_handle g;
        if (img < 0 || !owner_face(vhl_[s], vhl_[img], g))
          return try_build(r, m);  // not expected: the whole build has this face around that edge
        recs.push_back({s, key, vhl_[s], vhl_[img], g});
      }
    } while (++fc != done);
  }
  std::sort(recs.begin(), recs.end(),
            [](const Rec& x, const Rec& y) { return x.owner != y.owner ? x.owner < y.owner : x.key < y.key; });
  m.dim = 2;
  m.transforms = transforms_;
  m.volume.assign(n, 0.0);
  m.centroid.assign(n, Vec3{0, 0, 0});
  m.max_face_angle.assign(n, 0.0);
  m.ghosts = std::size_t(ng);
  m.faces.clear();
  for (const Rec& q : recs) {
    const double px = q.vo->point().x(), py = q.vo->point().y();
    const std::array<double, 3>& c0 = cc_[q.f->info()];
    const std::array<double, 3>& c1 = cc_[q.f->neighbor(ccw(q.f->index(q.vo)))->info()];
    const double x0 = c0[0] - px, y0 = c0[1] - py, x1 = c1[0] - px, y1 = c1[1] - py;
    const double ex = x1 - x0, ey = y1 - y0;
    const double len = std::sqrt(ex * ex + ey * ey);
    const double dx = q.vf->point().x() - px, dy = q.vf->point().y() - py;
    const double dist = std::sqrt(dx * dx + dy * dy);
    if (!(len > 1e-10 * dist)) continue;
    const int j = q.vf->info();
    Face fc;
    fc.a = int(q.owner);
    fc.b = j < n ? j : ghosts_.source[j - n];
    fc.t = j < n ? 0 : ghosts_.transform[j - n];
    fc.area = len;
    fc.centroid = {px + 0.5 * (x0 + x1), py + 0.5 * (y0 + y1), 0};
    fc.normal = {dx / dist, dy / dist, 0};
    m.faces.push_back(fc);
  }
  // The active cells' areas, centroids and face angles from the fan of their circumcentres, as the
  // whole build.
  for (int i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const DT::Vertex_handle v = vhl_[i];
    const double px = r[i][0], py = r[i][1];
    double area = 0, sx = 0, sy = 0, amax = 0;
    const DT::Face_handle f0 = fan_start(dt_, v);  // the whole build's order (tess2d.cpp)
    DT::Face_handle f = f0;
    do {
      const int iv = f->index(v);
      const DT::Face_handle next = f->neighbor(ccw(iv));
      const DT::Vertex_handle u = f->vertex(cw(iv));
      const std::array<double, 3>& c0 = cc_[f->info()];
      const std::array<double, 3>& c1 = cc_[next->info()];
      const double x0 = c0[0] - px, y0 = c0[1] - py, x1 = c1[0] - px, y1 = c1[1] - py;
      const double a = 0.5 * (x0 * y1 - x1 * y0);
      area += a;
      sx += a * (x0 + x1) * (1.0 / 3.0);
      sy += a * (y0 + y1) * (1.0 / 3.0);
      const double ex = x1 - x0, ey = y1 - y0;
      const double dx = u->point().x() - px, dy = u->point().y() - py;
      amax = std::max(amax, std::sqrt(ex * ex + ey * ey) / std::sqrt(dx * dx + dy * dy));
      f = next;
    } while (f != f0);
    if (!(area > 0)) fail_cell_volume(i, r[i], area);
    m.volume[i] = area;
    m.centroid[i] = {px + sx / area, py + sy / area, 0};
    m.max_face_angle[i] = amax;
    radius_hint[i] = std::sqrt(area / M_PI);
  }
  m.build_cell_lists();
  m.triangulation_bytes = dt_.number_of_vertices() * sizeof(DT::Vertex) + dt_.number_of_faces() * sizeof(DT::Face) +
                          pts_.capacity() * sizeof(pts_[0]) + grid_.bytes() + picked_.capacity() +
                          vhl_.capacity() * sizeof(vhl_[0]) + cc_.capacity() * sizeof(cc_[0]);
  return true;
}

}  // namespace
}  // namespace hb::voronoi
