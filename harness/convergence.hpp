// What accuracy costs: per accuracy scene, the error metric of suites.json's accuracy_metrics
// through each configuration's resolution ladder, against N (convergence order) and against CPU
// seconds (cost), with the CPU seconds needed to reach the scene's target error.
#pragma once
#include <vector>

#include "harness/report_context.hpp"

namespace hb {

struct LadderPoint {
  int n = 0;
  double error = 0, cpu = 0;
};

struct PowerFit {
  double slope = 0, intercept = 0;  // log(y) = intercept + slope log(x)
  bool ok = false;                  // >= 2 points with positive x and y
};
// Least squares in log-log space.
PowerFit fit_power(const std::vector<double>& x, const std::vector<double>& y);

// CPU seconds at which the error reaches `target`: interpolated in log-log between the ladder points
// that bracket it, else extrapolated with the fit (*extrapolated = true). NaN if impossible.
double cpu_to_reach(const std::vector<LadderPoint>& pts, double target, bool* extrapolated);

// The section's tables and log-log figures.
DocSection accuracy_cost_section(ReportContext& c);

}  // namespace hb
