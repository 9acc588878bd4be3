#include "harness/timestep_table.hpp"

#include <cmath>
#include <sstream>

namespace hb {

using json = nlohmann::json;

std::string global_step_label(const std::string& label) {
  const auto open = label.find('[');
  if (open == std::string::npos || label.back() != ']') return "";
  std::stringstream inner(label.substr(open + 1, label.size() - open - 2));
  std::string item, kept;
  bool found = false;
  while (std::getline(inner, item, ',')) {
    if (item == "timestep=individual") {
      found = true;
      continue;
    }
    kept += (kept.empty() ? "" : ",") + item;
  }
  if (!found) return "";
  return label.substr(0, open) + (kept.empty() ? "" : "[" + kept + "]");
}

namespace {

// The largest ideal speed-up over the run's outputs: the bins at an output are those the interval
// ended with, and the costliest interval (the one with the most work saved) sets the run's scale.
double ideal_gain(const json& R) {
  double best = std::nan("");
  for (auto& o : R.value("outputs", json::array()))
    if (o.contains("ideal_speedup") && o["ideal_speedup"].is_number())
      best = std::isnan(best) ? o["ideal_speedup"].get<double>() : std::max(best, o["ideal_speedup"].get<double>());
  return best;
}

std::string metric_pairs(const json& G, const json& I) {
  std::string s;
  if (!G.contains("summary") || !I.contains("summary")) return "—";
  for (auto& [k, v] : G["summary"].items()) {
    if (k == "mass_rel_err" || k == "momentum_err") continue;
    if (k.size() > 4 && (k.ends_with("_raw") || k.ends_with("_spacings"))) continue;
    if (!v.is_number() || !I["summary"].contains(k) || !I["summary"][k].is_number()) continue;
    s += (s.empty() ? "" : ", ") + k + " " + fmt_num(v.get<double>(), 4) + " → " +
         fmt_num(I["summary"][k].get<double>(), 4);
  }
  return s.empty() ? "—" : s;
}

}  // namespace

DocSection timestep_section(ReportContext& c) {
  DocSection s;
  s.title = "Global vs individual time steps";
  s.paragraph(
      "The Lagrangian families as production codes run them: each element on its own power-of-two step "
      "(`timestep=individual`: an integer timeline, the Saitoh & Makino 2009 limiter with wake-up; GADGET-2's "
      "kick-drift-kick for SPH with each pair's impulse over the smaller of its two steps given to both "
      "particles (`reactions=exchanged`), conservative pair fluxes at the smaller step for MFM/MFV as in SWIFT's "
      "GIZMO scheme, AREPO's local time steps for `voronoi`, each tick's mesh built for the active cells only), beside "
      "the same configuration advancing every element on the smallest step. `cartesian` keeps one global step, "
      "as Athena++ does; `voronoi` runs with shaping_sound_speed=coldest in both columns, which its 3D blasts "
      "need with individual steps (docs/voronoi.md). Gain: CPU s global / individual; ideal: the largest "
      "speed-up an output's bin histogram implies "
      "(work of all elements on the smallest step over the work of the bins). Metrics: global → individual.");
  DocTable t;
  t.header = {"scene",
              "N",
              "configuration",
              "CPU s global",
              "CPU s individual",
              "gain",
              "ideal",
              "steps g/i",
              "updates global",
              "updates individual",
              "status i",
              "metrics (global → individual)"};
  for (const RunRef& r : c.data.runs) {
    const std::string base = global_step_label(r.label);
    if (base.empty()) continue;
    const RunRef* g = c.data.find(r.scene, base, r.n, r.seed);
    std::vector<std::string> row = {r.scene, std::to_string(r.n), base};
    if (!r.results || !g || !g->results) {
      row.insert(row.end(), {g && g->results ? fmt_num(g->results->value("cpu_seconds", 0.0), 3) : "—",
                             r.results ? fmt_num(r.results->value("cpu_seconds", 0.0), 3) : "—", "—", "—", "—", "—",
                             "—", r.status, g ? "global run: " + g->status : "no global-step run of this N"});
      t.rows.push_back(row);
      continue;
    }
    const json &G = *g->results, &I = *r.results;
    const double cg = G.value("cpu_seconds", 0.0), ci = I.value("cpu_seconds", 0.0);
    row.insert(row.end(), {fmt_num(cg, 3), fmt_num(ci, 3),
                           ci > 0 && g->status == "completed" ? fmt_num(cg / ci, 3) : "—", fmt_num(ideal_gain(I), 3),
                           std::to_string(G.value("steps", 0LL)) + " / " + std::to_string(I.value("steps", 0LL)),
                           fmt_num(G.value("element_updates", 0.0), 4), fmt_num(I.value("element_updates", 0.0), 4),
                           r.status, metric_pairs(G, I)});
    t.rows.push_back(row);
  }
  if (t.rows.empty()) {
    s.paragraph("No run with `timestep=individual` in this sweep.");
    return s;
  }
  t.caption =
      "CPU s: the solver's own time on one thread. updates: element updates (active elements only with "
      "individual steps). A gain below half the ideal points at the per-tick O(N) passes (drift, neighbour "
      "search), not at the bins.";
  s.table(t);
  return s;
}

}  // namespace hb
