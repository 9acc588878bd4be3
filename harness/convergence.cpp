#include "harness/convergence.hpp"

#include <algorithm>
#include <cmath>

namespace hb {

using json = nlohmann::json;

PowerFit fit_power(const std::vector<double>& x, const std::vector<double>& y) {
  PowerFit f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!(x[i] > 0) || !(y[i] > 0) || !std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  const double den = n * sxx - sx * sx;
  if (n < 2 || std::abs(den) < 1e-300) return f;
  f.slope = (n * sxy - sx * sy) / den;
  f.intercept = (sy - f.slope * sx) / n;
  f.ok = true;
  return f;
}

double cpu_to_reach(const std::vector<LadderPoint>& pts_in, double target, bool* extrapolated) {
  *extrapolated = false;
  std::vector<LadderPoint> pts;
  for (auto& p : pts_in)
    if (p.cpu > 0 && p.error > 0) pts.push_back(p);
  if (pts.empty() || !(target > 0)) return std::nan("");
  std::sort(pts.begin(), pts.end(), [](auto& a, auto& b) { return a.cpu < b.cpu; });
  if (pts.front().error <= target) return pts.front().cpu;  // already there at the cheapest N
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const auto &a = pts[i], &b = pts[i + 1];
    if (a.error >= target && b.error <= target) {
      const double f = (std::log(target) - std::log(a.error)) / (std::log(b.error) - std::log(a.error));
      return std::exp(std::log(a.cpu) + f * (std::log(b.cpu) - std::log(a.cpu)));
    }
  }
  // Not reached on the ladder: extrapolate with the error-vs-cost fit, if the error falls with cost.
  std::vector<double> x, y;
  for (auto& p : pts) {
    x.push_back(p.cpu);
    y.push_back(p.error);
  }
  const PowerFit fit = fit_power(x, y);
  if (!fit.ok || fit.slope >= -0.05) return std::nan("");
  *extrapolated = true;
  return std::exp((std::log(target) - fit.intercept) / fit.slope);
}

namespace {

double error_of(const json& R, const AccuracyMetric& m) {
  double e = run_metric(R, m.metric);
  if (m.absolute) e = std::abs(e);
  return e;
}

}  // namespace

