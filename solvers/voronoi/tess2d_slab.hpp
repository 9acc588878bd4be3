// One slab of a 2D local build (tess2d_local.hpp): its points, triangulation, certificate, faces and
// cells, alone on its thread. Part of the one translation unit tess2d.cpp, included after the class.
#pragma once

namespace hb::voronoi {
namespace {

void Tessellator2D::slab_build(LocalSlab2D& S, const LocalInput2D& in) {
  const std::vector<Vec3>& r = *in.r;
  const std::vector<char>& active = *in.active;
  const int n = in.n, np = in.np;
  const std::vector<int>& act = act_pts_;
  std::vector<double>& rho = search_;
  auto pos = [&](int id) -> const Vec3& { return id < n ? r[id] : ghosts_.x[id - n]; };
  auto source = [&](int id) { return id < n ? id : ghosts_.source[id - n]; };
  const int nsa = int(S.act.size());
  reset_slab(S, np);
  // The circumcentre of a finite triangle (tess2d.cpp), computed once per round: {x, y, R}; and the
  // ghost check of the whole build on it (every triangle centred here has a real vertex).
  auto centre = [&](DT::Face_handle f) -> const std::array<double, 3>& {
    if (f->info() < 0) {
      f->info() = int(S.cc.size());
      const std::array<double, 3> c = circumcentre(f);
      if (!(c[0] - c[2] > in.lo0 && c[0] + c[2] < in.hi0 && c[1] - c[2] > in.lo1 && c[1] + c[2] < in.hi1))
        S.ghosts_ok = false;
      S.cc.push_back(c);
    }
    return S.cc[f->info()];
  };
  if (in.band) {
    S.lo = std::numeric_limits<double>::max();
    S.hi = std::numeric_limits<double>::lowest();
    for (const int k : S.act) {
      S.lo = std::min(S.lo, r[act[k]][0]);
      S.hi = std::max(S.hi, r[act[k]][0]);
    }
    S.margin = std::max(S.margin, kSearch2D * in.spacing);  // kept from build to build
  }
  constexpr int kRounds = 12;
  for (int round = 0; round < kRounds && !S.certified; ++round) {
    const std::size_t before = S.sel.size();
    if (in.band) {
      const double xl = S.lo - S.margin, xh = S.hi + S.margin;
      for (int id = 0; id < np; ++id)
        if (!S.picked[id] && pos(id)[0] >= xl && pos(id)[0] <= xh) {
          S.picked[id] = 1;
          S.sel.push_back(id);
        }
    } else {
      for (int q = 0; q < nsa; ++q)
        if (round == 0 || S.grew[q]) grid_.gather(pos(act[S.act[q]]), rho[S.act[q]], S.picked, S.sel);
      std::sort(S.sel.begin() + std::ptrdiff_t(before), S.sel.end());
    }
    if (!insert_round(S, before, round, pos, [](const Vec3& x) { return Point(x[0], x[1]); })) break;
    for (auto f = S.dt.all_faces_begin(); f != S.dt.all_faces_end(); ++f) f->info() = -1;
    S.cc.clear();
    S.ghosts_ok = true;
    if (in.band) {
      // The certificate in the pass over the cells: every point of the full set inside a circumcircle
      // of an active point's triangle lies in the band [lo - margin, hi + margin] if the circle does.
      S.certified = cells_and_faces(S, in, centre);
      if (!S.certified) S.margin *= 1.5;
      continue;
    }
    S.certified = true;
    for (int q = 0; q < nsa; ++q) {
      const int k = S.act[q];
      const DT::Vertex_handle vp = S.vh[act[k]];
      const Vec3& xp = pos(act[k]);
      // A ghost image T(a) of an active cell needs only its triangles with an inactive generator s
      // whose face with it is taken from s's side (canonical(s, a, T)).
      const int pa = source(act[k]);
      const GhostTransform* Tp = act[k] >= n ? &transforms_[ghosts_.transform[act[k] - n]] : nullptr;
      bool ok = true;
      DT::Face_circulator fc = S.dt.incident_faces(vp), done = fc;
      do {
        bool needed = !Tp;
        for (int i = 0; i < 3 && !needed; ++i) {
          if (S.dt.is_infinite(fc->vertex(i))) continue;
          const int sv = fc->vertex(i)->info();
          needed = sv < n && !active[sv] && canonical(sv, pa, *Tp);
        }
        if (!needed) continue;
        if (S.dt.is_infinite(fc)) {
          ok = false;
          break;
        }
        const std::array<double, 3>& c = centre(fc);
        const double dx = c[0] - xp[0], dy = c[1] - xp[1];
        if (!(std::sqrt(dx * dx + dy * dy) + c[2] <= rho[k])) ok = false;
      } while (++fc != done);
      grow_search(S, q, ok, rho[k], search_factor_[pa]);
    }
  }
  for (const int id : S.sel) S.picked[id] = 0;
  if (!S.certified || !S.edges_ok || !S.ghosts_ok || in.band) return;
  cells_and_faces(S, in, centre);
}

// The faces and cells of the slab's active generators, each face from the side the whole build takes
// it from; in a band build, false (the caller grows the band) where a triangle around one is infinite
// or its circumcircle leaves the band.
template <class Centre>
bool Tessellator2D::cells_and_faces(LocalSlab2D& S, const LocalInput2D& in, Centre& centre) {
  const std::vector<Vec3>& r = *in.r;
  const std::vector<char>& active = *in.active;
  const int n = in.n;
  const std::vector<int>& act = act_pts_;
  S.faces.clear();
  S.cells.clear();
  // A face from the owner's vertex vo, the far vertex vf and the owner's triangle f with vf at cw of
  // vo (it runs from f's circumcentre to that of the triangle across the edge), as the whole build.
  auto emit = [&](long long owner, long long key, DT::Vertex_handle vo, DT::Vertex_handle vf, DT::Face_handle f) {
    const double px = vo->point().x(), py = vo->point().y();
    const std::array<double, 3>& c0 = centre(f);
    const std::array<double, 3>& c1 = centre(f->neighbor(ccw(f->index(vo))));
    const double x0 = c0[0] - px, y0 = c0[1] - py, x1 = c1[0] - px, y1 = c1[1] - py;
    const double ex = x1 - x0, ey = y1 - y0;
    const double len = std::sqrt(ex * ex + ey * ey);
    const double dx = vf->point().x() - px, dy = vf->point().y() - py;
    const double dist = std::sqrt(dx * dx + dy * dy);
    if (!(len > 1e-10 * dist)) return;
    const int j = vf->info();
    LocalSlab2D::Rec rec{owner, key, Face{}};
    rec.f.a = int(owner);
    rec.f.b = j < n ? j : ghosts_.source[j - n];
    rec.f.t = j < n ? 0 : ghosts_.transform[j - n];
    rec.f.area = len;
    rec.f.centroid = {px + 0.5 * (x0 + x1), py + 0.5 * (y0 + y1), 0};
    rec.f.normal = {dx / dist, dy / dist, 0};
    S.faces.push_back(rec);
  };
  auto owner_face = [&](DT::Vertex_handle vo, DT::Vertex_handle vf, DT::Face_handle& out) {
    DT::Face_handle fr;
    int i;
    if (!S.dt.is_edge(vo, vf, fr, i)) return false;
    for (DT::Face_handle h : {fr, fr->neighbor(i)}) {
      const int j = h->index(vo);
      if (h->vertex(cw(j)) == vf) {
        out = h;
        return true;
      }
    }
    return false;
  };
  const double xl = S.lo - S.margin, xh = S.hi + S.margin;
  for (const int k : S.act) {
    const int a = act[k];
    if (a >= n) continue;
    const DT::Vertex_handle va = S.vh[a];
    const DT::Face_handle f0 = fan_start(S.dt, va);  // the whole build's order (tess2d.cpp)
    if (in.band) {
      DT::Face_handle g = f0;
      do {
        if (S.dt.is_infinite(g)) return false;
        const std::array<double, 3>& c = centre(g);
        if (!(c[0] - c[2] >= xl && c[0] + c[2] <= xh)) return false;
        g = g->neighbor(ccw(g->index(va)));
      } while (g != f0);
    }
    const double px = r[a][0], py = r[a][1];
    double area = 0, sx = 0, sy = 0, amax = 0;
    DT::Face_handle f = f0;
    do {
      const int iv = f->index(va);
      const DT::Face_handle next = f->neighbor(ccw(iv));
      const DT::Vertex_handle u = f->vertex(cw(iv));
      const int iu = u->info();
      if (iu < n) {
        if (iu > a)
          emit(a, (long long)iu * 64, va, u, f);
        else if (!active[iu])
          emit(iu, (long long)a * 64, u, va, next);
      } else {
        const int sv = ghosts_.source[iu - n], t = ghosts_.transform[iu - n];
        if (!transforms_[t].translation() || canonical(a, sv, transforms_[t])) {
          emit(a, (long long)sv * 64 + t, va, u, f);
        } else if (!active[sv]) {
          const auto [key, img] = images_.inverse_image(a, t);
          DT::Face_handle h;
          if (img < 0 || !owner_face(S.vh[sv], S.vh[img], h)) {
            S.edges_ok = false;  // not expected: the whole build has this face around that edge
            return true;
          }
          emit(sv, key, S.vh[sv], S.vh[img], h);
        }
      }
      // the cell's area, centroid and face angle from the fan of its circumcentres
      const std::array<double, 3>& c0 = centre(f);
      const std::array<double, 3>& c1 = centre(next);
      const double x0 = c0[0] - px, y0 = c0[1] - py, x1 = c1[0] - px, y1 = c1[1] - py;
      const double ar = 0.5 * (x0 * y1 - x1 * y0);
      area += ar;
      sx += ar * (x0 + x1) * (1.0 / 3.0);
      sy += ar * (y0 + y1) * (1.0 / 3.0);
      const double ex = x1 - x0, ey = y1 - y0;
      const double dx = u->point().x() - px, dy = u->point().y() - py;
      amax = std::max(amax, std::sqrt(ex * ex + ey * ey) / std::sqrt(dx * dx + dy * dy));
      f = next;
    } while (f != f0);
    S.cells.push_back({a, area, {px + sx / area, py + sy / area, 0}, amax});
  }
  return true;
}

}  // namespace
}  // namespace hb::voronoi
