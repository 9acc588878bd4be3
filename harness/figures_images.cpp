// Images of a plane: Sedov log u slice (thesis Fig. 5.4), KHI density at t = 2.1 / 4.2 / 8.4
// (Figs. 5.5-5.6), blob density slices (Fig. 5.7). Elements in the plane (in 3D a slab one mean
// spacing thick) are binned into a pixel grid of the scene's resolution, each pixel the volume-
// weighted mean of its elements; pixels left empty (particle codes: holes between particles) take
// the mean of filled neighbours. The same code serves cells and particles.
#include <algorithm>
#include <cmath>
#include <functional>

#include "harness/atomic_file.hpp"
#include "harness/report_figures.hpp"
#include "harness/snapshot_io.hpp"

namespace hb {

using json = nlohmann::json;

namespace {

struct Raster {
  int nx = 0, ny = 0;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  std::vector<double> v;  // row-major, NaN = empty
};

struct Plane {
  int h = 0, v = 1;  // axes drawn horizontally and vertically
  int normal = -1;   // 3D: the slab's normal axis; -1 in 2D
  double at = 0;     // slab centre along the normal
};

Raster slice(const Scene& sc, const Snapshot& s, const Plane& p, const std::function<double(std::size_t)>& q) {
  const auto shape = sc.grid_shape();
  Raster R;
  R.nx = shape[p.h];
  R.ny = shape[p.v];
  R.x0 = sc.box.lo[p.h];
  R.x1 = sc.box.hi[p.h];
  R.y0 = sc.box.lo[p.v];
  R.y1 = sc.box.hi[p.v];
  R.v.assign(std::size_t(R.nx) * R.ny, std::nan(""));
  std::vector<double> sum(R.v.size(), 0), wsum(R.v.size(), 0);
  // Half a spacing (plus a hair) either side: with an even N the two cell layers touching the
  // mid-plane both count, symmetric about it.
  const double half = p.normal >= 0 ? 0.5 * sc.box.length(p.normal) / shape[p.normal] * (1 + 1e-6) : 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (p.normal >= 0) {
      double d = s.x[i][p.normal] - p.at;
      if (sc.boundary[p.normal].periodic()) d -= sc.box.length(p.normal) * std::round(d / sc.box.length(p.normal));
      if (std::abs(d) > half) continue;
    }
    const int ix = std::clamp(int((s.x[i][p.h] - R.x0) / (R.x1 - R.x0) * R.nx), 0, R.nx - 1);
    const int iy = std::clamp(int((s.x[i][p.v] - R.y0) / (R.y1 - R.y0) * R.ny), 0, R.ny - 1);
    const std::size_t k = std::size_t(iy) * R.nx + ix;
    sum[k] += s.volume[i] * q(i);
    wsum[k] += s.volume[i];
  }
  for (std::size_t k = 0; k < R.v.size(); ++k)
    if (wsum[k] > 0) R.v[k] = sum[k] / wsum[k];
  for (int pass = 0; pass < 8; ++pass) {
    bool left = false;
    std::vector<double> next = R.v;
    for (int iy = 0; iy < R.ny; ++iy)
      for (int ix = 0; ix < R.nx; ++ix) {
        if (!std::isnan(R.v[std::size_t(iy) * R.nx + ix])) continue;
        double acc = 0;
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int jx = ix + dx, jy = iy + dy;
            if (jx < 0 || jy < 0 || jx >= R.nx || jy >= R.ny) continue;
            const double u = R.v[std::size_t(jy) * R.nx + jx];
            if (!std::isnan(u)) {
              acc += u;
              ++n;
            }
          }
        if (n)
          next[std::size_t(iy) * R.nx + ix] = acc / n;
        else
          left = true;
      }
    R.v = std::move(next);
    if (!left) break;
  }
  return R;
}

// gnuplot `with image` input: "x y value" lines, a blank line after each scan line.
void write_raster(const std::string& path, const Raster& R, const std::string& header) {
  std::string s = "# " + header + "\n";
  char buf[96];
  for (int iy = 0; iy < R.ny; ++iy) {
    for (int ix = 0; ix < R.nx; ++ix) {
      const double v = R.v[std::size_t(iy) * R.nx + ix];
      std::snprintf(buf, sizeof buf, "%.6g %.6g %.6g\n", R.x0 + (ix + 0.5) * (R.x1 - R.x0) / R.nx,
                    R.y0 + (iy + 0.5) * (R.y1 - R.y0) / R.ny, std::isnan(v) ? 0.0 : v);
      s += buf;
    }
    s += "\n";
  }
  write_file_atomic(path, s);
}

