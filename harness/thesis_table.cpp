#include "harness/thesis_table.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "harness/paths.hpp"

namespace hb {

using json = nlohmann::json;

std::string literature_path() { return problems_dir() + "/suites/literature.json"; }

std::string metric_kind(const std::string& m) {
  auto ends = [&](const std::string& suf) {
    return m.size() >= suf.size() && m.compare(m.size() - suf.size(), suf.size(), suf) == 0;
  };
  if (ends("_raw") || m == "density_max") return "raw";
  if (m == "vphi_peak_retention" || m == "density_jump") return "normalised";
  if (m.rfind("l1_", 0) == 0 || ends("_err") || ends("_width")) return "error";
  return "value";
}

namespace {

struct Row {
  std::string scene, metric;
  double t = -1;  // -1: the run's summary (last output)
  int n = 0;
  std::vector<std::string> published;
  std::size_t order = 0;
};

std::string n_text(int n, int dim) {
  if (n <= 0) return "converged";
  return std::to_string(n) + (dim == 2 ? "²" : dim == 3 ? "³" : "");
}

bool same_t(double a, double b) { return (a < 0 && b < 0) || std::abs(a - b) < 1e-9; }

}  // namespace

DocSection thesis_table_section(ReportContext& c) {
  DocSection s;
  s.title = "Thesis comparison";
  json lit;
  try {
    lit = read_json_file_or_throw(literature_path());
  } catch (const std::exception& e) {
    s.paragraph(std::string("The published values are unavailable: ") + e.what());
    lit = json::object();
  }
  auto scene_dim = [&](const std::string& sc) {
    const json* i = c.data.scene_info(sc);
    return i ? i->value("dimension", 1) : 1;
  };
  auto tier_n = [&](const std::string& sc) {
    const json* i = c.data.scene_info(sc);
    return i ? i->value("n", 0) : 0;
  };
  auto ran_at = [&](const std::string& sc, int n) {
    return std::any_of(c.data.runs.begin(), c.data.runs.end(),
                       [&](const RunRef& r) { return r.scene == sc && r.n == n && r.results; });
  };

  std::vector<Row> rows;
  auto find_row = [&](const std::string& sc, const std::string& m, double t, int n) -> Row* {
    for (auto& r : rows)
      if (r.scene == sc && r.metric == m && same_t(r.t, t) && r.n == n) return &r;
    return nullptr;
  };
  std::size_t order = 0;
  for (auto& d : lit.value("rows", json::array())) {
    const std::string sc = d.value("scene", ""), m = d.value("metric", "");
    if (!c.data.scene_info(sc) && !ran_at(sc, tier_n(sc))) continue;  // not in this sweep
    rows.push_back({sc, m, d.value("t", -1.0), tier_n(sc), {}, order++});
  }
  for (auto& e : lit.value("entries", json::array())) {
    const std::string sc = e.value("scene", ""), m = e.value("metric", "");
    const double t = e.value("t", -1.0);
    const int n = e.value("n", 0), dim = scene_dim(sc);
    if (!c.data.scene_info(sc)) continue;
    const std::string text = e.value("code", "") + " " + (e.value("approx", false) ? "≈ " : "") +
                             fmt_num(e.value("value", 0.0)) + " (" + e.value("kind", "") + ", N=" + n_text(n, dim) +
                             ")";
    const int tn = tier_n(sc);
    int row_n = tn;
    if (n > 0 && n != tn && ran_at(sc, n)) row_n = n;
    Row* r = find_row(sc, m, t, row_n);
    if (!r) {
      // Order new rows right after the scene's other rows of the same metric.
      std::size_t o = order++;
      for (auto& x : rows)
        if (x.scene == sc && x.metric == m) o = x.order;
      rows.push_back({sc, m, t, row_n, {}, o});
      r = &rows.back();
    }
    r->published.push_back(text);
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Row& a, const Row& b) { return a.order != b.order ? a.order < b.order : a.n < b.n; });

  std::vector<std::string> row_scenes;
  for (auto& r : rows) row_scenes.push_back(r.scene);
  const auto columns = c.data.columns_for(row_scenes);
  DocTable t;
  t.header = {"scene", "metric", "kind", "t", "N"};
  for (const ConfigColumn* cfg : columns) t.header.push_back(cfg->label);
  t.header.push_back("published (code, value, kind, N)");
  for (auto& r : rows) {
    std::vector<std::string> cells = {r.scene, r.metric, metric_kind(r.metric), r.t < 0 ? "end" : fmt_num(r.t, 3),
                                      n_text(r.n, scene_dim(r.scene))};
    for (const ConfigColumn* cfg : columns) {
      if (!cfg->available) {
        cells.push_back("n/a");
        continue;
      }
      const RunRef* run = c.data.find(r.scene, cfg->label, r.n);
      if (!run || !run->results)
        cells.push_back("·");
      else if (run->status != "completed")
        cells.push_back(run->status);
      else
        cells.push_back(fmt_num(run_metric(*run->results, r.metric, r.t)));
    }
    std::string pub;
    for (auto& p : r.published) pub += (pub.empty() ? "" : "; ") + p;
    cells.push_back(pub);
    t.rows.push_back(cells);
  }
  t.caption =
      "Ours at each scene's tier N (and at the N of a published value when the ladder ran it). \"raw\" values compare "
      "with "
      "published numbers read off scatter plots (the thesis' 0.40 / 0.80 Gresho retention, 2.77 / 2.72 Sedov peak); "
      "\"normalised\" ones are divided by the exact solution binned alike (exact = 1). Sedov: compare the thesis' "
      "peaks "
      "with `density_max` on `sedov_thesis` (the thesis ran 128³, only the thesis tier matches it). \"n/a\": solver "
      "not built yet; \"·\": not run at this N (or a scene-specific configuration, problems/suites/suites.json "
      "`scene_solvers`, that runs on other rows' scenes only); \"—\": metric absent. t = end: the last output.";
  s.table(t);
  return s;
}

}  // namespace hb
