#include "harness/output_files.hpp"

#include <cstdio>
#include <filesystem>
#include <vector>

#include "harness/athdf.hpp"
#include "harness/atomic_file.hpp"
#include "harness/snapshot_io.hpp"
#include "harness/xdmf.hpp"

namespace hb {

namespace fs = std::filesystem;

namespace {

std::string numbered(const char* pattern, std::size_t index) {
  char name[64];
  std::snprintf(name, sizeof name, pattern, index);
  return name;
}

}  // namespace

void write_output_files(const std::string& dir, std::size_t index, const Snapshot& snap, const Scene& scene,
                        const std::string& solver, const nlohmann::json& parameters, long long steps,
                        const nlohmann::json& earlier, nlohmann::json& output) {
  const std::string name = numbered("snapshot_%03zu.h5", index), xdmf_name = numbered("snapshot_%03zu.xdmf", index);
  SnapshotBox box;
  box.periodic = scene.all_periodic();
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = a < scene.dim ? scene.box.lo[a] : 0.0;
    box.length[a] = a < scene.dim ? scene.box.length(a) : 0.0;
  }
  write_snapshot((fs::path(dir) / name).string(), snap, box, parameters);
  // The XDMF sidecar (ParaView, VisIt): the Cartesian mesh as a mesh, everything else as points.
  XdmfMesh mesh;
  const auto shape = scene.grid_shape();
  const bool grid = solver == "cartesian" && snap.size() == std::size_t(shape[0]) * shape[1] * shape[2];
  for (int a = 0; a < 3; ++a) {
    mesh.n[a] = a < scene.dim ? shape[a] : 1;
    mesh.lo[a] = a < scene.dim ? scene.box.lo[a] : 0.0;
    mesh.dx[a] = a < scene.dim ? scene.box.length(a) / shape[a] : scene.box.length(0) / shape[0];
  }
  write_xdmf((fs::path(dir) / xdmf_name).string(), name, snap, grid ? &mesh : nullptr);
  output["snapshot"] = name;
  output["xdmf"] = xdmf_name;
  if (grid) {  // the mesh also as Athena++ writes it (yt's athena_pp frontend, athena_read.py)
    const std::string athdf_name = numbered("snapshot_%03zu.athdf", index);
    write_athdf((fs::path(dir) / athdf_name).string(), snap, mesh, steps);
    write_athdf_xdmf((fs::path(dir) / (athdf_name + ".xdmf")).string(), athdf_name, mesh, snap.time);
    output["athdf"] = athdf_name;
  }
  // the series: earlier outputs' sizes from their headers (a restart does not hold them)
  std::vector<XdmfOutput> series;
  for (auto& prev : earlier)
    if (prev.contains("snapshot")) {
      const std::string f = prev["snapshot"].get<std::string>();
      const SnapshotHeader hd = read_snapshot_header((fs::path(dir) / f).string());
      series.push_back({f, std::size_t(hd.num_particles), hd.time});
    }
  series.push_back({name, snap.size(), snap.time});
  write_file_atomic((fs::path(dir) / "snapshots.xdmf").string(), xdmf_series_text(series, grid ? &mesh : nullptr));
}

}  // namespace hb
