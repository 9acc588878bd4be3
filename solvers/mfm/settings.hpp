// Options of the meshless solvers `mfm` and `mfv` (one implementation, two face motions) and the
// resolved settings the implementation reads. Defaults follow Hopkins (2015, "H15") and GIZMO's
// public defaults where the thesis (Kimmig 2018) is silent; each is stated in its help text.
#pragma once
#include <string>
#include <vector>

#include "solvers/common/kernels.hpp"
#include "solvers/common/riemann.hpp"
#include "solvers/common/time_bins.hpp"
#include "solvers/options.hpp"

namespace hb::mfm {

enum class FaceMotion { mfm, mfv };  // MFM: Lagrangian faces, no mass flux; MFV: mass fluxes
enum class SlopeLimiter { pairwise, gradient, none };
enum class Quadrature { midpoint, h_weighted };
enum class Masses { matched, equal };

struct Settings {
  FaceMotion motion = FaceMotion::mfm;
  KernelKind kernel = KernelKind::cubic;
  double neighbours = 0;  // 0: default_neighbours(kernel, dim)
  double cfl = 0.3;
  SlopeLimiter limiter = SlopeLimiter::pairwise;
  riemann::Kind riemann = riemann::Kind::hllc;
  int order = 2;
  bool entropy_switch = true;
  Quadrature quadrature = Quadrature::midpoint;
  Masses masses = Masses::matched;
  double h_tolerance = 1e-4;
  int pair_storage = -1;  // -1 auto (1D/2D store pair fluxes, 3D recomputes), 0 off, 1 on
  TimeStepping timestep = TimeStepping::global;
  bool timestep_limiter = true;  // individual steps: the limiter and wake-up (off only to show they matter)
  int mixed_bins = 0;  // test device: the step limit divided by 2^k in the k-th of mixed_bins + 1 slabs along x

  static Settings from(const SolverOptions& o, FaceMotion motion);
};

// Every option of `mfm` or `mfv`, bound to the member it sets (solvers/mfm/mfm.cpp).
const OptionTable<Settings>& option_table(FaceMotion motion);

}  // namespace hb::mfm
