// Series metrics: computed from the whole series of a run's outputs (the KHI growth rate and
// amplitude against the converged reference, a cloud's half-life).
#include <cmath>
#include <fstream>
#include <sstream>

#include "harness/metrics/tools.hpp"

namespace hb {

using json = nlohmann::json;
using metrics::kNaN;

void evaluate_series_metrics(const Scene& scene, const json& outputs, json& summary, const std::string& reference_dir) {
  auto wants = [&](const std::string& n) {
    return std::any_of(scene.metrics.begin(), scene.metrics.end(), [&](auto& m) { return m.name == n; });
  };
  std::vector<double> t, v;
  if (wants("mode_growth_rate") || wants("mode_amplitude_rel_err")) {
    for (auto& o : outputs)
      if (o["metrics"].contains("mode_amplitude") && o["metrics"]["mode_amplitude"].is_number()) {
        t.push_back(o["time"].get<double>());
        v.push_back(o["metrics"]["mode_amplitude"].get<double>());
      }
  }
  if (wants("mode_growth_rate")) {
    // Least-squares slope of ln M over the linear phase, 0.5 <= t <= 1.5 (before t = 0.5 the seed
    // first adjusts and M dips; see reference/data/kelvin_helmholtz_mode_amplitude.csv).
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= 0.5 - 1e-9 && t[i] <= 1.5 + 1e-9 && v[i] > 0) {
        sx += t[i];
        sy += std::log(v[i]);
        sxx += t[i] * t[i];
        sxy += t[i] * std::log(v[i]);
        ++n;
      }
    summary["mode_growth_rate"] = n >= 2 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : kNaN;
  }
  if (wants("mode_amplitude_rel_err")) {
    // The converged reference curve (reference/data/kelvin_helmholtz_mode_amplitude.csv: t,M).
    std::ifstream in(reference_dir + "/kelvin_helmholtz_mode_amplitude.csv");
    double ref15 = kNaN;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || !std::isdigit((unsigned char)line[0])) continue;
      double tt, mm;
      char comma;
      std::istringstream ls(line);
      if (ls >> tt >> comma >> mm && std::abs(tt - 1.5) < 1e-9) ref15 = mm;
    }
    double m15 = kNaN;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (std::abs(t[i] - 1.5) < 1e-9) m15 = v[i];
    summary["mode_amplitude_rel_err"] = (m15 - ref15) / ref15;
    summary["mode_amplitude_mcnally_rel_err"] = (m15 - 0.1479) / 0.1479;  // McNally et al.'s converged value
  }
  if (wants("t_half")) {
    double tau = 1;
    for (auto& m : scene.metrics)
      if (m.name == "t_half" && m.params.contains("tau_kh")) tau = m.params["tau_kh"].get<double>();
    double prev_t = 0, prev_f = 1, th = kNaN;
    for (auto& o : outputs) {
      if (!o["metrics"].contains("surviving_fraction") || !o["metrics"]["surviving_fraction"].is_number()) continue;
      const double tt = o["time"].get<double>(), f = o["metrics"]["surviving_fraction"].get<double>();
      if (f < 0.5) {
        th = prev_t + (tt - prev_t) * (prev_f - 0.5) / (prev_f - f);
        break;
      }
      prev_t = tt;
      prev_f = f;
    }
    summary["t_half"] = th;
    summary["t_half_tau_kh"] = th / tau;
  }
}

}  // namespace hb
