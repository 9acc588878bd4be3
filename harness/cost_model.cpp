#include "harness/cost_model.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <sstream>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <queue>

#include "harness/args.hpp"
#include "harness/atomic_file.hpp"
#include "harness/paths.hpp"
#include "harness/sweep_results.hpp"
#include "problems/json_text.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

using json = nlohmann::json;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

std::optional<CostSample> cost_sample(const std::string& scene, const std::string& label, int n, const json& R) {
  if (!R.is_object() || R.value("status", "") != "completed") return std::nullopt;
  CostSample c;
  c.scene = scene;
  c.label = label;
  c.solver = R.value("solver", label.substr(0, label.find('[')));
  c.n = n;
  c.dim = R.value("dimension", 0);
  c.elements = R.value("elements", 0.0);
  c.steps = R.value("steps", 0.0);
  c.cpu = R.value("cpu_seconds", 0.0);
  c.rss = R.value("peak_rss_bytes", 0.0);
  if (!(c.n > 0 && c.dim > 0 && c.elements > 0 && c.cpu > 0)) return std::nullopt;
  return c;
}

CostModel CostModel::from_results(const json& merged) {
  std::vector<CostSample> s;
  for (auto& r : merged.value("runs", json::array())) {
    if (!r.contains("results")) continue;
    if (auto c = cost_sample(r.value("scene", ""), r.value("label", ""), r.value("n", 0), r["results"]))
      s.push_back(*c);
  }
  return CostModel(std::move(s));
}

double speed_factor(const CostModel& calibration, const std::vector<CostSample>& finished, const CostSample* held_out) {
  std::vector<double> ratio;
  for (auto& c : finished) {
    if (c.cpu < 2) continue;  // runs under 2 s: timer and start-up noise
    if (held_out && c.scene == held_out->scene && c.label == held_out->label && c.n == held_out->n) continue;
    const CostPrediction p = calibration.predict(c.scene, c.label, c.dim, c.n, c.elements);
    if (std::isfinite(p.cpu) && p.cpu > 0) ratio.push_back(c.cpu / p.cpu);
  }
  if (ratio.size() < 3) return 1.0;
  return median(ratio);
}

CostModel CostModel::from_json(const json& j, const std::string& origin) {
  if (!j.is_object() || !j.contains("runs") || !j["runs"].is_array())
    throw ConfigError(origin, "runs", "a calibration: {\"runs\": [{scene, label, n, dim, elements, steps, cpu, rss}]}");
  std::vector<CostSample> s;
  std::size_t k = 0;
  for (auto& r : j["runs"]) {
    const std::string key = "runs." + std::to_string(k++);
    try {
      CostSample c;
      c.scene = r.at("scene").get<std::string>();
      c.label = r.at("label").get<std::string>();
      c.solver = r.value("solver", c.label.substr(0, c.label.find('[')));
      c.n = r.at("n").get<int>();
      c.dim = r.at("dim").get<int>();
      c.elements = r.at("elements").get<double>();
      c.steps = r.at("steps").get<double>();
      c.cpu = r.at("cpu").get<double>();
      c.rss = r.value("rss", 0.0);
      if (!(c.n > 0 && c.dim > 0 && c.elements > 0 && c.cpu > 0)) throw std::runtime_error("non-positive");
      s.push_back(c);
    } catch (const std::exception&) {
      throw ConfigError(origin, key, "scene, label (strings), n, dim, elements, steps, cpu (positive numbers)");
    }
  }
  return CostModel(std::move(s));
}

json CostModel::to_json() const {
  json runs = json::array();
  for (auto& c : samples_)
    runs.push_back({{"scene", c.scene},
                    {"label", c.label},
                    {"solver", c.solver},
                    {"n", c.n},
                    {"dim", c.dim},
                    {"elements", c.elements},
                    {"steps", c.steps},
                    {"cpu", c.cpu},
                    {"rss", c.rss}});
  return {{"description",
           "finished runs the sweep cost model predicts from (harness/cost_model.hpp); "
           "remade with `hydrobench calibrate SWEEP_DIR... --out FILE`"},
          {"runs", runs}};
}

void CostModel::add(const CostModel& o) { samples_.insert(samples_.end(), o.samples_.begin(), o.samples_.end()); }

