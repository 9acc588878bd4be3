// The fixed-mesh Cartesian Godunov solver ("cartesian"): a second-order, dimensionally unsplit
// finite-volume scheme in 1D, 2D and 3D, Athena++-like (Stone et al. 2008, 2020):
//   - primitive-variable piecewise-linear reconstruction with a minmod, van Leer or MC limiter;
//   - time integration by the van Leer predictor-corrector VL2 of Stone & Gardiner (2009, New Astron.
//     14, 139; Athena++'s default: a donor-cell half step, then a PLM full step), or by the unsplit
//     MUSCL-Hancock scheme (van Leer 1984; Toro 2009 §14.4, predictor in primitive variables);
//     order = 1 gives first-order Godunov (donor cell, one stage);
//   - HLLC (default), HLLE or exact Riemann fluxes (solvers/common/riemann.hpp), with HLLE on faces
//     where the HLLC star state is unphysical (hlle_fallback) and a conservative first-order flux
//     correction on the faces of cells an update leaves with rho or P <= 0 (positivity_fix; both
//     counted in StepStats). What still fails stops the run with a NumericalFailure: no floors;
//   - boundaries per axis from the scene (solvers/common/boundaries.hpp);
//   - dt = cfl / max over cells of max(max_d r_d, sum_d r_d / 2), r_d = (|v_d| + c)/dx_d: Athena++'s
//     per-axis rule, with the summed Courant number also capped at 2 cfl (binding in 3D only). Both
//     integrators are then stable up to cfl = 0.5 in 2D and 3D (1 in 1D); a diagonal sound wave
//     grows at 0.55. With Athena++'s rule alone 3D VL2 goes unstable already at cfl = 0.36.
// The state lives in structure-of-arrays form (one contiguous array per variable, ghost layers of
// two cells) and each sweep works face row by face row with per-thread scratch, so no full-size flux
// array exists: conserved U, a half-step or predicted copy, and the primitives W make up the memory.
// Effects (solvers/effects/effects.hpp, solvers/cartesian/effects.hpp) are built only when the scene
// lists them: gravity.uniform as an unsplit source per stage with hydrostatic wall ghosts, a passive
// scalar advected with the stage's mass fluxes, viscosity and conduction as explicit face fluxes after
// the step (their Delta t <= C Delta x^2 / D joins the CFL step). Hydro-only runs execute none of it.
// This header is the solver's internal interface, for the tests and the benchmark; the harness sees
// only cartesian_info() (cartesian.hpp).
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "solvers/common/limiters.hpp"
#include "solvers/common/riemann.hpp"
#include "solvers/solver.hpp"

namespace hb::cartesian {

enum class Integrator { vl2, muscl_hancock };

struct Settings {
  double cfl = 0.4;
  Limiter limiter = Limiter::van_leer;
  riemann::Kind riemann = riemann::Kind::hllc;
  int order = 2;
  Integrator integrator = Integrator::vl2;
  bool hlle_fallback = true;
  bool positivity_fix = true;
  static Settings from(const SolverOptions& o);
};

// Every option of `cartesian`, bound to the member it sets (solvers/cartesian/cartesian.cpp).
const OptionTable<Settings>& option_table();

class CartesianSolver : public Solver {
 public:
  std::string_view name() const override { return "cartesian"; }
  // As init(), with the cells given (x fastest) instead of built by build_cells(scene).
  virtual void init_cells(const Scene& scene, const Settings& s, const ElementSet& cells) = 0;
  virtual std::array<int, 3> shape() const = 0;
  virtual double next_dt() const = 0;  // the CFL step the next advance() takes (before clipping)
};

// A solver for scene dimension `dim` (1, 2 or 3).
std::unique_ptr<CartesianSolver> make_solver(int dim);

}  // namespace hb::cartesian