DocSection accuracy_cost_section(ReportContext& c) {
  DocSection s;
  s.title = "What accuracy costs";
  s.paragraph(
      "For each accuracy scene: its error metric (problems/suites/suites.json `accuracy_metrics`) at every N of the "
      "resolution ladder, against N and against the solver's CPU seconds (one thread). Order p from a least-squares "
      "fit "
      "error ∝ N^-p (N along x, so p is per dimension); q from error ∝ CPU^-q (what an extra CPU second buys); the "
      "last "
      "column the CPU seconds to reach the target error (interpolated log-log on the ladder; ~ extrapolated with the "
      "fit; "
      "≤ already below target at the cheapest N; > more than 1000 times the largest run's CPU, i.e. out of reach).");
  DocTable t;
  t.header = {"scene",  "error metric", "target",     "configuration",  "N",
              "errors", "order p",      "q (vs CPU)", "CPU s at max N", "CPU s to target"};
  std::vector<DocFigure> figs;
  for (const std::string& scene : c.data.scene_names()) {
    auto mit = c.suites.accuracy_metrics.find(scene);
    if (mit == c.suites.accuracy_metrics.end()) continue;
    const AccuracyMetric& m = mit->second;
    std::string plots;
    int lines = 0;
    double ylo = 1e300, yhi = 0;  // the plotted errors' range
    std::string unavailable;
    for (auto& cfg : c.data.configs)
      if (!cfg.available) unavailable += (unavailable.empty() ? "" : ", ") + cfg.label;
    for (auto& cfg : c.data.configs) {
      if (!cfg.available) continue;
      std::vector<LadderPoint> pts;
      std::string failed;
      for (const RunRef* r : c.data.ladder(scene, cfg.label)) {
        if (r->status != "completed") {
          failed += (failed.empty() ? "" : ", ") + ("N=" + std::to_string(r->n) + " " + r->status);
          continue;
        }
        const double e = error_of(*r->results, m);
        if (std::isfinite(e)) pts.push_back({r->n, e, r->results->value("cpu_seconds", 0.0)});
      }
      if (pts.empty() && failed.empty()) continue;
      std::string ns, errs;
      std::vector<double> vn, ve, vc;
      bool all_zero = !pts.empty();
      for (auto& p : pts) {
        ns += (ns.empty() ? "" : ", ") + std::to_string(p.n);
        errs += (errs.empty() ? "" : ", ") + fmt_num(p.error, 3);
        vn.push_back(p.n);
        ve.push_back(p.error);
        vc.push_back(p.cpu);
        all_zero = all_zero && p.error == 0;
      }
      if (!failed.empty()) errs += (errs.empty() ? "" : "; ") + failed;
      const PowerFit fn = fit_power(vn, ve), fc = fit_power(vc, ve);
      bool extra = false;
      const double reach = cpu_to_reach(pts, m.target, &extra);
      std::string reach_s = std::isnan(reach) ? "—" : (extra ? "~" : "") + fmt_num(reach, 3);
      if (!pts.empty() && !std::isnan(reach) && !extra && pts.front().error <= m.target)
        reach_s = "≤ " + fmt_num(reach, 3);
      // Far beyond the ladder an extrapolation says only "out of reach"; keep it to that.
      if (extra && !pts.empty() && reach > 1000 * vc.back())
        reach_s = "> " + fmt_num(1000 * vc.back(), 2) + " (1000x max N)";
      if (all_zero) reach_s = "0 (exact)";
      t.rows.push_back({scene, m.metric + (m.absolute ? " (|.|)" : ""), fmt_num(m.target), cfg.label, ns, errs,
                        fn.ok && pts.size() >= 2 ? fmt_num(-fn.slope, 3) : "—",
                        fc.ok && pts.size() >= 2 ? fmt_num(-fc.slope, 3) : "—",
                        pts.empty() ? "—" : fmt_num(vc.back(), 3), reach_s});
      // The exact solver's zero error has no place on log axes; it is in the table.
      std::vector<double> pn, pe, pc;
      for (auto& p : pts)
        if (p.error > 0 && p.cpu > 0) {
          pn.push_back(p.n);
          pe.push_back(p.error);
          pc.push_back(p.cpu);
        }
      if (pe.empty()) continue;
      for (double e : pe) ylo = std::min(ylo, e), yhi = std::max(yhi, e);
      const std::string file = "cost_" + file_safe(scene) + "_" + file_safe(cfg.label) + ".dat";
      write_columns(c.fig_path(file), "N " + m.metric + " cpu_seconds (" + cfg.label + ")", {pn, pe, pc});
      // Each configuration its own colour and point shape (the labels' plot would otherwise take every
      // other of gnuplot's colours, two configurations sharing one).
      const std::string style = " lc " + std::to_string(lines % 8 + 1) + " pt " + std::to_string(lines % 6 + 5);
      plots += std::string(lines ? ", " : "") + gp_quote(file) + " u 3:2 w lp lw 2" + style + " t " +
               gp_quote(cfg.label) + ", '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle";
      ++lines;
    }
    // One row for every configuration that is not built, so the gap stays visible without a row each.
    if (!unavailable.empty())
      t.rows.push_back(
          {scene, m.metric, fmt_num(m.target), unavailable, "", "not available (not built yet)", "", "", "", ""});
    if (lines == 0) continue;
    std::string body = "set title " + gp_quote(scene + ": " + m.metric + " against CPU seconds through the ladder") +
                       "\nset logscale xy\nset xlabel 'CPU seconds (one thread)'\nset ylabel " +
                       gp_quote(metric_words(m.metric)) + "\nset key outside right top\nset format y '%.0e'\n";
    if (m.target > 0) {
      // the target line inside the plotted range, however far the errors are from it
      ylo = std::min(ylo, m.target), yhi = std::max(yhi, m.target);
      body += "set yrange [" + fmt_num(ylo / 2, 3) + ":" + fmt_num(yhi * 2, 3) + "]\n";
      body += "set arrow from graph 0, first " + fmt_num(m.target) + " to graph 1, first " + fmt_num(m.target) +
              " nohead dt 2 lc rgb 'gray'\n";
    }
    body += "plot " + plots;
    figs.push_back(c.draw(
        "cost_" + scene,
        scene + ": " + m.metric + " against CPU seconds (labels: N; dashed: the target " + fmt_num(m.target) + ")",
        body, 800, 600));
  }
  if (t.rows.empty())
    s.paragraph("No accuracy scene with a ladder in this sweep.");
  else
    s.table(t);
  s.figures(figs);
  return s;
}

}  // namespace hb
