// Every configuration on one set of axes against the exact solution, where the thesis compares the
// methods in one panel: Sod density against x, Gresho v_phi(r) and the Sedov density profile,
// each as bin means of the elements (a scatter of eight configurations would hide them all), and
// the KHI mode amplitude against the converged 1024^2 reference curve (reference/data). The
// per-configuration scatter figures stay beside these.
#include <cmath>
#include <fstream>
#include <sstream>

#include "harness/paths.hpp"
#include "harness/report_figures.hpp"
#include "harness/snapshot_io.hpp"

namespace hb {

using json = nlohmann::json;

namespace {

// Bin means of (coordinate, value) over [lo, hi] in `bins` equal bins; empty bins are left out.
void binned(const std::vector<double>& q, const std::vector<double>& v, double lo, double hi, int bins,
            std::vector<double>& qc, std::vector<double>& mean) {
  std::vector<double> sum(bins, 0), cnt(bins, 0);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const int b = int(std::floor((q[i] - lo) / (hi - lo) * bins));
    if (b < 0 || b >= bins) continue;
    sum[b] += v[i];
    cnt[b] += 1;
  }
  for (int b = 0; b < bins; ++b)
    if (cnt[b] > 0) {
      qc.push_back(lo + (b + 0.5) * (hi - lo) / bins);
      mean.push_back(sum[b] / cnt[b]);
    }
}

enum class Profile { along_x_density, radial_vphi, radial_density };

// One figure: every tier run of `scene` binned along x or r, and the exact solution.
void compare_figure(ReportContext& c, std::vector<DocFigure>& figs, const std::string& scene, Profile kind,
                    double t_want, const std::string& caption) {
  std::string plots, exact_plot;
  int drawn = 0;
  double t_shown = -1;
  for (const RunRef* r : c.tier_runs(scene)) {
    if (r->status != "completed" && r->status != "interrupted") continue;
    if (r->solver == "exact") continue;  // the exact solution is drawn as it is
    double t = 0;
    std::string snap = snapshot_at(c, *r, t_want, &t);
    if (!snap.empty() && t_want > 0 && std::abs(t - t_want) > 1e-9 * std::max(1.0, t_want)) snap.clear();
    if (snap.empty()) snap = snapshot_at(c, *r, -1, &t);
    if (snap.empty()) continue;
    const json R = full_results(c, *r);
    auto sc = scene_of(R);
    if (!sc) continue;
    Snapshot s;
    try {
      s = read_snapshot(snap);
    } catch (const std::exception&) {
      continue;
    }
    const Vec3 ctr = centre_of(*sc);
    std::vector<double> q, v;
    double lo = 0, hi = 0;
    int bins = 50;
    if (kind == Profile::along_x_density) {
      lo = sc->box.lo[0], hi = sc->box.hi[0], bins = 200;
      for (std::size_t i = 0; i < s.size(); ++i) q.push_back(s.x[i][0]), v.push_back(s.rho[i]);
    } else {
      hi = kind == Profile::radial_vphi ? 0.5 : 0.5 * sc->box.length(0);
      for (std::size_t i = 0; i < s.size(); ++i) {
        const Vec3 d = periodic_offset(*sc, s.x[i], ctr);
        const double rad = kind == Profile::radial_vphi ? std::hypot(d[0], d[1]) : norm(d);
        q.push_back(rad);
        v.push_back(kind == Profile::radial_vphi ? (rad > 0 ? (-d[1] * s.v[i][0] + d[0] * s.v[i][1]) / rad : 0.0)
                                                 : s.rho[i]);
      }
    }
    std::vector<double> qc, mean;
    binned(q, v, lo, hi, bins, qc, mean);
    const std::string file = "compare_" + file_safe(scene) + "_" + file_safe(r->label) + ".dat";
    write_columns(c.fig_path(file), "bin centre, bin mean (" + r->label + ", N=" + std::to_string(r->n) + ")",
                  {qc, mean});
    plots += std::string(drawn ? ", " : "") + gp_quote(file) + " w l lw 1.5 t " +
             gp_quote(r->label + " N=" + std::to_string(r->n));
    ++drawn;
    if (exact_plot.empty())
      if (auto ex = sc->initial->exact(*sc)) {
        std::vector<double> eq, ev;
        for (int k = 0; k <= 1000; ++k) {
          const double qq = lo + (hi - lo) * k / 1000.0;
          const Primitive w =
              kind == Profile::along_x_density ? ex->at({qq, 0, 0}, t) : ex->at(ctr + Vec3{qq, 0, 0}, t);
          eq.push_back(qq);
          ev.push_back(kind == Profile::radial_vphi ? w.v[1] : w.rho);  // on the +x ray, phi-hat = +y
        }
        const std::string efile = "compare_" + file_safe(scene) + "_exact.dat";
        write_columns(c.fig_path(efile), "exact solution at t = " + fmt_num(t), {eq, ev});
        exact_plot = gp_quote(efile) + " w l lw 3 dt 2 lc rgb 'black' t 'exact'";
        t_shown = t;
      }
  }
  if (drawn == 0) return;
  const char* xl = kind == Profile::along_x_density ? "position x" : "radius r";
  const char* yl = kind == Profile::radial_vphi ? "azimuthal velocity v_phi" : "density";
  const std::string body =
      "set title " +
      gp_quote(scene + ": every configuration, bin means" + (t_shown >= 0 ? ", t=" + fmt_num(t_shown, 3) : "")) +
      "\nset xlabel '" + xl + "'\nset ylabel '" + yl + "'\nset key outside right top\nplot " +
      (exact_plot.empty() ? "" : exact_plot + ", ") + plots;
  figs.push_back(c.draw("compare_" + file_safe(scene), caption, body, 1100, 650));
}

}  // namespace