CostPrediction CostModel::predict(const std::string& scene, const std::string& label, int dim, int n, double elements,
                                  int exclude_n) const {
  CostPrediction p;
  auto held_out = [&](const CostSample& c) {
    return exclude_n > 0 && c.n == exclude_n && c.scene == scene && c.label == label;
  };
  // memory: the configuration's RSS per element in this dimension (the largest runs say most)
  {
    std::vector<double> per;
    for (auto& c : samples_)
      if (!held_out(c) && c.label == label && c.dim == dim && c.rss > 0 && c.elements >= 1000)
        per.push_back(c.rss / c.elements);
    if (!per.empty()) p.rss = median(per) * elements;
  }
  // 1. the same scene and configuration
  std::vector<const CostSample*> own;
  for (auto& c : samples_)
    if (!held_out(c) && c.scene == scene && c.label == label && c.dim == dim) own.push_back(&c);
  if (!own.empty()) {
    std::sort(own.begin(), own.end(), [&](const CostSample* a, const CostSample* b) {
      return std::abs(std::log(double(a->n) / n)) < std::abs(std::log(double(b->n) / n));
    });
    const CostSample& a = *own[0];
    const CostSample* b = nullptr;
    for (std::size_t k = 1; k < own.size() && !b; ++k)
      if (own[k]->n != a.n) b = own[k];
    p.how = "scene";
    if (a.steps > 0 && a.elements > 0 && elements > 0) {
      // CPU = (CPU per element update) x elements x steps: the nearest run's rate per update, the
      // elements asked for, and the steps scaled along the power law of the two nearest runs. The
      // steps follow N smoothly (the CFL limit); a power law fitted to the CPU seconds themselves
      // carries the timing noise of two runs into the exponent, which an extrapolation from the
      // quick tier's N to the standard tier's multiplies (gresho sph 64 -> 256: 1303 predicted
      // against 1926 measured that way, 1907 this way).
      double step_slope = 1;
      if (b && b->steps > 0)
        step_slope = std::clamp(std::log(b->steps / a.steps) / std::log(double(b->n) / a.n), 0.0, 2.0);
      p.cpu = a.cpu * (elements / a.elements) * std::pow(double(n) / a.n, step_slope);
      return p;
    }
    double slope = dim + 1;
    if (b) slope = std::clamp(std::log(b->cpu / a.cpu) / std::log(double(b->n) / a.n), double(dim), double(dim + 2));
    p.cpu = a.cpu * std::pow(double(n) / a.n, slope);
    return p;
  }
  // 2. the configuration's rate in this dimension, the steps of the scene from any configuration
  std::vector<double> rate;
  for (auto& c : samples_)
    if (!held_out(c) && c.label == label && c.dim == dim && c.steps > 0) rate.push_back(c.steps * c.elements / c.cpu);
  // the steps: every configuration's run of this scene, scaled to N and by this configuration's
  // steps relative to that one's on the (scene, N) both ran; the median of those estimates
  auto step_ratio = [&](const std::string& other) {
    std::vector<double> ratio;
    for (auto& c : samples_)
      if (!held_out(c) && c.label == label && c.steps > 0)
        for (auto& d : samples_)
          if (d.label == other && d.scene == c.scene && d.n == c.n && d.steps > 0) ratio.push_back(c.steps / d.steps);
    return median(ratio);
  };
  std::vector<double> est;
  for (auto& c : samples_)
    if (!held_out(c) && c.scene == scene && c.dim == dim && c.steps > 0) {
      const double r = step_ratio(c.label);
      if (std::isfinite(r)) est.push_back(c.steps * (double(n) / c.n) * r);
    }
  if (rate.empty() || est.empty()) {
    p.how = "none";
    return p;
  }
  const double steps = median(est);
  p.cpu = steps * elements / median(rate);
  p.how = "rate";
  return p;
}

double predicted_wall(std::vector<double> cpu, int ranks, int threads) {
  // OpenMP efficiency per thread count (measured 2026-12-23/24 on 2 cores: 1.4-1.7x on 2 threads)
  const double eff = threads <= 1 ? 1.0 : 0.8;
  std::sort(cpu.begin(), cpu.end(), std::greater<>());
  std::priority_queue<double, std::vector<double>, std::greater<>> free_at;
  for (int k = 0; k < std::max(1, ranks); ++k) free_at.push(0.0);
  double end = 0;
  for (double c : cpu) {
    if (!std::isfinite(c)) continue;
    const double t = free_at.top() + c / (std::max(1, threads) * eff);
    free_at.pop();
    free_at.push(t);
    end = std::max(end, t);
  }
  return end;
}

std::string default_calibration_path() { return problems_dir() + "/suites/calibration.json"; }

CostModel load_calibration(const std::string& path) {
  std::ifstream in(path);
  if (!in) return CostModel();
  std::stringstream t;
  t << in.rdbuf();
  return CostModel::from_json(parse_json_text(t.str(), path, "calibration"), path);
}

int calibrate_cli(const std::vector<std::string>& a) {
  const Args args(a, {{"--out"}}, 64, "see hydrobench calibrate --help");
  if (args.positionals().empty())
    throw ConfigError("command line", "calibrate",
                      "expected one or more sweep directories (hydrobench sweep --out DIR)");
  const auto out = args.get("--out");
  if (!out)
    throw ConfigError("command line", "--out", "the calibration file to write (e.g. problems/suites/calibration.json)");
  CostModel m;
  for (auto& dir : args.positionals()) {
    const SweepData d = load_sweep_data(dir);
    m.add(CostModel::from_results(d.merged));
  }
  write_file_atomic(*out, m.to_json().dump(1) + "\n");
  std::cout << "calibration: " << m.samples().size() << " finished runs -> " << *out << "\n";
  return 0;
}

}  // namespace hb
