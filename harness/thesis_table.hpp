// The thesis comparison table: one row per (scene, metric, time, N), one column per solver
// configuration (unavailable ones shown as such), beside the published values of
// problems/suites/literature.json — Kimmig 2018's raw values read off its figures, Hopkins 2015's,
// and the peers of MEASURED.md — each labelled raw or normalised and with the N it was measured at.
#pragma once
#include "harness/report_context.hpp"

namespace hb {

std::string literature_path();  // problems/suites/literature.json
DocSection thesis_table_section(ReportContext& c);

// "raw", "normalised", "error" or "value", from the metric's name (PROBLEMS.md conventions).
std::string metric_kind(const std::string& metric);

}  // namespace hb
