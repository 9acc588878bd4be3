// The files a run writes at an output time: snapshot_NNN.h5 (SWIFT's layout, harness/snapshot_io.hpp),
// its XDMF sidecar and the run's snapshots.xdmf series (harness/xdmf.hpp), and for the Cartesian mesh
// snapshot_NNN.athdf with its own sidecar (harness/athdf.hpp). The runner calls it once per output.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "problems/scene.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

// Writes output `index` of the run into `dir`; records the file names in `output` ("snapshot",
// "xdmf", "athdf"). `earlier`: the outputs written before (results.json's "outputs"), for the series.
void write_output_files(const std::string& dir, std::size_t index, const Snapshot& snap, const Scene& scene,
                        const std::string& solver, const nlohmann::json& parameters, long long steps,
                        const nlohmann::json& earlier, nlohmann::json& output);

}  // namespace hb
