// HDF5 snapshots in the GADGET layout (DESIGN.md "Output formats"), opened by yt's gadget_hdf5
// frontend (checked by a ctest test with Debian's python3-yt):
//
//   /Header      attributes: BoxSize (scalar double), Time, Redshift = 0, Dimension (int),
//                NumPart_ThisFile, NumPart_Total, NumPart_Total_HighWord (6 x uint32, type 0 = gas),
//                MassTable (6 x double, zeros: masses are per particle), NumFilesPerSnapshot = 1,
//                Omega0 = 0, OmegaLambda = 0, HubbleParam = 1 (non-cosmological; yt does not
//                require the last three, other GADGET readers do).
//   /PartType0   Coordinates (N x 3, also in 1D/2D: unused components 0), Velocities (N x 3),
//                Masses, Density, InternalEnergy, Pressure, SmoothingLength, Volume (N doubles),
//                ParticleIDs (N x uint64).
//   /Parameters  the effective parameters (scene + options), flattened into attributes:
//                nested keys joined with '.', array elements as "key.0", "key.1"... except arrays of
//                numbers, which become one 1-D attribute; strings are fixed-length, NUL-terminated
//                ASCII (non-ASCII characters escaped as \uXXXX and '\' as "\\"); integers int64,
//                reals double, booleans int8 enums {FALSE, TRUE} (as h5py writes them); null,
//                {} and [] as the strings "null", "{}", "[]".
//   /Xdmf/Vertices  N x 1 uint64, 0..N-1: the point set's connectivity for the XDMF sidecar
//                (harness/xdmf.hpp), which ParaView, VisIt and meshio read beside this file.
//   No Code, Config or Constants groups or attributes (they make yt pick the SWIFT frontend).
//
// Coordinates are stored exactly as the solver has them (a box not starting at the origin, e.g. sod's
// [-10, 10], keeps its coordinates; yt opens such files as they are, or pass
// yt.load(path, bounding_box=...) for a box other than [0, BoxSize]^3). Everything is double
// precision, so read_snapshot(write_snapshot(s)) is bit-identical.
// The file is written to a temporary name in the same directory and renamed (atomic).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "solvers/snapshot.hpp"

namespace hb {

// Throws std::invalid_argument if the Snapshot's arrays differ in length, std::runtime_error on an
// I/O failure (nothing is left behind at `path` or in its directory).
void write_snapshot(const std::string& path, const Snapshot& s, double box_size, const nlohmann::json& parameters);

// Throws ConfigError(path, entry, expectation) for a missing, unreadable or malformed file.
Snapshot read_snapshot(const std::string& path);

struct SnapshotHeader {
  double box_size = 0;
  double time = 0;
  int dim = 0;
  std::uint64_t num_particles = 0;
};
SnapshotHeader read_snapshot_header(const std::string& path);

// The /Parameters group as a flat JSON object {"tiers.quick.n": 64, "outputs": [..], ...}, strings
// unescaped. (Flattening is not reversible in general: "a.0" may have been an array element.)
nlohmann::json read_snapshot_parameters(const std::string& path);

// The flattening write_snapshot applies (exposed for tests and for readers of /Parameters).
nlohmann::json flatten_parameters(const nlohmann::json& parameters);

}  // namespace hb
