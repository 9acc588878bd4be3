// Time series read from the per-output metrics (no snapshots needed): the blob's surviving cloud
// fraction against t/tau_KH (H15 Fig. 26 style, Agertz et al. 2007) and the KHI mode amplitude
// against t (McNally et al. 2012 Fig. 4 style) with their converged M(1.5) = 0.1479; the effects
// scenes' Rayleigh-Taylor mixing-layer height and KHI mixed volume (0.1 < c < 0.9) per solver.
#include <cmath>

#include "harness/report_figures.hpp"

namespace hb {

using json = nlohmann::json;

namespace {

struct Series {
  std::string title, file;
};

// One data file per run: t (optionally / tau) and the metric at every output that has it.
bool write_series(const ReportContext& c, const RunRef& r, const std::string& metric, double tscale,
                  const std::string& file) {
  if (!r.results || !r.results->contains("outputs")) return false;
  std::vector<double> t, v;
  for (auto& o : (*r.results)["outputs"])
    if (o.contains("metrics") && o["metrics"].contains(metric) && o["metrics"][metric].is_number()) {
      t.push_back(o.value("time", 0.0) / tscale);
      v.push_back(o["metrics"][metric].get<double>());
    }
  if (t.empty()) return false;
  write_columns(
      c.fig_path(file),
      "t" + std::string(tscale != 1 ? "/tau_KH " : " ") + metric + " (" + r.label + ", N=" + std::to_string(r.n) + ")",
      {t, v});
  return true;
}

std::string plot_lines(const std::vector<Series>& s) {
  std::string p;
  for (std::size_t i = 0; i < s.size(); ++i)
    p += (i ? ", " : "") + gp_quote(s[i].file) + " u 1:2 w lp lw 2 pt 7 ps 0.6 t " + gp_quote(s[i].title);
  return p;
}

}  // namespace

void blob_survival_figure(ReportContext& c, DocSection& s) {
  for (const std::string scene : {"blob", "blob_2d"}) {
    std::vector<Series> series;
    for (const RunRef* r : c.tier_runs(scene)) {
      const json R = full_results(c, *r);
      double tau = 0;
      if (R.contains("scene_effective"))
        for (auto& m : R["scene_effective"].value("metrics", json::array()))
          if (m.is_object() && m.contains("tau_kh")) tau = m["tau_kh"].get<double>();
      if (tau <= 0) continue;
      const std::string file = file_safe(scene) + "_surviving_" + file_safe(r->label) + ".dat";
      if (write_series(c, *r, "surviving_fraction", tau, file))
        series.push_back({r->label + " N=" + std::to_string(r->n), file});
    }
    if (series.empty()) continue;
    const std::string body =
        "set title " + gp_quote(scene + ": surviving cloud fraction") +
        "\nset xlabel 'time t / tau_KH'\nset ylabel 'surviving fraction'\nset yrange [0:1.1]\nset key outside right top\n"
        "set arrow from graph 0, first 0.5 to graph 1, first 0.5 nohead dt 2 lc rgb 'gray'\nplot " +
        plot_lines(series);
    s.figures({c.draw(file_safe(scene) + "_surviving_fraction",
                      scene + ": mass with rho > 0.64 rho_cloud and T < 0.9 T_ambient over the "
                              "initial cloud mass, against t/tau_KH (dashed: one half, t_half)",
                      body)});
  }
}

void khi_mode_figure(ReportContext& c, DocSection& s) {
  std::vector<Series> series;
  for (auto& cfg : c.data.configs)
    for (const RunRef* r : c.data.ladder("kelvin_helmholtz", cfg.label)) {
      const std::string file = "khi_mode_" + file_safe(r->label) + "_n" + std::to_string(r->n) + ".dat";
      if (write_series(c, *r, "mode_amplitude", 1, file))
        series.push_back({r->label + " N=" + std::to_string(r->n), file});
    }
  if (series.empty()) return;
  write_columns(c.fig_path("khi_mode_reference.dat"), "t M (McNally et al. 2012 converged value at t = 1.5)",
                {{1.5}, {0.1479}});
  const std::string body =
      "set title 'kelvin_helmholtz: mode amplitude (McNally et al. 2012 eqs. 6-9)'\nset xlabel 'time t'\n"
      "set ylabel 'mode amplitude M'\nset logscale y\nset key outside right top\nplot " +
      plot_lines(series) +
      ", 'khi_mode_reference.dat' u 1:2 w p pt 6 ps 2 lw 2 lc rgb 'black' t 'McNally M(1.5) = 0.1479'";
  s.figures({c.draw("khi_mode_amplitude",
                    "KHI mode amplitude against t, every configuration and ladder N; the circle is "
                    "McNally et al.'s converged M(1.5)",
                    body)});
}

// One figure per scene: `metric` against t, every run of the tier.
void effect_series_figure(ReportContext& c, DocSection& s, const std::string& scene, const std::string& metric,
                          const std::string& ylabel, const std::string& caption) {
  std::vector<Series> series;
  for (const RunRef* r : c.tier_runs(scene)) {
    const std::string file = file_safe(scene) + "_" + metric + "_" + file_safe(r->label) + ".dat";
    if (write_series(c, *r, metric, 1, file)) series.push_back({r->label + " N=" + std::to_string(r->n), file});
  }
  if (series.empty()) return;
  const std::string body = "set title " + gp_quote(scene + ": " + ylabel) + "\nset xlabel 'time t'\nset ylabel " +
                           gp_quote(metric_words(ylabel)) + "\nset key outside right top\nplot " + plot_lines(series);
  s.figures({c.draw(file_safe(scene) + "_" + metric, caption, body)});
}

void effects_figures(ReportContext& c, DocSection& s) {
  effect_series_figure(c, s, "rayleigh_taylor", "mixing_layer_height", "mixing-layer height",
                       "Rayleigh-Taylor: height of the mixing layer (where the horizontally averaged heavy fraction "
                       "crosses 5% and 95%) against t, per solver");
  for (const std::string scene : {"kelvin_helmholtz_mixing", "kelvin_helmholtz_lecoanet"})
    effect_series_figure(
        c, s, scene, "mixed_volume_fraction", "mixed volume fraction (0.1 < c < 0.9)",
        scene + ": fraction of the volume where the passive scalar is mixed, 0.1 < c < 0.9, per solver");
}

}  // namespace hb
