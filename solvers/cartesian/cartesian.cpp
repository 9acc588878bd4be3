// Options and registration of the Cartesian solver; the dimension is chosen when init() sees the scene.
#include "solvers/cartesian/cartesian.hpp"

#include "solvers/dimension_dispatch.hpp"
#include "solvers/cartesian/godunov.hpp"

namespace hb {

namespace cartesian {

namespace {

OptionSpec spec(std::string key, OptionSpec::Type type, nlohmann::json def, std::string help) {
  OptionSpec s;
  s.key = std::move(key);
  s.type = type;
  s.default_value = std::move(def);
  s.help = std::move(help);
  return s;
}

}  // namespace

std::vector<OptionSpec> option_specs() {
  using T = OptionSpec::Type;
  std::vector<OptionSpec> o;
  OptionSpec cfl = spec("cfl", T::real, 0.4,
                        "Courant number per axis (Athena++'s dt = cfl min dx/(|v|+c)); in 3D the summed Courant "
                        "number is also capped at 2 cfl, as the unsplit update needs");
  cfl.min = 0;
  cfl.max = 1;
  cfl.min_exclusive = true;
  o.push_back(cfl);
  OptionSpec lim = spec("limiter", T::choice, "vanleer", "PLM slope limiter on primitive variables");
  lim.choices = {"minmod", "vanleer", "mc"};
  o.push_back(lim);
  OptionSpec rs = spec("riemann", T::choice, "hllc", "Riemann solver: HLLC (Toro ch. 10), HLLE, or exact (Toro ch. 4)");
  rs.choices = {"hllc", "hlle", "exact"};
  o.push_back(rs);
  OptionSpec order = spec("order", T::integer, 2, "2: second order; 1: first-order Godunov (donor cell)");
  order.min = 1;
  order.max = 2;
  o.push_back(order);
  OptionSpec integ = spec("integrator", T::choice, "vl2",
                          "vl2: predictor-corrector of Stone & Gardiner 2009 (Athena++'s default); "
                          "muscl_hancock: one-stage unsplit MUSCL-Hancock");
  integ.choices = {"vl2", "muscl_hancock"};
  o.push_back(integ);
  o.push_back(spec("hlle_fallback", T::boolean, true,
                   "HLLE on faces where the HLLC star state is not positive (counted as hlle_fallbacks)"));
  o.push_back(spec("positivity_fix", T::boolean, true,
                   "first-order HLLE fluxes on the faces of cells an update leaves with rho or P <= 0 "
                   "(first-order flux correction; counted as first_order_fixes)"));
  return o;
}

Settings Settings::from(const SolverOptions& o) {
  Settings s;
  s.cfl = o.real("cfl");
  s.limiter = limiter_from_name(o.choice("limiter"));
  s.riemann = riemann::kind_from_name(o.choice("riemann"));
  s.order = o.integer("order");
  s.integrator = o.choice("integrator") == "muscl_hancock" ? Integrator::muscl_hancock : Integrator::vl2;
  s.hlle_fallback = o.boolean("hlle_fallback");
  s.positivity_fix = o.boolean("positivity_fix");
  return s;
}

}  // namespace cartesian

SolverInfo cartesian_info() {
  SolverInfo info;
  info.name = "cartesian";
  info.description =
      "fixed Cartesian Godunov finite volume (Athena++-like): PLM on primitives, VL2 or MUSCL-Hancock, HLLC";
  info.options = cartesian::option_specs();
  info.make = [] {
    return std::make_unique<DimensionDispatch>(
        "cartesian", [](const Scene& s, const SolverOptions&) -> std::unique_ptr<Solver> { return cartesian::make_solver(s.dim); });
  };
  return info;
}

}  // namespace hb
