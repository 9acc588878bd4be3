// HDF5 snapshots in SWIFT's layout (DESIGN.md "Output formats"), which `yt.load(path)` opens with no
// arguments through its SWIFT frontend, in code units that read as cgs and on the true domain
// (checked by a ctest test with Debian's python3-yt); GADGET readers find their fields too:
//
//   /Header      attributes: Code = "SWIFT", BoxSize (3 doubles: the box's sides; an axis the run does
//                not have gets the largest side, a thin 3D box), Dimension = 3 (yt cannot open a 1D or
//                2D SWIFT file), HydrobenchDimension (the run's own), HydrobenchOrigin (3 doubles: the
//                box's lower corner), Time, Redshift = 0, Scale-factor = 1, NumPart_ThisFile,
//                NumPart_Total, NumPart_Total_HighWord (6 x uint32, type 0 = gas), MassTable (6 x 0:
//                masses are per particle), NumFilesPerSnapshot = 1, Flag_Entropy_ICs (6 x 0),
//                Omega0 = 0, OmegaLambda = 0, HubbleParam = 1.
//   /PartType0   Coordinates (N x 3) relative to HydrobenchOrigin, so every element is inside
//                [0, BoxSize]; unused axes at their mid-plane (yt's default slice cuts through a 2D
//                run). Velocities (N x 3), Masses, Density, InternalEnergy, Pressure, SmoothingLength,
//                Volume (N doubles), ParticleIDs (N x uint64).
//   /Units       SWIFT's five "Unit ... in cgs (U_x)" attributes, all 1 (the scenes are dimensionless).
//   /RuntimePars PeriodicBoundariesOn; /Policy "cosmological integration" = 0; /Cosmology
//                "Cosmological run" = 0; /HydroScheme, /SubgridScheme (empty; yt opens them).
//   /Parameters  the effective parameters (scene + options), flattened into attributes:
//                nested keys joined with '.', array elements as "key.0", "key.1"... except arrays of
//                numbers, which become one 1-D attribute; strings are fixed-length, NUL-terminated
//                ASCII (non-ASCII characters escaped as \uXXXX and '\' as "\\"); integers int64,
//                reals double, booleans int8 enums {FALSE, TRUE} (as h5py writes them); null,
//                {} and [] as the strings "null", "{}", "[]".
//   /Xdmf/Vertices  N x 1 uint64, 0..N-1: the point set's connectivity for the XDMF sidecar
//                (harness/xdmf.hpp), which ParaView, VisIt and meshio read beside this file.
//
// read_snapshot adds HydrobenchOrigin back (and reads the older GADGET-layout files, whose
// coordinates are the scene's): everything is double precision, so a round trip is bit-identical for
// a box starting at 0 and within an ulp of the box's corner otherwise (sod's [-10, 10]).
// The file is written to a temporary name in the same directory and renamed (atomic).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "problems/vocabulary/vec.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

// Throws std::invalid_argument if the Snapshot's arrays differ in length, std::runtime_error on an
// I/O failure (nothing is left behind at `path` or in its directory).
// The scene's box: Coordinates are stored relative to `lo` (yt takes every box as [0, BoxSize]).
struct SnapshotBox {
  Vec3 lo{0, 0, 0}, length{1, 1, 1};
  bool periodic = false;  // every axis periodic (SWIFT's RuntimePars/PeriodicBoundariesOn)
};
void write_snapshot(const std::string& path, const Snapshot& s, const SnapshotBox& box,
                    const nlohmann::json& parameters);

// Throws ConfigError(path, entry, expectation) for a missing, unreadable or malformed file.
Snapshot read_snapshot(const std::string& path);

struct SnapshotHeader {
  double box_size = 0;  // the largest side
  double time = 0;
  int dim = 0;  // the run's dimension (HydrobenchDimension, else Dimension)
  std::uint64_t num_particles = 0;
  bool shifted = false;  // Coordinates relative to origin (HydrobenchOrigin present)
  Vec3 origin{0, 0, 0};
};
SnapshotHeader read_snapshot_header(const std::string& path);

// The /Parameters group as a flat JSON object {"tiers.quick.n": 64, "outputs": [..], ...}, strings
// unescaped. (Flattening is not reversible in general: "a.0" may have been an array element.)
nlohmann::json read_snapshot_parameters(const std::string& path);

// The flattening write_snapshot applies (exposed for tests and for readers of /Parameters).
nlohmann::json flatten_parameters(const nlohmann::json& parameters);

}  // namespace hb
