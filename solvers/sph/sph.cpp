// Options and registration of `sph`; the dimension is chosen when init() sees the scene.
#include "solvers/sph/sph.hpp"

#include "solvers/dimension_dispatch.hpp"
#include "solvers/sph/settings.hpp"
#include "solvers/sph/sph_solver.hpp"

namespace hb {

namespace sph {

namespace {

OptionSpec spec(std::string key, OptionSpec::Type type, nlohmann::json def, std::string help, double lo = -1e300,
                double hi = 1e300) {
  OptionSpec s;
  s.key = std::move(key);
  s.type = type;
  s.default_value = std::move(def);
  s.help = std::move(help);
  s.min = lo;
  s.max = hi;
  return s;
}

}  // namespace

std::vector<OptionSpec> option_specs() {
  using T = OptionSpec::Type;
  std::vector<OptionSpec> o;
  OptionSpec f = spec("formulation", T::choice, "psph",
                      "psph: pressure-energy SPH (Hopkins 2013 §2.2, H15 appendix F; the thesis' SPH); tsph: "
                      "density-entropy SPH (Springel & Hernquist 2002, GADGET-2)");
  f.choices = {"psph", "tsph"};
  o.push_back(f);
  OptionSpec k = spec("kernel", T::choice, "cubic",
                      "smoothing kernel (solvers/common/kernels.hpp): cubic spline (thesis eq. 3.35), quintic "
                      "spline (thesis eq. 3.36), Wendland C2/C4 with the Dehnen & Aly 2012 correction");
  k.choices = {"cubic", "quintic", "wendland_c2", "wendland_c4"};
  o.push_back(k);
  o.push_back(spec("neighbours", T::real, 0,
                   "effective neighbour number V_d H^d sum W; 0 = the kernel's default (cubic 4/20/32 in 1D/2D/3D "
                   "as the thesis; quintic 6/40/64, the thesis uses up to 128 in 3D; Wendland C4 6/60/200)",
                   0, 1000));
  OptionSpec cfl = spec("cfl", T::real, 0.1,
                        "Courant factor C of dt = C H_i / v_sig,i (H the kernel support radius, v_sig,i = max_j c_i + "
                        "c_j - 3 min(0, w_ij); Springel 2005 eq. 16); global steps. 0.1 takes as many steps as SWIFT's "
                        "SPHENIX on its Gresho set-up; the leapfrog's energy error over gresho to t = 1 grows as about "
                        "C^3 (32^2: 2.2e-5 at 0.1, 6.9e-5 at 0.15, 1.6e-4 at 0.2)",
                        0, 1);
  cfl.min_exclusive = true;
  o.push_back(cfl);
  OptionSpec sw = spec("av_switch", T::choice, "cullen_dehnen",
                       "artificial-viscosity switch: cullen_dehnen (Cullen & Dehnen 2010, from d(div v)/dt), "
                       "morris_monaghan (Morris & Monaghan 1997 eq. 12, from -div v), none (alpha = alpha_max "
                       "everywhere, GADGET-2's constant viscosity)");
  sw.choices = {"cullen_dehnen", "morris_monaghan", "none"};
  o.push_back(sw);
  o.push_back(spec("alpha_max", T::real, 1.0,
                   "largest viscosity alpha (GADGET-2's constant 1; SPHENIX caps its switch at 2, which here "
                   "smears the Sedov shock: 32^3 psph jump 0.85 and radius +4.1% at 2, 0.90 and +2.1% at 1)",
                   0, 10));
  o.push_back(spec("alpha_min", T::real, 0.0, "floor of the switched alpha (SPHENIX 0; Morris & Monaghan 0.1)", 0, 10));
  o.push_back(spec("av_length", T::real, 0.05,
                   "decay rate l of alpha: tau = H / (2 l v_sig) (Cullen & Dehnen 2010 eq. 13, l = 0.05) or "
                   "H / (2 l c) (Morris & Monaghan)",
                   0, 10));
  o.push_back(spec("balsara", T::boolean, true, "multiply alpha by the Balsara (1995) shear factor"));
  o.push_back(spec("alpha_conduction", T::real, 1.0,
                   "artificial conductivity alpha_u of Price (2008) eq. 28 (psph only; 0 = off; Price's 1)", 0, 10));
  OptionSpec tol = spec("h_tolerance", T::real, 1e-4, "relative tolerance of the smoothing-length Newton solve",
                        1e-12, 0.1);
  o.push_back(tol);
  o.push_back(spec("wall_layer", T::real, 2.0,
                   "effect gravity.uniform: thickness, in kernel support radii H, of the frozen particle layer that "
                   "holds reflective walls along g in hydrostatic balance (H15 §4.8); 2 keeps wall mirror images "
                   "out of every sum a free particle sees",
                   0, 10));
  OptionSpec st = spec("settle", T::integer, 300,
                       "sweeps of damped motion at rest that settle a multi-D glass under this solver's own forces "
                       "before t = 0 (u or A re-sampled from the IC at each position; then v and u from the IC), "
                       "done only for smooth ICs in uniform pressure without gravity (KHI, cold_flow); 0 = off. "
                       "The shared glass is no SPH equilibrium: at rest it develops velocity noise of 2-3% of c_s "
                       "(docs/sph.md)",
                       0, 100000);
  o.push_back(st);
  return o;
}

Settings Settings::from(const SolverOptions& o) {
  Settings s;
  s.formulation = o.choice("formulation") == "tsph" ? Formulation::tsph : Formulation::psph;
  s.kernel = kernel_from_name(o.choice("kernel"));
  s.neighbours = o.real("neighbours");
  s.cfl = o.real("cfl");
  const std::string sw = o.choice("av_switch");
  s.av_switch = sw == "none" ? ViscositySwitch::none
                : sw == "morris_monaghan" ? ViscositySwitch::morris_monaghan
                                          : ViscositySwitch::cullen_dehnen;
  s.alpha_max = o.real("alpha_max");
  s.alpha_min = o.real("alpha_min");
  s.av_length = o.real("av_length");
  s.balsara = o.boolean("balsara");
  s.alpha_conduction = o.real("alpha_conduction");
  s.h_tolerance = o.real("h_tolerance");
  s.wall_layer = o.real("wall_layer");
  s.settle = o.integer("settle");
  if (s.alpha_min > s.alpha_max) throw ConfigError("command line", "opt.alpha_min", "alpha_min <= alpha_max");
  return s;
}

}  // namespace sph

SolverInfo sph_info() {
  SolverInfo info;
  info.name = "sph";
  info.description =
      "smoothed particle hydrodynamics: pressure-energy PSPH (Hopkins 2013) or density-entropy TSPH (GADGET-2), "
      "grad-h terms, Cullen-Dehnen viscosity with the Balsara limiter, Price conductivity, KDK leapfrog";
  info.options = sph::option_specs();
  info.make = [] {
    return std::make_unique<DimensionDispatch>("sph", [](const Scene& s, const SolverOptions& o) {
      return sph::make_sph(s.dim, sph::Settings::from(o));
    });
  };
  return info;
}

}  // namespace hb
