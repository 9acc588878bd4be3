// Profiles against the exact solution: Sod (thesis Fig. 5.2), Gresho v_phi(r) (Fig. 5.1),
// Sedov rho(r) (Fig. 5.3). Every element is one point, as in the thesis' scatter plots; the exact
// solution is sampled finely along x or along a ray from the centre.
#include <cmath>

#include "harness/report_figures.hpp"
#include "harness/snapshot_io.hpp"

namespace hb {

using json = nlohmann::json;

Vec3 periodic_offset(const Scene& scene, const Vec3& x, const Vec3& centre) {
  Vec3 d = x - centre;
  for (int a = 0; a < scene.dim; ++a)
    if (scene.boundary[a].periodic()) {
      const double L = scene.box.length(a);
      d[a] -= L * std::round(d[a] / L);
    }
  return d;
}

Vec3 centre_of(const Scene& s) {
  Vec3 c{0, 0, 0};
  const json& ic = s.effective.contains("initial") ? s.effective["initial"] : json::object();
  if (ic.contains("centre") && ic["centre"].is_array())
    for (int a = 0; a < s.dim && a < (int)ic["centre"].size(); ++a) c[a] = ic["centre"][a].get<double>();
  else
    for (int a = 0; a < s.dim; ++a) c[a] = 0.5 * (s.box.lo[a] + s.box.hi[a]);
  return c;
}

namespace {

// Every k-th element so a scatter plot stays below ~200k points (3D thesis tiers have millions).
std::size_t stride_for(std::size_t n) { return n > 200000 ? (n + 199999) / 200000 : 1; }

struct Loaded {
  json results;
  std::unique_ptr<Scene> scene;
  Snapshot snap;
  double t = 0;
  std::string why;  // non-empty: not loaded
};

Loaded load_run(const ReportContext& c, const RunRef& r, double t) {
  Loaded L;
  if (r.status != "completed" && r.status != "interrupted") {
    L.why = "the run " + r.status;
    return L;
  }
  const std::string snap = snapshot_at(c, r, t, &L.t);
  if (snap.empty()) {
    L.why = t < 0 ? "no snapshot was written" : "no output at t = " + fmt_num(t);
    return L;
  }
  L.results = full_results(c, r);
  L.scene = scene_of(L.results);
  if (!L.scene) {
    L.why = "the run's results.json has no readable scene";
    return L;
  }
  try {
    L.snap = read_snapshot(snap);
  } catch (const std::exception& e) {
    L.why = e.what();
  }
  return L;
}

std::string title_of(const RunRef& r, double t) {
  return r.scene + " · " + r.label + " · N=" + std::to_string(r.n) + " · t=" + fmt_num(t, 3);
}

}  // namespace

void sod_figures(ReportContext& c, DocSection& s) {
  std::vector<DocFigure> figs;
  for (const RunRef* r : c.tier_runs("sod")) {
    const std::string caption = "Sod (thesis Fig. 5.2): " + r->label + ", N=" + std::to_string(r->n);
    Loaded L = load_run(c, *r, -1);
    if (!L.why.empty()) {
      figs.push_back(c.skip(caption, L.why));
      continue;
    }
    const double g = L.scene->gamma;
    std::vector<double> x, rho, P, v, A;
    for (std::size_t i = 0; i < L.snap.size(); ++i) {
      x.push_back(L.snap.x[i][0]);
      rho.push_back(L.snap.rho[i]);
      P.push_back(L.snap.P[i]);
      v.push_back(L.snap.v[i][0]);
      A.push_back(L.snap.P[i] / std::pow(L.snap.rho[i], g));
    }
    const std::string base = "sod_" + file_safe(r->label);
    write_columns(c.fig_path(base + ".dat"), "x rho P v_x P/rho^gamma (" + r->label + ")", {x, rho, P, v, A});
    std::string exact_plot;
    if (auto ex = L.scene->initial->exact(*L.scene)) {
      std::vector<double> ex_x, ex_rho, ex_P, ex_v, ex_A;
      const double lo = L.scene->box.lo[0], hi = L.scene->box.hi[0];
      for (int k = 0; k <= 2000; ++k) {
        const double xx = lo + (hi - lo) * k / 2000.0;
        const Primitive w = ex->at({xx, 0, 0}, L.t);
        ex_x.push_back(xx);
        ex_rho.push_back(w.rho);
        ex_P.push_back(w.P);
        ex_v.push_back(w.v[0]);
        ex_A.push_back(w.P / std::pow(w.rho, g));
      }
      write_columns(c.fig_path(base + "_exact.dat"), "x rho P v_x P/rho^gamma (exact, t = " + fmt_num(L.t) + ")",
                    {ex_x, ex_rho, ex_P, ex_v, ex_A});
      exact_plot = gp_quote(base + "_exact.dat");
    }
    std::string body = "set multiplot layout 2,2 title " + gp_quote(title_of(*r, L.t)) +
                       "\nset key outside right top\nset xlabel 'position x'\n";
    const char* names[] = {"density", "pressure", "velocity v_x", "entropy P/rho^gamma"};
    for (int q = 0; q < 4; ++q) {
      body += "set ylabel " + gp_quote(names[q]) + "\nplot ";
      if (!exact_plot.empty())
        body += exact_plot + " u 1:" + std::to_string(q + 2) + " w l lw 2 lc rgb '#d62728' t 'exact', ";
      body += gp_quote(base + ".dat") + " u 1:" + std::to_string(q + 2) + " w p pt 7 ps 0.4 lc rgb 'black' t " +
              gp_quote(r->label) + "\n";
    }
    body += "unset multiplot";
    figs.push_back(c.draw(base, caption + ", t=" + fmt_num(L.t, 3) + ": dots are elements, red the exact solution",
                          body, 1000, 750));
  }
  if (figs.empty()) s.paragraph("Sod (Fig. 5.2): no run of `sod` in this sweep.");
  s.figures(figs);
}

void gresho_figures(ReportContext& c, DocSection& s) {
  std::vector<DocFigure> figs;
  const double t_fig = 2.5;  // the thesis' time
  for (const RunRef* r : c.tier_runs("gresho")) {
    const std::string caption = "Gresho v_phi(r) (thesis Fig. 5.1): " + r->label + ", N=" + std::to_string(r->n) + "^2";
    Loaded L = load_run(c, *r, t_fig);
    if (!L.why.empty()) L = load_run(c, *r, -1);  // a tier without t = 2.5: the last output
    if (!L.why.empty()) {
      figs.push_back(c.skip(caption, L.why));
      continue;
    }
    const Vec3 ctr = centre_of(*L.scene);
    std::vector<double> rr, vphi;
    for (std::size_t i = 0; i < L.snap.size(); i += stride_for(L.snap.size())) {
      const Vec3 d = periodic_offset(*L.scene, L.snap.x[i], ctr);
      const double rad = std::hypot(d[0], d[1]);
      rr.push_back(rad);
      vphi.push_back(rad > 0 ? (-d[1] * L.snap.v[i][0] + d[0] * L.snap.v[i][1]) / rad : 0.0);
    }
    const std::string base = "gresho_" + file_safe(r->label);
    write_columns(c.fig_path(base + ".dat"), "r v_phi (" + r->label + ")", {rr, vphi});
    std::string body = "set title " + gp_quote(title_of(*r, L.t)) +
                       "\nset xlabel 'radius r'\nset ylabel 'azimuthal velocity v_phi'\nset xrange [0:0.5]\n"
                       "set yrange [-0.1:1.1]\nset key outside right top\nplot ";
    if (auto ex = L.scene->initial->exact(*L.scene)) {
      std::vector<double> er, ev;
      for (int k = 0; k <= 500; ++k) {
        const double rad = 0.5 * k / 500.0;
        er.push_back(rad);
        ev.push_back(ex->at(ctr + Vec3{rad, 0, 0}, L.t).v[1]);  // on the +x ray, phi-hat = +y
      }
      write_columns(c.fig_path(base + "_exact.dat"), "r v_phi (exact)", {er, ev});
      body += gp_quote(base + "_exact.dat") + " w l lw 2 lc rgb '#d62728' t 'exact', ";
    }
    body += gp_quote(base + ".dat") + " w p pt 7 ps 0.3 lc rgb 'black' t " + gp_quote(r->label);
    figs.push_back(c.draw(base, caption + ", t=" + fmt_num(L.t, 3) + ": every element, red the exact solution", body));
  }
  if (figs.empty()) s.paragraph("Gresho (Fig. 5.1): no run of `gresho` in this sweep.");
  s.figures(figs);
}

void sedov_shock_radius_note(ReportContext& c, DocSection& s);

void sedov_profile_figures(ReportContext& c, DocSection& s) {
  std::vector<DocFigure> figs;
  for (const std::string scene : {"sedov_thesis", "sedov", "sedov_2d"}) {
    for (const RunRef* r : c.tier_runs(scene)) {
      const std::string caption =
          "Sedov rho(r) (thesis Fig. 5.3): " + scene + ", " + r->label + ", N=" + std::to_string(r->n);
      Loaded L = load_run(c, *r, -1);
      if (!L.why.empty()) {
        figs.push_back(c.skip(caption, L.why));
        continue;
      }
      const Vec3 ctr = centre_of(*L.scene);
      const std::size_t k = stride_for(L.snap.size());
      std::vector<double> rr, rho;
      for (std::size_t i = 0; i < L.snap.size(); i += k) {
        rr.push_back(norm(periodic_offset(*L.scene, L.snap.x[i], ctr)));
        rho.push_back(L.snap.rho[i]);
      }
      const std::string base = file_safe(scene) + "_rho_" + file_safe(r->label);
      write_columns(c.fig_path(base + ".dat"),
                    "r rho (" + r->label + (k > 1 ? ", every " + std::to_string(k) + "th element" : "") + ")",
                    {rr, rho});
      const double rmax = 0.5 * L.scene->box.length(0);
      std::string body = "set title " + gp_quote(title_of(*r, L.t)) +
                         "\nset xlabel 'radius r'\nset ylabel 'density'\nset xrange [0:" + fmt_num(rmax) +
                         "]\nset key outside right top\nplot ";
      if (auto ex = L.scene->initial->exact(*L.scene)) {
        std::vector<double> er, erho;
        for (int j = 0; j <= 800; ++j) {
          const double rad = rmax * j / 800.0;
          er.push_back(rad);
          erho.push_back(ex->at(ctr + Vec3{rad, 0, 0}, L.t).rho);
        }
        write_columns(c.fig_path(base + "_exact.dat"), "r rho (exact, Kamm & Timmes)", {er, erho});
        body += gp_quote(base + "_exact.dat") + " w l lw 2 lc rgb '#d62728' t 'exact', ";
      }
      body += gp_quote(base + ".dat") + " w p pt 7 ps 0.25 lc rgb 'black' t " + gp_quote(r->label);
      figs.push_back(c.draw(
          base, caption + ", t=" + fmt_num(L.t, 3) + (k > 1 ? " (every " + std::to_string(k) + "th element)" : ""),
          body));
    }
  }
  if (figs.empty()) s.paragraph("Sedov (Fig. 5.3): no run of `sedov_thesis`, `sedov` or `sedov_2d` in this sweep.");
  s.figures(figs);
  sedov_shock_radius_note(c, s);
}

// The finding the issues' 5% / 3% shock-radius bound ran into (docs/cartesian.md, docs/mfm.md): on
// the binned half-height measure of PROBLEMS.md a captured shock of the schemes that exchange mass
// between elements (cartesian, mfv) sits most of a spacing outside r_s at every resolution (the
// quick tier at 32^3: cartesian 0.82, mfv 0.89 spacings raw), so its relative error falls only as
// 1/N (+6.7% / +3.6% / +1.3% for cartesian at 32^3 / 64^3 / 128^3); mfm's, whose particles carry
// the shock, sits 0.49 out and scores 0.9%. Shown with this sweep's own numbers.
void sedov_shock_radius_note(ReportContext& c, DocSection& s) {
  std::vector<std::string> items;
  for (const RunRef* r : c.tier_runs("sedov")) {
    if (!r->results) continue;
    const double e = run_metric(*r->results, "shock_radius_rel_err");
    const double rs = run_metric(*r->results, "shock_radius");
    if (!std::isfinite(e) || !std::isfinite(rs) || r->n <= 0) continue;
    // r_s = shock_radius / (1 + raw error); the spacing of N elements along the unit box is 1/N
    // (sedov.json: the box is [0, 1]^3)
    const double raw = run_metric(*r->results, "shock_radius_rel_err_raw");
    const double r_exact = std::isfinite(raw) ? rs / (1 + raw) : rs;
    items.push_back(r->label + " N=" + std::to_string(r->n) + ": " + fmt_num(100 * e, 3) +
                    "% against the exact profile binned alike; " +
                    (std::isfinite(raw) ? fmt_num(raw * r_exact * r->n, 2) + " spacings outside r_s"
                                        : std::string("raw offset not recorded")));
  }
  if (items.empty()) return;
  s.paragraph(
      "Sedov shock radius on the binned half-height measure (PROBLEMS.md `shock_radius_rel_err`, normalised by "
      "the exact profile binned alike): the captured shock of the mass-exchanging schemes (cartesian, mfv) lies "
      "most of an element spacing outside r_s at every resolution, so the relative error falls only as 1/N "
      "(cartesian +6.7% / +3.6% / +1.3% at 32^3 / 64^3 / 128^3, docs/cartesian.md); mfm's lies about half a "
      "spacing out, as the exact profile binned alike nearly does too, and its normalised error is small. The "
      "issues' bounds of 5% at 32^3 and 3% at 64^3 are therefore not met by cartesian and mfv: a finding of "
      "the comparison (docs/cartesian.md, docs/mfm.md). This sweep (raw offsets in spacings of 1/N):");
  s.list(items);
}

}  // namespace hb
