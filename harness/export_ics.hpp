// `hydrobench export SCENE --code swift|gizmo|athena++`: a scene's initial conditions exactly as
// the harness's own solvers start from them (the same glass or lattice, masses and smoothing
// lengths as sph/mfm/mfv; the cartesian solver's cell averages), in the format another code reads,
// with that code's parameter file (box, boundaries, gamma, end and output times) and the
// compile-time settings it needs (docs/external.md):
//   swift     DIR/ics.hdf5 (Header: BoxSize, Dimension, NumPart_ThisFile/Total/Total_HighWord,
//             Flag_Entropy_ICs = 0; PartType0: Coordinates, Velocities, Masses, InternalEnergy,
//             SmoothingLength as SWIFT's h = H / kernel_gamma, ParticleIDs; Units), DIR/params.yml,
//             DIR/output_times.txt, DIR/configure.txt
//   gizmo     DIR/ics.hdf5 (GADGET layout: scalar BoxSize = the largest side, no Dimension;
//             SmoothingLength = the support radius H), DIR/params.txt, DIR/output_times.txt,
//             DIR/Config.sh (HYDRO_MESHLESS_FINITE_MASS or _VOLUME, BOX_SPATIAL_DIMENSION,
//             EOS_GAMMA, BOX_PERIODIC, BOX_LONG_X/Y/Z, SELFGRAVITY_OFF, OUTPUT_IN_DOUBLEPRECISION)
//   athena++  DIR/ics.athdf ("cons" as from_array reads it, [variable][meshblock][k][j][i], one
//             meshblock or --meshblocks B1,B2,B3 in gid order, and "prim"), DIR/athinput.SCENE (<problem> input_filename, dataset_cons,
//             index_dens/etot/mom1..3, dataset_b1..b3), DIR/configure.txt
// Particle coordinates are written relative to the box's lower corner (SWIFT and GIZMO take [0, L));
// `hydrobench score` adds the scene's corner back. DIR/export.json records what was exported.
// A boundary the code cannot express is refused (exit 2, naming code and boundary): SWIFT and GIZMO
// have no walls or open sides in these scenes' sense (periodic boxes only); Athena++'s inflow needs
// user code.
#pragma once
#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "problems/scene.hpp"
#include "solvers/options.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

// The scene and the state a harness solver starts from (its t = 0 view).
struct HarnessStart {
  Scene scene;
  std::string solver;
  SolverOptions options;
  Snapshot snap;
};
HarnessStart harness_start(const std::string& scene, const std::string& tier, int n,
                           const std::vector<std::string>& sets, const std::string& solver,
                           const std::vector<std::string>& opts);

struct ExportRequest {
  std::string scene, code, solver, tier = "quick", out;
  int n = 0;
  std::vector<std::string> sets, opts;
  std::array<int, 3> meshblocks{1, 1, 1};  // athena++: meshblocks per axis (the IC's and the athinput's)
};

// Writes the files above into req.out (created; files of the same names replaced atomically);
// prints what it wrote and the configure line. Throws ConfigError (exit 2) before writing anything.
void export_scene(const ExportRequest& req, std::ostream& log);

int export_cli(const std::vector<std::string>& args);

}  // namespace hb
