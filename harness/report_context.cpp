#include "harness/report_context.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "problems/scene_loader.hpp"

namespace hb {

namespace fs = std::filesystem;
using json = nlohmann::json;

ReportContext::ReportContext(const SweepData& d, const std::string& dir)
    : data(d), gnuplot(find_gnuplot()), report_dir(dir), fig_dir((fs::path(dir) / "figures").string()) {
  fs::create_directories(fig_dir);
  try {
    suites = load_suites();
  } catch (const std::exception&) {
    // A report of an old sweep still renders without the suites file: no accuracy targets then.
  }
}

DocFigure ReportContext::draw(const std::string& name, const std::string& caption, const std::string& body, int w,
                              int h) {
  const PlotOutcome o = render_plot(gnuplot, fig_dir, name, body, w, h);
  DocFigure f{"figures/" + name + ".png", caption, !o.drawn, o.why};
  if (!o.drawn) missing.push_back("figures/" + name + ".png (" + caption + "): " + o.why);
  return f;
}

DocFigure ReportContext::skip(const std::string& caption, const std::string& why) {
  missing.push_back(caption + ": " + why);
  return {"", caption, true, why};
}

std::string ReportContext::fig_path(const std::string& file) const { return (fs::path(fig_dir) / file).string(); }

std::vector<const RunRef*> ReportContext::tier_runs(const std::string& scene) const {
  std::vector<const RunRef*> v;
  for (auto& c : data.configs)
    if (const RunRef* r = data.find(scene, c.label); r && r->results) v.push_back(r);
  return v;
}

std::vector<const RunRef*> ReportContext::image_runs(const std::string& scene) const {
  // Tiers with several seeds run the particle codes once per seed: the images show the first seed.
  auto pick = [&](const std::string& label, const std::string& role) -> const RunRef* {
    const RunRef* best = nullptr;
    for (auto& r : data.runs)
      if (r.scene == scene && r.label == label && r.results && r.has_role(role) && (!best || r.seed < best->seed))
        best = &r;
    return best;
  };
  std::vector<const RunRef*> v;
  for (auto& c : data.configs) {
    const RunRef* r = pick(c.label, "tier");
    if (!r) r = pick(c.label, "images");
    if (r) v.push_back(r);
  }
  return v;
}

json full_results(const ReportContext& c, const RunRef& r) {
  try {
    const std::string path = c.data.path_of(r, "results.json");
    json R = read_json_file_or_throw(path);
    check_results_object(R, path, "");
    return R;
  } catch (const std::exception&) {
    return nullptr;
  }
}

std::unique_ptr<Scene> scene_of(const json& R) {
  if (!R.is_object() || !R.contains("scene_effective")) return nullptr;
  try {
    return std::make_unique<Scene>(
        parse_scene(R["scene_effective"], "results.json", R.value("tier", "quick"), R.value("n", 0)));
  } catch (const std::exception&) {
    return nullptr;
  }
}

std::string snapshot_at(const ReportContext& c, const RunRef& r, double t, double* time_out) {
  if (!r.results || !r.results->contains("outputs")) return "";
  const json* best = nullptr;
  double bd = 1e300;
  for (auto& o : (*r.results)["outputs"]) {
    if (!o.contains("snapshot")) continue;
    const double d = t < 0 ? -o.value("time", 0.0) : std::abs(o.value("time", 0.0) - t);
    if (d < bd) {
      bd = d;
      best = &o;
    }
  }
  if (!best) return "";
  if (t >= 0 && bd > 0.01 * t + 1e-12) return "";  // no output at t
  if (time_out) *time_out = best->value("time", 0.0);
  return c.data.path_of(r, (*best)["snapshot"].get<std::string>());
}

std::string fmt_num(double x, int digits) {
  if (std::isnan(x)) return "—";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  const double a = std::abs(x);
  if (x == 0) return "0";
  if (a >= 1e-3 && a < 1e5)
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  else
    std::snprintf(buf, sizeof buf, "%.*e", digits - 1, x);
  return buf;
}

std::string metric_words(const std::string& metric) {
  static const std::pair<const char*, const char*> known[] = {
      {"l1_density", "L1 error of density"},
      {"l1_vphi", "L1 error of azimuthal velocity v_phi"},
      {"l1_vphi_r05", "L1 error of v_phi within r < 0.5"},
      {"l1_density_profile", "L1 error of the radial density profile"},
      {"l1_rel_density", "relative L1 error of density"},
      {"l1_internal_energy", "L1 error of specific internal energy"},
      {"mode_amplitude_rel_err", "relative error of the KHI mode amplitude"},
      {"shock_radius_rel_err", "relative error of the shock radius"},
      {"density_jump", "density jump (normalised)"},
      {"vphi_peak_retention", "v_phi peak retention (normalised)"},
      {"surviving_fraction", "surviving cloud mass fraction"},
  };
  for (auto& [k, v] : known)
    if (metric == k) return v;
  if (metric.find('_') == std::string::npos) return metric;
  std::string w = metric;
  for (char& ch : w)
    if (ch == '_') ch = ' ';
  if (w.rfind("l1 ", 0) == 0) w = "L1 error of " + w.substr(3);
  const auto rel = w.find(" rel err");
  if (rel != std::string::npos) w = "relative error of " + w.substr(0, rel);
  return w;
}

}  // namespace hb
