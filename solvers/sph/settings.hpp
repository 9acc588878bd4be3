// Options of the `sph` solver and the resolved settings the implementation reads. Two formulations
// share one implementation (solvers/sph/sph_solver.cpp):
//   psph: pressure-energy SPH (Hopkins 2013, MNRAS 428, 2840, §2.2 "pressure-energy"; H15 appendix F),
//   tsph: density-entropy SPH (Springel & Hernquist 2002, MNRAS 333, 649; GADGET-2, Springel 2005).
// Defaults follow the thesis (Kimmig 2018 §3.6.2: cubic kernel, 32 neighbours in 3D) and, where it is
// silent, SPHENIX (Borrow et al. 2022) and GADGET-2; each option's help text names its source.
#pragma once
#include <vector>

#include "solvers/common/kernels.hpp"
#include "solvers/common/time_bins.hpp"
#include "solvers/options.hpp"

namespace hb::sph {

enum class Formulation { psph, tsph };
enum class ViscositySwitch { cullen_dehnen, morris_monaghan, none };

struct Settings {
  Formulation formulation = Formulation::psph;
  KernelKind kernel = KernelKind::cubic;
  double neighbours = 0;  // 0: default_neighbours(kernel, dim)
  double cfl = 0.1;
  ViscositySwitch av_switch = ViscositySwitch::cullen_dehnen;
  double alpha_max = 1.0, alpha_min = 0.0, av_length = 0.05;
  bool balsara = true;
  double alpha_conduction = 1.0;  // PSPH only (Price 2008); 0 switches it off
  double h_tolerance = 1e-4;
  double wall_layer = 2.0;  // effect gravity.uniform: frozen wall layer thickness in support radii H
  int settle = 300;         // relaxation sweeps of a multi-D glass in uniform pressure (sph_solver.cpp settle)
  TimeStepping timestep = TimeStepping::global;
  bool timestep_limiter = true;
  int mixed_bins = 0;  // test device: the step limit divided by 2^k in the k-th of mixed_bins + 1 slabs along x  // individual steps: the limiter and wake-up (off only to show they matter)

  static Settings from(const SolverOptions& o);
};

// Every option of `sph`, bound to the member it sets (solvers/sph/sph.cpp).
const OptionTable<Settings>& option_table();

}  // namespace hb::sph