void comparison_figures(ReportContext& c, DocSection& s) {
  std::vector<DocFigure> figs;
  compare_figure(c, figs, "sod", Profile::along_x_density, -1,
                 "Sod density against x, every configuration (bin means of 200 bins) and the exact solution");
  compare_figure(c, figs, "gresho", Profile::radial_vphi, 2.5,
                 "Gresho v_phi(r), every configuration (bin means of 50 radial bins) and the exact profile");
  for (const char* scene : {"sedov_thesis", "sedov", "sedov_2d"})
    compare_figure(c, figs, scene, Profile::radial_density, -1,
                   std::string(scene) +
                       " density against radius, every configuration (bin means) and the exact "
                       "Sedov-Taylor profile");
  // KHI: the mode amplitude of every tier run against the converged reference curve.
  {
    std::ifstream in(reference_data_dir() + "/kelvin_helmholtz_mode_amplitude.csv");
    std::vector<double> rt, rm;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || line[0] == 't') continue;
      std::istringstream l(line);
      double t = 0, m = 0;
      char comma = 0;
      if (l >> t >> comma >> m) rt.push_back(t), rm.push_back(m);
    }
    std::string plots;
    int drawn = 0;
    for (const RunRef* r : c.tier_runs("kelvin_helmholtz")) {
      if (!r->results) continue;
      std::vector<double> t, m;
      for (auto& o : r->results->value("outputs", json::array()))
        if (o.contains("metrics") && o["metrics"].contains("mode_amplitude") &&
            o["metrics"]["mode_amplitude"].is_number()) {
          t.push_back(o["time"].get<double>());
          m.push_back(o["metrics"]["mode_amplitude"].get<double>());
        }
      if (t.empty()) continue;
      const std::string file = "compare_khi_mode_" + file_safe(r->label) + ".dat";
      write_columns(c.fig_path(file), "t mode_amplitude (" + r->label + ", N=" + std::to_string(r->n) + ")", {t, m});
      plots +=
          ", " + gp_quote(file) + " w lp lw 1.5 pt 7 ps 0.6 t " + gp_quote(r->label + " N=" + std::to_string(r->n));
      ++drawn;
    }
    if (drawn > 0 && !rt.empty()) {
      write_columns(c.fig_path("compare_khi_mode_reference.dat"), "t mode_amplitude (cartesian 1024^2 reference)",
                    {rt, rm});
      const std::string body =
          "set title 'kelvin_helmholtz: mode amplitude, every configuration'\nset xlabel 'time t'\nset ylabel "
          "'mode amplitude M'\nset logscale y\nset key outside right top\nplot 'compare_khi_mode_reference.dat' w l "
          "lw 3 dt 2 lc rgb 'black' t 'converged reference (1024^2)'" +
          plots;
      figs.push_back(c.draw("compare_khi_mode",
                            "KHI mode amplitude (McNally et al. 2012 eqs. 6-9) of every "
                            "configuration against the converged 1024^2 reference curve",
                            body, 1100, 650));
    }
  }
  if (figs.empty()) {
    s.paragraph("No run of sod, gresho, sedov or kelvin_helmholtz to compare in this sweep.");
    return;
  }
  s.figures(figs);
}

}  // namespace hb
