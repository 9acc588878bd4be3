// Athena++ .athdf files of a uniform mesh in any of the layouts Athena++ itself writes: split into
// meshblocks (in Athena++'s gid order: the Z-order (Morton) of the blocks' logical locations, x1's
// bit lowest, as its MeshBlockTree numbers the root grid), with primitive and/or conserved
// variables, single or double precision, with or without ghost zones. `hydrobench export --code
// athena++` writes the initial conditions this way (cons, which Athena++'s from_array problem
// generator reads, and prim); the tests write every quirk `hydrobench score` reads.
#pragma once
#include <array>
#include <string>

#include "harness/xdmf.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

struct AthdfLayout {
  std::array<int, 3> blocks{1, 1, 1};  // meshblocks per axis (each must divide the cells)
  bool prim = true, cons = false;      // datasets "prim" (rho, press, vel1-3), "cons" (dens, Etot, mom1-3)
  bool single = false;                 // float32 cell data (Athena++ without -h5double)
  int ghost_zones = 0;                 // Athena++'s ghost_zones=true output: NGHOST cells around each block
  double gamma = 5.0 / 3.0;            // for Etot
};

// Meshblock gids in Athena++'s order: logical locations (b1, b2, b3) of each gid.
std::vector<std::array<int, 3>> athena_block_order(const std::array<int, 3>& blocks);

// `s`: the cells x fastest (the harness's cartesian order). Written atomically; ghost cells hold
// copies of the nearest active cell (periodic and outflow look alike to a reader that drops them).
void write_athdf_blocks(const std::string& path, const Snapshot& s, const XdmfMesh& mesh, long long cycle,
                        const AthdfLayout& layout);

}  // namespace hb