struct Frame {
  double t = 0;
  Snapshot snap;
};

// Snapshots of a run at the wanted times that exist (within 1%); the last output if none does.
std::vector<Frame> frames_at(const ReportContext& c, const RunRef& r, const std::vector<double>& times,
                             std::string* why) {
  std::vector<Frame> f;
  if (r.status != "completed" && r.status != "interrupted") {
    *why = "the run " + r.status;
    return f;
  }
  std::vector<double> want = times;
  auto load = [&](double t) {
    double tt = 0;
    const std::string p = snapshot_at(c, r, t, &tt);
    if (p.empty()) return false;
    for (auto& x : f)
      if (x.t == tt) return true;
    try {
      f.push_back({tt, read_snapshot(p)});
    } catch (const std::exception& e) {
      *why = e.what();
      return false;
    }
    return true;
  };
  for (double t : want) load(t);
  if (f.empty() && !load(-1) && why->empty()) *why = "no snapshot was written";
  return f;
}

std::string palette() {
  return "set palette defined (0 '#000004', 1 '#3b0f70', 2 '#8c2981', 3 '#de4968', 4 '#fe9f6d', 5 '#fcfdbf')\n";
}

}  // namespace

void sedov_slice_figures(ReportContext& c, DocSection& s) {
  std::vector<DocFigure> figs;
  for (const std::string scene : {"sedov_thesis", "sedov", "sedov_2d"}) {
    for (const RunRef* r : c.image_runs(scene)) {
      const std::string caption = "Sedov log10 u in the z = centre plane (thesis Fig. 5.4): " + scene + ", " + r->label;
      std::string why;
      auto fr = frames_at(c, *r, {-1}, &why);
      const json R = full_results(c, *r);
      auto sc = scene_of(R);
      if (fr.empty() || !sc) {
        figs.push_back(c.skip(caption, why.empty() ? "the run's scene is unreadable" : why));
        continue;
      }
      Plane p{0, 1, sc->dim == 3 ? 2 : -1, 0.5 * (sc->box.lo[2] + sc->box.hi[2])};
      if (sc->effective.contains("initial") && sc->effective["initial"].contains("centre") && sc->dim == 3)
        p.at = sc->effective["initial"]["centre"][2].get<double>();
      const Snapshot& snap = fr[0].snap;
      const Raster img = slice(*sc, snap, p, [&](std::size_t i) { return std::log10(std::max(snap.u[i], 1e-300)); });
      const std::string base = file_safe(scene) + "_logu_" + file_safe(r->label);
      write_raster(c.fig_path(base + ".dat"), img, "x y log10(u) (" + r->label + ", t = " + fmt_num(fr[0].t) + ")");
      const std::string body = palette() + "set title " +
                               gp_quote(scene + " · " + r->label + " · N=" + std::to_string(r->n) +
                                        " · log10 u · t=" + fmt_num(fr[0].t, 3)) +
                               "\nset size ratio -1\nset xlabel 'position x'\nset ylabel 'position y'\nset cblabel "
                               "'log10 specific internal energy u'\nset xrange [" +
                               fmt_num(img.x0) + ":" + fmt_num(img.x1) + "]\nset yrange [" + fmt_num(img.y0) + ":" +
                               fmt_num(img.y1) + "]\nplot " + gp_quote(base + ".dat") + " u 1:2:3 with image notitle";
      figs.push_back(c.draw(base, caption + ", t=" + fmt_num(fr[0].t, 3), body, 800, 700));
    }
  }
  if (figs.empty()) s.paragraph("Sedov slice (Fig. 5.4): no Sedov run in this sweep.");
  s.figures(figs);
}

