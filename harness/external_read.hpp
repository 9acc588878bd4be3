// Reading other codes' outputs into the solver-neutral Snapshot, for `hydrobench score`
// (docs/external.md). Three formats, told apart by what the file holds:
//  - SWIFT snapshots and ICs (Header/Dimension or Header/Code = "SWIFT"): PartType0 with SWIFT's
//    plural names (Densities, InternalEnergies, SmoothingLengths, Pressures) or the IC's singular
//    ones; SWIFT's h is its kernel's h (Dehnen & Aly 2012), the support radius is H = kernel_gamma h
//    (HydroScheme/"Kernel gamma" when the file says, else the cubic spline's for its dimension);
//    hydrobench's own snapshots (Header/HydrobenchDimension) store H itself.
//  - GADGET / GIZMO HDF5 (scalar BoxSize, no Dimension): singular names (Density, InternalEnergy,
//    SmoothingLength = the kernel's support radius, GADGET's convention). A snapshot split over
//    NumFilesPerSnapshot files is read whole from its first part, NAME.0.hdf5; the parts must add up
//    to NumPart_Total (a single file's too).
//  - Athena++ .athdf (root RootGridSize): "prim" (rho, press, vel1-3) or "cons" (dens, Etot,
//    mom1-3), single or double precision, any number of meshblocks of a uniform mesh (Levels all 0),
//    with or without ghost zones; the blocks are assembled into the global array, x fastest, first.
// Particle coordinates of SWIFT and GADGET files are relative to the box's corner [0, L) (as
// `hydrobench export` writes them): the scene's lower corner is added back (hydrobench's own files
// say their origin). Fields are read as double whatever their precision; particles are sorted by
// their IDs. Pressure is read if the file has it, else (gamma - 1) rho u, with the scene's gamma.
#pragma once
#include <string>

#include "problems/scene.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

struct ExternalSnapshot {
  std::string path;
  std::string format;                // "swift", "gadget", "athena++", "hydrobench"
  std::string variables;             // athena++: "prim" or "cons"; particles: ""
  Snapshot snap;                     // in the scene's coordinates; snap.time the file's time
  int file_dim = 0;                  // the dimension the file states (0: it does not)
  Vec3 box{0, 0, 0};                 // the box sides the file states (0: not stated)
  bool box_is_largest_side = false;  // GADGET: one BoxSize, the largest side
  int periodic = -1;                 // 1 / 0 as the file states, -1 unknown
  int meshblocks = 0, ghost_zones = 0;
  int files = 1;  // a particle snapshot split over NAME.0.hdf5 ... NAME.(k-1).hdf5 (GADGET / GIZMO with MPI)
  std::string precision;  // "float" or "double" (of the density field)
};

// Throws ConfigError(path, field, expectation) for a missing or unreadable file or field, and for a
// file whose dimension, box or boundaries disagree with the scene's.
ExternalSnapshot read_external_snapshot(const std::string& path, const Scene& scene);

}  // namespace hb
