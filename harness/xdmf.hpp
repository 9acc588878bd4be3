// XDMF sidecars (snapshot_NNN.xdmf beside snapshot_NNN.h5), so ParaView and VisIt open every output
// (issue 24): XDMF 3 XML (xdmf.org, "XDMF Model and Format") whose DataItems point into the
// snapshot's HDF5 datasets, nothing copied.
//  - The Cartesian mesh: a 3DCoRectMesh (ORIGIN_DXDYDZ geometry, a 2D or 1D run one cell thick
//    along the unused axes) with the fields as cell data; the snapshot's cells are in x-fastest
//    order, which is XDMF's (slowest z, then y, fastest x).
//  - Particles and moving-mesh generators: a Polyvertex set with an explicit connectivity (the
//    snapshot's /Xdmf/Vertices, 0..N-1), Coordinates as XYZ geometry and the fields as node data;
//    meshio reads exactly this (one unstructured grid with explicit topology).
// Beside them, snapshots.xdmf holds every output as a temporal collection, with the times.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "problems/vocabulary/vec.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

struct XdmfMesh {
  std::array<int, 3> n{1, 1, 1};  // cells per axis
  Vec3 lo{0, 0, 0}, dx{1, 1, 1};  // lower corner and cell size (unused axes: any positive size)
};

// One output of a run's series: its snapshot file name, element count and time.
struct XdmfOutput {
  std::string h5_name;
  std::size_t elements = 0;
  double time = 0;
};

// The sidecar's text for snapshot file `h5_name` (a name in the same directory); `mesh` null: points.
std::string xdmf_text(const std::string& h5_name, const Snapshot& s, const XdmfMesh* mesh);

// snapshots.xdmf: every output of the run so far as one temporal collection (ParaView's time
// slider). The single sidecars carry no <Time> element: meshio refuses one inside a grid.
std::string xdmf_series_text(const std::vector<XdmfOutput>& outputs, const XdmfMesh* mesh);

// Writes it atomically to `path`.
void write_xdmf(const std::string& path, const std::string& h5_name, const Snapshot& s, const XdmfMesh* mesh);

}  // namespace hb
