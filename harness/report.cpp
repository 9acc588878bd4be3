#include "harness/report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>

#include "harness/atomic_file.hpp"
#include "harness/convergence.hpp"
#include "harness/cost_model.hpp"
#include "harness/report_context.hpp"
#include "harness/report_figures.hpp"
#include "harness/stability_matrix.hpp"
#include "harness/sweep.hpp"
#include "harness/thesis_table.hpp"
#include "harness/timestep_table.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::vector<std::string> header_lines(const SweepData& d) {
  const json& M = d.merged;
  const json mach = M.value("machine", json::object()), build = M.value("build", json::object()),
             sweep = M.value("sweep", json::object());
  std::vector<std::string> h;
  h.push_back("machine: " + mach.value("cpu", std::string("unknown CPU")) + ", " +
              std::to_string(mach.value("hardware_threads", 0L)) + " hardware threads, host " +
              mach.value("hostname", std::string("?")));
  h.push_back("compiler: " + build.value("compiler", std::string("?")) + " · " +
              build.value("build_type", std::string("?")) + " · flags `" + build.value("flags", std::string("")) + "`");
  h.push_back("commit: " + build.value("git_commit", std::string("unknown")) + " (hydrobench " +
              build.value("version", std::string("?")) + ")");
  std::string counts;
  const json count_map = M.value("counts", json::object());  // items() of a temporary would dangle
  for (auto& [k, v] : count_map.items())
    counts += (counts.empty() ? "" : ", ") + std::to_string(v.get<int>()) + " " + k;
  h.push_back("tier: " + d.tier + " · " + std::to_string(d.runs.size()) + " runs (" + counts + ") · sweep started " +
              sweep.value("started", std::string("?")) + ", " + fmt_num(sweep.value("wall_seconds", 0.0), 3) +
              " s wall, " + fmt_num(M.value("cpu_seconds", 0.0), 3) + " solver CPU s, " +
              std::to_string(sweep.value("jobs", 1)) + " job(s)");
  std::string avail, not_avail;
  for (auto& c : d.configs) {
    std::string label = c.label;
    if (!c.only_scenes.empty()) {
      label += " (on ";
      for (std::size_t i = 0; i < c.only_scenes.size(); ++i) label += (i ? ", " : "") + c.only_scenes[i];
      label += " only)";
    }
    (c.available ? avail : not_avail) += std::string((c.available ? avail : not_avail).empty() ? "" : ", ") + label;
  }
  h.push_back("configurations: " + avail + (not_avail.empty() ? "" : " · not available (not built yet): " + not_avail));
  return h;
}

DocSection summary_section(const SweepData& d) {
  DocSection s;
  s.title = "Summary";
  std::vector<std::string> failed;
  for (auto& r : d.runs)
    if (r.status != "completed" && r.results) {
      std::string e = r.results->value("error", "");
      if (e.size() > 160) e = e.substr(0, 157) + "...";
      failed.push_back("`" + r.scene + "` · " + r.label + " · N=" + std::to_string(r.n) + ": " + r.status +
                       (e.empty() ? "" : " — " + e));
    } else if (!r.results) {
      failed.push_back("`" + r.scene + "` · " + r.label + " · N=" + std::to_string(r.n) + ": " + r.status);
    }
  if (failed.empty())
    s.paragraph("Every run completed.");
  else {
    s.paragraph(std::to_string(failed.size()) + " run(s) did not complete (recorded, the sweep went on):");
    s.list(failed);
  }
  std::vector<std::string> gaps;
  for (auto& c : d.configs)
    if (!c.available) gaps.push_back("configuration " + c.label + ": " + c.reason);
  if (d.merged.contains("scenes"))
    for (auto& sc : d.merged["scenes"])
      if (!sc.value("available", true))
        gaps.push_back("scene " + sc.value("name", std::string()) + ": " + sc.value("reason", std::string()));
  if (!gaps.empty()) {
    s.paragraph("Not available in this build (shown as n/a columns and rows):");
    s.list(gaps);
  }
  std::vector<std::string> skipped;
  for (auto& x : d.merged.value("skipped", json::array())) skipped.push_back(x.get<std::string>());
  if (!skipped.empty()) {
    // The exact solver skips every scene without an exact solution: one line for all of those.
    std::vector<std::string> other;
    int no_exact = 0;
    for (auto& x : skipped) (x.find("no exact solution") != std::string::npos ? (void)++no_exact : other.push_back(x));
    s.paragraph("Not run by design: " + std::to_string(no_exact) +
                " scene(s) without an exact solution for the `exact` pseudo-solver" +
                (other.empty() ? "." : "; and these, over a tier budget (problems/suites/suites.json `budget`):"));
    if (other.size() > 60) {
      const std::size_t more = other.size() - 60;
      other.resize(60);
      other.push_back("... and " + std::to_string(more) + " more (plan.json `skipped`)");
    }
    if (!other.empty()) s.list(other);
  }
  return s;
}

