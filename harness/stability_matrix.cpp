#include "harness/stability_matrix.hpp"

#include <algorithm>
#include <cmath>

#include "harness/snapshot_io.hpp"

namespace hb {

using json = nlohmann::json;

namespace {

std::string short_failure(const RunRef& r) {
  const json& R = *r.results;
  if (R.contains("failure") && R["failure"].is_object()) {
    const json& f = R["failure"];
    return "failed: " + f.value("quantity", std::string("?")) + " at t=" + fmt_num(f.value("time", 0.0), 3) +
           ", step " + std::to_string(f.value("step", 0LL));
  }
  std::string e = R.value("error", "");
  if (e.size() > 80) e = e.substr(0, 77) + "...";
  return r.status + (e.empty() ? "" : ": " + e);
}

// Minimum density and pressure over every snapshot the run wrote (NaN when it wrote none).
std::pair<double, double> minima(const ReportContext& c, const RunRef& r) {
  double rmin = std::nan(""), pmin = std::nan("");
  if (!r.results || !r.results->contains("outputs")) return {rmin, pmin};
  for (auto& o : (*r.results)["outputs"]) {
    if (!o.contains("snapshot")) continue;
    try {
      const Snapshot s = read_snapshot(c.data.path_of(r, o["snapshot"].get<std::string>()));
      for (std::size_t i = 0; i < s.size(); ++i) {
        rmin = std::isnan(rmin) ? s.rho[i] : std::min(rmin, s.rho[i]);
        pmin = std::isnan(pmin) ? s.P[i] : std::min(pmin, s.P[i]);
      }
    } catch (const std::exception&) {
    }
  }
  return {rmin, pmin};
}

}  // namespace

DocSection stability_section(ReportContext& c) {
  DocSection s;
  s.title = "Stability matrix";
  std::vector<std::string> scenes;
  if (c.data.merged.contains("scenes"))
    for (auto& sc : c.data.merged["scenes"])
      if (sc.value("suite", "") == "stability") scenes.push_back(sc.value("name", ""));
  if (scenes.empty()) {
    s.paragraph("No stability-suite scene in this sweep.");
    return s;
  }
  s.paragraph(
      "Each hard case must run to its end time with finite, positive density and pressure, or stop with the clear "
      "error "
      "of DESIGN.md (a finding, not a crash). \"passed\": completed; \"failed: quantity at t, step\": the recorded "
      "numerical failure; \"interrupted\": hit the per-run wall-time limit of the tier.");
  DocTable m;
  m.header = {"scene", "N"};
  const auto columns = c.data.columns_for(scenes);
  for (const ConfigColumn* cfg : columns) m.header.push_back(cfg->label);
  DocTable d;
  d.header = {"scene", "configuration", "N",          "status",       "steps",         "CPU s",   "min rho",
              "min P", "mass err",      "energy err", "momentum err", "scene metrics", "counters"};
  for (auto& sc : scenes) {
    const json* info = c.data.scene_info(sc);
    std::vector<std::string> row = {sc, info ? std::to_string(info->value("n", 0)) : ""};
    if (info && !info->value("available", true)) {
      row.push_back("scene not available: " + info->value("reason", ""));
      m.rows.push_back(row);
      continue;
    }
    for (const ConfigColumn* cfg : columns) {
      if (!cfg->available) {
        row.push_back("n/a");
        continue;
      }
      const RunRef* r = c.data.find(sc, cfg->label);
      if (!r || !r->results) {
        row.push_back(r ? r->status : "—");
        continue;
      }
      row.push_back(r->status == "completed" ? "passed" : short_failure(*r));
      const json& R = *r->results;
      const auto [rmin, pmin] = minima(c, *r);
      // The scene's own measures (post-shock density, shock position, max |P/P0 - 1|...): the summary
      // without the conservation errors above and the _raw / _spacings variants.
      std::string own;
      if (R.contains("summary"))
        for (auto& [k, v] : R["summary"].items()) {
          if (k == "mass_rel_err" || k == "energy_rel_err" || k == "momentum_err") continue;
          if (k.size() > 4 && (k.ends_with("_raw") || k.ends_with("_spacings"))) continue;
          if (!v.is_number()) continue;
          own += (own.empty() ? "" : ", ") + k + "=" + fmt_num(v.get<double>(), 3);
        }
      std::string counters;
      if (R.contains("counters"))
        for (auto& [k, v] : R["counters"].items())
          if (!v.is_number() || v.get<double>() != 0) counters += (counters.empty() ? "" : ", ") + k + "=" + v.dump();
      d.rows.push_back({sc, cfg->label, std::to_string(r->n), r->status, std::to_string(R.value("steps", 0LL)),
                        fmt_num(R.value("cpu_seconds", 0.0), 3), fmt_num(rmin), fmt_num(pmin),
                        fmt_num(run_metric(R, "mass_rel_err"), 2), fmt_num(run_metric(R, "energy_rel_err"), 2),
                        fmt_num(run_metric(R, "momentum_err"), 2), own.empty() ? "—" : own,
                        counters.empty() ? "—" : counters});
    }
    m.rows.push_back(row);
  }
  s.table(m);
  d.caption =
      "Per run: minimum density and pressure over the snapshots at the output times; conservation errors between "
      "the first and last output (PROBLEMS.md); the scene's own metrics at the last output; counters the solver "
      "reports (only non-zero ones).";
  s.table(d);
  return s;
}

}  // namespace hb
