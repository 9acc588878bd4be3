// `hydrobench sweep ... --dry-run`: the plan, with the cost model's price of every run
// (harness/cost_model.hpp). With `--out DIR` naming a sweep that has already run in part (a tier
// swept in pieces, a killed MPI job), its finished runs are shown measured, the others are priced
// at the speed those runs found (speed_factor), and every finished run is checked against its own
// held-out prediction: the check issue 25 asks of the cost model on the runs made.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>

#include "harness/cost_model.hpp"
#include "harness/report_context.hpp"
#include "harness/sweep.hpp"
#include "harness/sweep_progress.hpp"
#include "harness/sweep_results.hpp"

namespace hb {

namespace fs = std::filesystem;

namespace {

std::string fmt_seconds(double x) {
  char b[32];
  std::snprintf(b, sizeof b, x < 10 ? "%.2f" : "%.0f", x);
  return b;
}

// The finished (completed) runs of the plan in `dir`, by run directory: each run's own results.json,
// so that a sweep killed before its merge is read as far as it got.
std::map<std::string, CostSample> finished_runs(const SweepPlan& plan, const std::string& dir) {
  std::map<std::string, CostSample> out;
  if (dir.empty() || !fs::is_directory(dir)) return out;
  for (auto& r : plan.runs) {
    const fs::path f = fs::path(dir) / r.dir / "results.json";
    if (!fs::is_regular_file(f)) continue;
    try {
      if (auto c = cost_sample(r.scene, r.config.label, r.n, read_json_file_or_throw(f.string()))) out[r.dir] = *c;
    } catch (const std::exception&) {
      // a half-written or foreign file is the sweep's --resume to judge, not the price list's
    }
  }
  return out;
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

std::vector<double> run_prices(const SweepPlan& plan, const CostModel& model) {
  std::vector<double> price(plan.runs.size(), std::numeric_limits<double>::quiet_NaN());
  std::map<std::string, std::pair<double, double>> ratio;  // solver -> (predicted CPU s, elements x N)
  std::pair<double, double> all{0, 0};
  for (std::size_t i = 0; i < plan.runs.size() && !model.samples().empty(); ++i) {
    const PlannedRun& r = plan.runs[i];
    const double p = model.predict(r.scene, r.config.label, r.dim, r.n, r.elements).cpu;
    if (!std::isfinite(p) || !(r.cost > 0)) continue;
    price[i] = p;
    ratio[r.config.solver].first += p;
    ratio[r.config.solver].second += r.cost;
    all.first += p;
    all.second += r.cost;
  }
  for (std::size_t i = 0; i < plan.runs.size(); ++i) {
    if (std::isfinite(price[i])) continue;
    const auto it = ratio.find(plan.runs[i].config.solver);
    const std::pair<double, double> q = it != ratio.end() ? it->second : all;
    price[i] = plan.runs[i].cost * (q.second > 0 ? q.first / q.second : 1.0);
  }
  return price;
}

int sweep_dry_run(const SweepOptions& opt, const std::string& cal_path) {
  const SweepPlan plan = plan_sweep(opt, load_suites());
  const CostModel model = load_calibration(cal_path);
  const std::map<std::string, CostSample> done = finished_runs(plan, opt.out);
  std::vector<CostSample> finished;
  for (auto& [d, c] : done) finished.push_back(c);
  const double speed = speed_factor(model, finished);
  std::vector<double> cpu, errors;
  double total = 0, peak = 0, held_pred = 0, held_meas = 0;
  int unknown = 0;
  for (auto& r : plan.runs) {
    const CostPrediction p = model.predict(r.scene, r.config.label, r.dim, r.n, r.elements);
    std::cout << r.dir << "  cost " << r.cost;
    if (auto it = done.find(r.dir); it != done.end()) {
      // measured; and what the model would have said without it: the calibration at the speed of the
      // other finished runs, its own scene, configuration and N left out of both (a calibration made
      // from an earlier sweep of the same tier holds this very run)
      const CostSample& c = it->second;
      std::cout << "  measured " << fmt_seconds(c.cpu) << " CPU s";
      total += c.cpu;
      const CostPrediction q = model.predict(r.scene, r.config.label, r.dim, r.n, r.elements, r.n);
      if (std::isfinite(q.cpu)) {
        const double f = speed_factor(model, finished, &c);
        const double held = q.cpu * f;
        std::cout << "; held out: calibration " << fmt_seconds(q.cpu) << " x speed " << fmt_num(f, 3) << " = "
                  << fmt_seconds(held) << " CPU s (" << (held >= c.cpu ? "+" : "")
                  << fmt_num(100 * (held / c.cpu - 1), 2) << "%)";
        if (c.cpu >= 2) {
          errors.push_back(std::abs(held / c.cpu - 1));
          held_pred += held;
          held_meas += c.cpu;
        }
      }
    } else if (std::isfinite(p.cpu)) {
      const double c = p.cpu * speed;
      std::cout << "  predicted " << fmt_seconds(c) << " CPU s";
      if (std::isfinite(p.rss)) std::cout << ", " << fmt_seconds(p.rss / 1048576.0) << " MB";
      std::cout << " (" << p.how << ")";
      cpu.push_back(c);
      total += c;
      if (std::isfinite(p.rss)) peak = std::max(peak, p.rss);
    } else {
      ++unknown;
    }
    std::cout << "\n";
  }
  for (auto& x : plan.skipped) std::cout << "skipped: " << x << "\n";
  for (auto& c : plan.configs)
    if (!c.available) std::cout << "not available: " << c.config.label << ": " << c.reason << "\n";
  std::cout << plan.runs.size() << " runs planned\n";
  if (model.samples().empty()) return 0;
  const int threads = std::max(1, opt.threads);
  std::cout << "predicted (" << cal_path << ", " << model.samples().size() << " calibration runs";
  if (!done.empty())
    std::cout << "; " << done.size() << " runs finished in " << opt.out
              << ", measured, and the others priced at their speed, x" << fmt_num(speed, 3) << " the calibration's";
  std::cout << "): " << fmt_seconds(total) << " CPU s in all";
  if (peak > 0) std::cout << ", largest run " << fmt_seconds(peak / 1048576.0) << " MB";
  std::cout << ", wall " << SweepProgress::clock(predicted_wall(cpu, opt.jobs, threads)) << " on " << opt.jobs
            << " job(s) x " << threads << " thread(s)" << (done.empty() ? "" : " for the runs not finished");
  if (unknown) std::cout << "; " << unknown << " run(s) without a calibration (not counted)";
  std::cout << "\n";
  if (!errors.empty())
    std::cout << "held out, over the " << errors.size() << " finished runs of 2 CPU s or more: median error "
              << fmt_num(100 * median_of(errors), 3) << "%, total " << fmt_seconds(held_pred) << " predicted against "
              << fmt_seconds(held_meas) << " CPU s measured (" << (held_pred >= held_meas ? "+" : "")
              << fmt_num(100 * (held_pred / held_meas - 1), 3) << "%)\n";
  return 0;
}

}  // namespace hb