DocSection runs_section(const SweepData& d) {
  DocSection s;
  s.title = "Every run";
  // The cost model (harness/cost_model.hpp) checked on this sweep: each run predicted from the others
  // (its own scene, configuration and N left out).
  const CostModel model = CostModel::from_results(d.merged);
  std::vector<double> errors;
  double total_pred = 0, total_meas = 0;
  DocTable t;
  t.header = {"scene",
              "configuration",
              "N",
              "roles",
              "status",
              "steps",
              "CPU s",
              "wall s",
              "updates / CPU s",
              "peak RSS MB",
              "solver bytes / element",
              "predicted CPU s (held out)"};
  for (auto& r : d.runs) {
    std::string roles;
    for (auto& x : r.roles) roles += (roles.empty() ? "" : "+") + x;
    if (!r.results) {
      t.rows.push_back({r.scene, r.label, std::to_string(r.n), roles, r.status});
      continue;
    }
    const json& R = *r.results;
    const double cpu = R.value("cpu_seconds", 0.0);
    const CostPrediction p =
        model.predict(r.scene, r.label, R.value("dimension", 0), r.n, R.value("elements", 0.0), r.n);
    if (r.status == "completed" && cpu >= 2 && std::isfinite(p.cpu)) {  // runs under 2 s: noise
      errors.push_back(std::abs(p.cpu / cpu - 1));
      total_pred += p.cpu;
      total_meas += cpu;
    }
    t.rows.push_back({r.scene, r.label, std::to_string(r.n) + (r.seed >= 0 ? " seed " + std::to_string(r.seed) : ""),
                      roles, r.status, std::to_string(R.value("steps", 0LL)), fmt_num(cpu, 3),
                      fmt_num(R.value("wall_seconds", 0.0), 3), fmt_num(R.value("updates_per_cpu_second", 0.0), 3),
                      fmt_num(R.value("peak_rss_bytes", 0.0) / 1048576.0, 3),
                      fmt_num(R.value("bytes_per_element", 0.0), 3), std::isfinite(p.cpu) ? fmt_num(p.cpu, 3) : "—"});
  }
  std::string model_line;
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end());
    const double med = errors.size() % 2 ? errors[errors.size() / 2]
                                         : 0.5 * (errors[errors.size() / 2 - 1] + errors[errors.size() / 2]);
    model_line =
        " Predicted CPU s: the cost model (`sweep --dry-run`) with this run's own scene, configuration and N "
        "left out; over the " +
        std::to_string(errors.size()) + " completed runs of 2 CPU s or more, median error " + fmt_num(100 * med, 3) +
        "%, total " + fmt_num(total_pred, 4) + " against " + fmt_num(total_meas, 4) + " CPU s (" +
        fmt_num(100 * (total_pred / total_meas - 1), 3) + "%).";
  }
  t.caption =
      "CPU s: the solver's own CPU time (metrics and I/O excluded), one thread; wall time on a shared machine is "
      "noisy." +
      model_line;
  s.table(t);
  return s;
}

