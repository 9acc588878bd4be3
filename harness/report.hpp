// `hydrobench report DIR`: turns a sweep into DIR/report.md, a self-contained DIR/index.html and
// DIR/report.json (the same tables as data), with the figures in DIR/figures/ (PNG + data + .gp).
// Sections, each built in its own file: thesis comparison (thesis_table.cpp), what accuracy costs
// (convergence.cpp), stability matrix (stability_matrix.cpp), the thesis figures
// (figures_*.cpp), then every run's cost. Machine, compiler, commit and tier come first.
#pragma once
#include <string>
#include <vector>

#include "harness/report_doc.hpp"

namespace hb {

struct ReportOutcome {
  std::string markdown, html, json;  // paths written
  int figures_drawn = 0;
  std::vector<std::string> missing;  // figures not drawn, with the reason
};

// Throws ConfigError when DIR holds no sweep.
ReportOutcome write_report(const std::string& dir);

int report_cli(const std::vector<std::string>& args);

}  // namespace hb