void khi_image_figures(ReportContext& c, DocSection& s) {
  std::vector<DocFigure> figs;
  for (const RunRef* r : c.image_runs("kelvin_helmholtz")) {
    const std::string caption =
        "KHI density (thesis Figs. 5.5-5.6): " + r->label + ", N=" + std::to_string(r->n) + "^2";
    std::string why;
    auto fr = frames_at(c, *r, {2.1, 4.2, 8.4}, &why);
    auto sc = scene_of(full_results(c, *r));
    if (fr.empty() || !sc) {
      figs.push_back(c.skip(caption, why.empty() ? "the run's scene is unreadable" : why));
      continue;
    }
    const std::string base = "khi_rho_" + file_safe(r->label);
    std::string body = palette() + "set multiplot layout 1," + std::to_string(fr.size()) + " title " +
                       gp_quote("kelvin_helmholtz · " + r->label + " · N=" + std::to_string(r->n)) +
                       "\nset size ratio -1\nunset key\nset cbrange [0.9:2.1]\nset xrange [0:1]\nset yrange [0:1]\n"
                       "set xlabel 'position x'\nset ylabel 'position y'\nset cblabel 'density'\n";
    std::string times;
    for (std::size_t k = 0; k < fr.size(); ++k) {
      const Snapshot& snap = fr[k].snap;
      const Raster img = slice(*sc, snap, Plane{0, 1, -1, 0}, [&](std::size_t i) { return snap.rho[i]; });
      const std::string dat = base + "_t" + fmt_num(fr[k].t, 3) + ".dat";
      write_raster(c.fig_path(dat), img, "x y rho (" + r->label + ", t = " + fmt_num(fr[k].t) + ")");
      body +=
          "set title " + gp_quote("t = " + fmt_num(fr[k].t, 3)) + "\nplot " + gp_quote(dat) + " u 1:2:3 with image\n";
      times += (times.empty() ? "" : ", ") + fmt_num(fr[k].t, 3);
    }
    body += "unset multiplot";
    figs.push_back(
        c.draw(base, caption + " at t = " + times + " (the thesis shows 2.1, 4.2, 8.4 where the tier runs that far)",
               body, std::max(800, 450 * int(fr.size()) + 100), 480));  // one panel: room for the title
  }
  if (figs.empty()) s.paragraph("KHI images (Figs. 5.5-5.6): no run of `kelvin_helmholtz` in this sweep.");
  s.figures(figs);
}

// Solvers side by side (thesis Figs. 5.5-5.6 compare the methods at one time): one panel grid per
// output time that every configuration reached, one colour scale, the colour bar labelled.
void khi_time_grid_figures(ReportContext& c, DocSection& s) {
  struct Column {
    const RunRef* r;
    std::vector<Frame> fr;
  };
  std::vector<Column> cols;
  std::unique_ptr<Scene> sc;
  for (const RunRef* r : c.image_runs("kelvin_helmholtz")) {
    std::string why;
    auto fr = frames_at(c, *r, {2.1, 4.2, 8.4}, &why);
    auto scr = scene_of(full_results(c, *r));
    if (fr.empty() || !scr) continue;
    if (!sc) sc = std::move(scr);
    cols.push_back({r, std::move(fr)});
  }
  if (cols.size() < 2) return;
  std::vector<DocFigure> figs;
  for (const Frame& f0 : cols[0].fr) {
    const double t = f0.t;
    std::vector<std::pair<const RunRef*, const Snapshot*>> panels;
    for (const Column& col : cols)
      for (const Frame& f : col.fr)
        if (std::abs(f.t - t) <= 1e-9 * std::max(1.0, t)) panels.push_back({col.r, &f.snap});
    if (panels.size() < 2) continue;
    const int ncol = std::min<int>(4, int(panels.size())), nrow = (int(panels.size()) + ncol - 1) / ncol;
    const std::string base = "khi_rho_grid_t" + fmt_num(t, 3);
    std::string body = palette() + "set multiplot layout " + std::to_string(nrow) + "," + std::to_string(ncol) +
                       " title " + gp_quote("kelvin_helmholtz density at t = " + fmt_num(t, 3)) +
                       "\nset size ratio -1\nunset key\nset cbrange [0.9:2.1]\nset xrange [0:1]\nset yrange [0:1]\n"
                       "set xlabel 'position x'\nset ylabel 'position y'\nset cblabel 'density'\n";
    for (auto& [r, snap] : panels) {
      const Raster img = slice(*sc, *snap, Plane{0, 1, -1, 0}, [&](std::size_t i) { return snap->rho[i]; });
      const std::string dat = base + "_" + file_safe(r->label) + ".dat";
      write_raster(c.fig_path(dat), img, "x y rho (" + r->label + ", t = " + fmt_num(t) + ")");
      body += "set title " + gp_quote(r->label + " N=" + std::to_string(r->n)) + "\nplot " + gp_quote(dat) +
              " u 1:2:3 with image\n";
    }
    body += "unset multiplot";
    figs.push_back(c.draw(base, "KHI density at t = " + fmt_num(t, 3) + ", every configuration side by side", body,
                          360 * ncol + 120, 330 * nrow + 60));
  }
  s.figures(figs);
}