json doc_tables_json(const Doc& doc, const std::vector<std::string>& missing) {
  json j = {
      {"title", doc.title}, {"header", doc.header_lines}, {"sections", json::array()}, {"missing_figures", missing}};
  for (auto& sec : doc.sections) {
    json s = {{"title", sec.title}, {"tables", json::array()}, {"figures", json::array()}};
    for (auto& b : sec.blocks) {
      if (b.kind == DocBlock::Kind::table)
        s["tables"].push_back({{"caption", b.table.caption}, {"header", b.table.header}, {"rows", b.table.rows}});
      if (b.kind == DocBlock::Kind::figure)
        for (auto& f : b.figures)
          s["figures"].push_back({{"png", f.png}, {"caption", f.caption}, {"missing", f.missing}, {"why", f.why}});
    }
    j["sections"].push_back(s);
  }
  return j;
}

}  // namespace

ReportOutcome write_report(const std::string& dir) {
  if (!fs::exists(fs::path(dir) / "results.json")) {
    if (!fs::exists(fs::path(dir) / "plan.json"))
      throw ConfigError(dir, "results.json", "not a sweep directory (run `hydrobench sweep` first)");
    merge_sweep(dir);  // an interrupted sweep: report what there is
  }
  const SweepData data = load_sweep_data(dir);
  ReportContext c(data, dir);

  Doc doc;
  doc.title = "hydrobench report — " + data.tier + " tier";
  doc.header_lines = header_lines(data);
  doc.sections.push_back(summary_section(data));
  doc.sections.push_back(thesis_table_section(c));
  doc.sections.push_back(accuracy_cost_section(c));
  doc.sections.push_back(stability_section(c));
  doc.sections.push_back(timestep_section(c));

  DocSection figs;
  figs.title = "Thesis figures";
  figs.paragraph(
      "Kimmig 2018 Figs. 5.1-5.7 redrawn from each configuration's tier run, exact solution in red where one exists. "
      "Data (.dat) and gnuplot scripts (.gp) sit beside each PNG in figures/.");
  comparison_figures(c, figs);
  gresho_figures(c, figs);
  sod_figures(c, figs);
  sedov_profile_figures(c, figs);
  sedov_slice_figures(c, figs);
  khi_time_grid_figures(c, figs);
  khi_image_figures(c, figs);
  khi_mode_figure(c, figs);
  blob_slice_figures(c, figs);
  blob_survival_figure(c, figs);
  effects_figures(c, figs);
  doc.sections.push_back(figs);
  doc.sections.push_back(runs_section(data));

  // Missing figures go near the top, so nobody mistakes an absent plot for a good one.
  DocSection miss;
  miss.title = "Figures not drawn";
  if (c.missing.empty())
    miss.paragraph("None: every figure was drawn (gnuplot " + c.gnuplot.exe + ", terminal " + c.gnuplot.terminal +
                   ").");
  else {
    miss.paragraph(std::to_string(c.missing.size()) + " figure(s) missing" +
                   (c.gnuplot.available
                        ? ""
                        : " — " + c.gnuplot.why + "; the tables, data files and .gp scripts are written regardless") +
                   ":");
    miss.list(c.missing);
  }
  doc.sections.insert(doc.sections.begin() + 1, miss);

  ReportOutcome out;
  out.markdown = (fs::path(dir) / "report.md").string();
  out.html = (fs::path(dir) / "index.html").string();
  out.json = (fs::path(dir) / "report.json").string();
  write_file_atomic(out.markdown, render_markdown(doc));
  write_file_atomic(out.html, render_html(doc, dir));
  write_file_atomic(out.json, doc_tables_json(doc, c.missing).dump(1) + "\n");
  out.missing = c.missing;
  for (auto& sec : doc.sections)
    for (auto& b : sec.blocks)
      for (auto& f : b.figures) out.figures_drawn += !f.missing;
  return out;
}

int report_cli(const std::vector<std::string>& a) {
  if (a.size() != 1 || a[0].rfind("--", 0) == 0)
    throw ConfigError("command line", "report", "expected `report DIR` (a sweep directory)");
  const ReportOutcome o = write_report(a[0]);
  std::cout << "report: " << o.markdown << ", " << o.html << " (" << o.figures_drawn << " figures";
  if (!o.missing.empty()) std::cout << ", " << o.missing.size() << " not drawn: see the report";
  std::cout << ")\n";
  return 0;
}

}  // namespace hb
