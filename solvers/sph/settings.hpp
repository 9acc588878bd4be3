// Options of the `sph` solver and the resolved settings the implementation reads. Two formulations
// share one implementation (solvers/sph/sph_solver.cpp):
//   psph: pressure-energy SPH (Hopkins 2013, MNRAS 428, 2840, §2.2 "pressure-energy"; H15 appendix F),
//   tsph: density-entropy SPH (Springel & Hernquist 2002, MNRAS 333, 649; GADGET-2, Springel 2005).
// Defaults follow the thesis (Kimmig 2018 §3.6.2: cubic kernel, 32 neighbours in 3D) and, where it is
// silent, SPHENIX (Borrow et al. 2022) and GADGET-2; each option's help text names its source.
#pragma once
#include <bit>
#include <vector>

#include "solvers/common/kernels.hpp"
#include "solvers/common/time_bins.hpp"
#include "solvers/options.hpp"

namespace hb::sph {

enum class Formulation { psph, tsph };
enum class ViscositySwitch { cullen_dehnen, morris_monaghan, none };
// Individual steps: what an inactive partner receives from an active particle's pairs.
enum class Reactions { gadget2, exchanged };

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
  bool timestep_limiter = true;  // individual steps: the limiter and wake-up (off only to show they matter)
  // individual steps: the largest ratio of two neighbours' steps, 4 as SWIFT's (and the meshless and mesh
  // families' here). With reactions=gadget2, measured over sedov_2d 64^2 (docs/sph.md): 4 keeps momentum
  // within 0.97e-4 of sum m|v| and misses issue 22's energy bound (2.008e-3 against 2e-3); 2 meets the
  // energy bound (1.739e-3) and misses the momentum bound (1.16e-4). The default reactions=exchanged
  // conserves momentum to round-off and meets the energy bound at 4 (6.71e-4; 7.04e-4 before its
  // viscosity switch read the neighbours' signal speeds, sph_forces.hpp).
  int limiter_ratio = 4;
  int limiter_bins() const { return std::countr_zero(unsigned(limiter_ratio)); }  // as a difference of bins
  // individual steps: gadget2 = nothing (it takes its own force when it is next active, GADGET-2);
  // exchanged = each pair's impulse at the smaller of the two steps, into both particles (sph_exchange.hpp)
  Reactions reactions = Reactions::exchanged;
  int mixed_bins = 0;  // test device: the step limit divided by 2^k in the k-th of mixed_bins + 1 slabs along x

  static Settings from(const SolverOptions& o);
};

// Every option of `sph`, bound to the member it sets (solvers/sph/sph.cpp).
const OptionTable<Settings>& option_table();

}  // namespace hb::sph