namespace {
double tau_kh_of(const json& R) {
  if (R.contains("scene_effective") && R["scene_effective"].contains("metrics"))
    for (auto& m : R["scene_effective"]["metrics"])
      if (m.is_object() && m.contains("tau_kh")) return m["tau_kh"].get<double>();
  return 0;
}
}  // namespace

void blob_slice_figures(ReportContext& c, DocSection& s) {
  std::vector<DocFigure> figs;
  for (const std::string scene : {"blob", "blob_2d"}) {
    for (const RunRef* r : c.image_runs(scene)) {
      const std::string caption =
          "Blob density slice (thesis Fig. 5.7): " + scene + ", " + r->label + ", N=" + std::to_string(r->n);
      const json R = full_results(c, *r);
      auto sc = scene_of(R);
      const double tau = tau_kh_of(R);
      if (!sc || tau <= 0) {
        figs.push_back(c.skip(caption, "the run's scene or tau_KH is unreadable"));
        continue;
      }
      std::string why;
      auto fr = frames_at(c, *r, {0.5 * tau, tau, 2 * tau, 4 * tau}, &why);
      if (fr.empty()) {
        figs.push_back(c.skip(caption, why));
        continue;
      }
      // The wind blows along the last axis; draw it horizontally ("the ambient medium moves to the right").
      const int wind = sc->dim - 1;
      Plane p{wind, sc->dim == 3 ? 1 : 0, sc->dim == 3 ? 0 : -1, 0};
      if (sc->dim == 3) p.at = sc->effective["initial"]["centre"][0].get<double>();
      const std::string base = file_safe(scene) + "_rho_slice_" + file_safe(r->label);
      std::string body = palette() + "set multiplot layout " + std::to_string(fr.size()) + ",1 title " +
                         gp_quote(scene + " · " + r->label + " · N=" + std::to_string(r->n)) +
                         "\nset size ratio -1\nunset key\nset logscale cb\nset cbrange [0.8:12]\n"
                         "set xlabel 'position along the wind'\nset ylabel 'position across it'\nset cblabel "
                         "'density'\n";
      std::string times;
      for (std::size_t k = 0; k < fr.size(); ++k) {
        const Snapshot& snap = fr[k].snap;
        const Raster img = slice(*sc, snap, p, [&](std::size_t i) { return snap.rho[i]; });
        const std::string dat = base + "_t" + fmt_num(fr[k].t / tau, 3) + "tau.dat";
        write_raster(c.fig_path(dat), img,
                     "wind-axis transverse-axis rho (" + r->label + ", t = " + fmt_num(fr[k].t) + ")");
        body += "set title " + gp_quote("t = " + fmt_num(fr[k].t / tau, 3) + " tau_KH") + "\nset xrange [" +
                fmt_num(img.x0) + ":" + fmt_num(img.x1) + "]\nset yrange [" + fmt_num(img.y0) + ":" + fmt_num(img.y1) +
                "]\nplot " + gp_quote(dat) + " u 1:2:3 with image\n";
        times += (times.empty() ? "" : ", ") + fmt_num(fr[k].t / tau, 3);
      }
      body += "unset multiplot";
      figs.push_back(c.draw(base, caption + " at t/tau_KH = " + times, body, 1000, 260 * int(fr.size()) + 60));
    }
  }
  if (figs.empty()) s.paragraph("Blob slices (Fig. 5.7): no run of `blob` or `blob_2d` in this sweep.");
  s.figures(figs);
}

}  // namespace hb
