// The stability matrix: hard cases x solver configurations, passed (ran to its end time with
// positive density and pressure) or failed with the reason DESIGN.md's error policy recorded, and
// per run the minimum density and pressure over its snapshots, conservation errors and the
// solver's counters (positivity fixes used).
#pragma once
#include "harness/report_context.hpp"

namespace hb {

DocSection stability_section(ReportContext& c);

}  // namespace hb
