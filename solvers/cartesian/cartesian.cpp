// Options and registration of the Cartesian solver; the dimension is chosen when init() sees the scene.
#include "solvers/cartesian/cartesian.hpp"

#include "solvers/dimension_dispatch.hpp"
#include "solvers/cartesian/godunov.hpp"

namespace hb {

namespace cartesian {

const OptionTable<Settings>& option_table() {
  static const OptionTable<Settings> t = [] {
    OptionTable<Settings> o;
    o.real("cfl", &Settings::cfl, above(0, 1),
           "Courant number per axis (Athena++'s dt = cfl min dx/(|v|+c)); in 3D the summed Courant "
           "number is also capped at 2 cfl, as the unsplit update needs");
    o.choice("limiter", &Settings::limiter,
             {{"minmod", Limiter::minmod}, {"vanleer", Limiter::van_leer}, {"mc", Limiter::mc}},
             "PLM slope limiter on primitive variables");
    o.choice("riemann", &Settings::riemann,
             {{"hllc", riemann::Kind::hllc}, {"hlle", riemann::Kind::hlle}, {"exact", riemann::Kind::exact}},
             "Riemann solver: HLLC (Toro ch. 10), HLLE, or exact (Toro ch. 4)");
    o.integer("order", &Settings::order, closed(1, 2), "2: second order; 1: first-order Godunov (donor cell)");
    o.choice("integrator", &Settings::integrator,
             {{"vl2", Integrator::vl2}, {"muscl_hancock", Integrator::muscl_hancock}},
             "vl2: predictor-corrector of Stone & Gardiner 2009 (Athena++'s default); "
             "muscl_hancock: one-stage unsplit MUSCL-Hancock");
    o.boolean("hlle_fallback", &Settings::hlle_fallback,
              "HLLE on faces where the HLLC star state is not positive (counted as hlle_fallbacks)");
    o.boolean("positivity_fix", &Settings::positivity_fix,
              "first-order HLLE fluxes on the faces of cells an update leaves with rho or P <= 0 "
              "(first-order flux correction; counted as first_order_fixes)");
    return o;
  }();
  return t;
}

Settings Settings::from(const SolverOptions& o) { return option_table().settings(o); }

}  // namespace cartesian

SolverInfo cartesian_info() {
  SolverInfo info;
  info.name = "cartesian";
  info.description =
      "fixed Cartesian Godunov finite volume (Athena++-like): PLM on primitives, VL2 or MUSCL-Hancock, HLLC";
  info.options = cartesian::option_table().specs();
  info.effects = {"hydro", "gravity.uniform", "scalar", "viscosity", "conduction"};
  info.make = [] {
    return std::make_unique<DimensionDispatch>(
        "cartesian",
        [](const Scene& s, const SolverOptions&) -> std::unique_ptr<Solver> { return cartesian::make_solver(s.dim); });
  };
  return info;
}

}  // namespace hb
