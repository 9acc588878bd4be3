// The "global vs individual time steps" table (issue 22): every run of a configuration with
// timestep=individual beside the run of the same configuration without it (same scene, N, seed),
// with the CPU time each took, the steps, the element updates, the gain against the ideal one the
// bin histogram implies, and the scene's metrics of both.
#pragma once
#include "harness/report_context.hpp"

namespace hb {

// "mfm[kernel=x,timestep=individual]" -> "mfm[kernel=x]"; "" if the label has no
// timestep=individual option.
std::string global_step_label(const std::string& label);

DocSection timestep_section(ReportContext& c);

}  // namespace hb
