// What every part of the report shares: the loaded sweep, gnuplot, the figures folder, the suites
// file, and helpers to get from a run to its full results.json, its snapshots and its scene (for
// drawing the exact solution). Each report section lives in its own file and takes a context.
#pragma once
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/plots.hpp"
#include "harness/report_doc.hpp"
#include "harness/suites.hpp"
#include "harness/sweep_results.hpp"
#include "problems/scene.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

struct ReportContext {
  const SweepData& data;
  Gnuplot gnuplot;
  std::string report_dir;  // where report.md lives
  std::string fig_dir;     // report_dir/figures
  SuitesFile suites;
  std::vector<std::string> missing;  // "figure: why", listed in the report

  ReportContext(const SweepData& d, const std::string& dir);

  // Draws figures/<name>.png from `body` (data files already written to fig_dir) and returns the
  // figure for the document; a figure not drawn is recorded in `missing`.
  DocFigure draw(const std::string& name, const std::string& caption, const std::string& body, int w = 900,
                 int h = 650);
  // Records a figure that cannot be drawn at all (no snapshot, run failed...).
  DocFigure skip(const std::string& caption, const std::string& why);
  std::string fig_path(const std::string& file) const;  // fig_dir/file

  // The configurations with a tier run of `scene` that has outputs, in column order.
  std::vector<const RunRef*> tier_runs(const std::string& scene) const;
  // For images: per configuration the tier run, or where the tier's budget left it out the run of
  // role "images" (the largest N that fitted, with snapshots).
  std::vector<const RunRef*> image_runs(const std::string& scene) const;
};

// The run's own results.json (with scene_effective), or null if unreadable.
nlohmann::json full_results(const ReportContext& c, const RunRef& r);
// The scene the run ran (parse of its scene_effective), for its exact solution; nullptr if absent.
std::unique_ptr<Scene> scene_of(const nlohmann::json& full_results);
// Path of the snapshot written at the output nearest t (t < 0: the last one), "" if none; *time_out
// receives that output's time.
std::string snapshot_at(const ReportContext& c, const RunRef& r, double t, double* time_out = nullptr);

// A metric's name in words for an axis ("l1_density" -> "L1 error of density"); a name that is
// already words (no '_') as it is.
std::string metric_words(const std::string& metric);

// Number formatting for tables: 4 significant digits, exponent for small/large magnitudes.
std::string fmt_num(double x, int digits = 4);

}  // namespace hb
