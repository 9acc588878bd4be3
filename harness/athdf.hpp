// Athena++'s HDF5 output (.athdf) for the Cartesian mesh, so a user of Athena++ opens our mesh runs
// with the tools they already have (yt's athena_pp frontend: `yt.load("snapshot_000.athdf")`;
// Athena++'s own vis/python/athena_read.py). The layout is Athena++'s (its outputs/athena_hdf5.cpp,
// read here from the format, not the code): root attributes NumCycles, Time, Coordinates =
// "cartesian", RootGridX1..3 = {min, max, ratio 1}, RootGridSize, NumMeshBlocks, MeshBlockSize,
// MaxLevel = 0, NumVariables, DatasetNames, VariableNames; datasets Levels, LogicalLocations,
// x1f/x2f/x3f (faces) and x1v/x2v/x3v (centres) per block, and "prim" indexed
// [variable][block][k][j][i] with the variables rho, press, vel1, vel2, vel3 in double precision
// (Athena++'s -h5double). The whole mesh is one meshblock, in the scene's own coordinates (Athena++
// takes the true domain from RootGridX*); a 2D run has one cell along x3 of the thickness dx.
#pragma once
#include <string>

#include "harness/xdmf.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

// `mesh`: the cells (n, lower corner, cell size, unused axes one cell); the snapshot's cells in
// x-fastest order. Written atomically.
void write_athdf(const std::string& path, const Snapshot& s, const XdmfMesh& mesh, long long cycle);

// Its XDMF sidecar (`<athdf>.xdmf`, as Athena++ writes one): the uniform mesh as a 3DCoRectMesh (a 2D
// or 1D run one cell thick) and each variable of "prim" as a hyperslab of the one meshblock. Read by
// ParaView's XDMF Reader (the XDMF 2 one; its Xdmf3 readers do not take hyperslab attributes: open
// snapshot_NNN.xdmf with those).
void write_athdf_xdmf(const std::string& path, const std::string& athdf_name, const XdmfMesh& mesh, double time);

}  // namespace hb
