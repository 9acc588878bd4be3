// Options and registration of `sph`; the dimension is chosen when init() sees the scene.
#include "solvers/sph/sph.hpp"

#include "solvers/dimension_dispatch.hpp"
#include "solvers/sph/settings.hpp"
#include "solvers/sph/sph_solver.hpp"

namespace hb {

namespace sph {

const OptionTable<Settings>& option_table() {
  static const OptionTable<Settings> t = [] {
    OptionTable<Settings> o;
    o.choice("formulation", &Settings::formulation, {{"psph", Formulation::psph}, {"tsph", Formulation::tsph}},
             "psph: pressure-energy SPH (Hopkins 2013 §2.2, H15 appendix F; the thesis' SPH); tsph: "
             "density-entropy SPH (Springel & Hernquist 2002, GADGET-2)");
    o.choice("kernel", &Settings::kernel, kernel_choices(),
             "smoothing kernel (solvers/common/kernels.hpp): cubic spline (thesis eq. 3.35), quintic "
             "spline (thesis eq. 3.36), Wendland C2/C4 with the Dehnen & Aly 2012 correction");
    o.real("neighbours", &Settings::neighbours, closed(0, 1000),
           "effective neighbour number V_d H^d sum W; 0 = the kernel's default (cubic 4/20/32 in 1D/2D/3D "
           "as the thesis; quintic 6/40/64, the thesis uses up to 128 in 3D; Wendland C4 6/60/200)");
    o.real("cfl", &Settings::cfl, above(0, 1),
           "Courant factor C of dt = C H_i / v_sig,i (H the kernel support radius, v_sig,i = max_j c_i + "
           "c_j - 3 min(0, w_ij); Springel 2005 eq. 16); global steps. 0.1 takes as many steps as SWIFT's "
           "SPHENIX on its Gresho set-up; the leapfrog's energy error over gresho to t = 1 grows as about "
           "C^3 (32^2: 2.2e-5 at 0.1, 6.9e-5 at 0.15, 1.6e-4 at 0.2)");
    o.choice("av_switch", &Settings::av_switch,
             {{"cullen_dehnen", ViscositySwitch::cullen_dehnen},
              {"morris_monaghan", ViscositySwitch::morris_monaghan},
              {"none", ViscositySwitch::none}},
             "artificial-viscosity switch: cullen_dehnen (Cullen & Dehnen 2010, from d(div v)/dt), "
             "morris_monaghan (Morris & Monaghan 1997 eq. 12, from -div v), none (alpha = alpha_max "
             "everywhere, GADGET-2's constant viscosity)");
    o.real("alpha_max", &Settings::alpha_max, closed(0, 10),
           "largest viscosity alpha (GADGET-2's constant 1; SPHENIX caps its switch at 2, which here "
           "smears the Sedov shock: 32^3 psph jump 0.85 and radius +4.1% at 2, 0.90 and +2.1% at 1)");
    o.real("alpha_min", &Settings::alpha_min, closed(0, 10),
           "floor of the switched alpha (SPHENIX 0; Morris & Monaghan 0.1)");
    o.real("av_length", &Settings::av_length, closed(0, 10),
           "decay rate l of alpha: tau = H / (2 l v_sig) (Cullen & Dehnen 2010 eq. 13, l = 0.05) or "
           "H / (2 l c) (Morris & Monaghan)");
    o.boolean("balsara", &Settings::balsara, "multiply alpha by the Balsara (1995) shear factor");
    o.real("alpha_conduction", &Settings::alpha_conduction, closed(0, 10),
           "artificial conductivity alpha_u of Price (2008) eq. 28 (psph only; 0 = off; Price's 1)");
    o.real("h_tolerance", &Settings::h_tolerance, closed(1e-12, 0.1),
           "relative tolerance of the smoothing-length Newton solve");
    o.real("wall_layer", &Settings::wall_layer, closed(0, 10),
           "effect gravity.uniform: thickness, in kernel support radii H, of the frozen particle layer that "
           "holds reflective walls along g in hydrostatic balance (H15 §4.8); 2 keeps wall mirror images "
           "out of every sum a free particle sees");
    o.integer("settle", &Settings::settle, closed(0, 100000),
              "sweeps of damped motion at rest that settle a multi-D glass under this solver's own forces "
              "before t = 0 (u or A re-sampled from the IC at each position; then v and u from the IC), "
              "done only for smooth ICs in uniform pressure without gravity (KHI, cold_flow); 0 = off. "
              "The shared glass is no SPH equilibrium: at rest it develops velocity noise of 2-3% of c_s "
              "(docs/sph.md)");
    o.choice(
        "timestep", &Settings::timestep, {{"global", TimeStepping::global}, {"individual", TimeStepping::individual}},
        "global: every particle on the smallest CFL step; individual: power-of-two time bins on an "
        "integer timeline with KDK kicks per bin (Springel 2005, GADGET-2), inactive particles drifted and "
        "predicted, the limiter and wake-up of Saitoh & Makino 2009 (steps within limiter_ratio of a neighbour's); "
        "outputs synchronise (solvers/common/time_bins.hpp); viscosity and conduction enter each pair's "
        "share (exchanged on the pair's step), gravity the rates and the drift, the frozen layer is held");
    o.boolean("timestep_limiter", &Settings::timestep_limiter,
              "timestep=individual: the limiter (no step above limiter_ratio times a neighbour's) and the wake-up of a "
              "neighbour of a particle that takes a much smaller step (Saitoh & Makino 2009; Durier & Dalla "
              "Vecchia 2012); off only to measure what they are for");
    o.integer("limiter_ratio", &Settings::limiter_ratio, closed(2, 8),
              "timestep=individual: the largest ratio of two neighbours' steps the limiter allows (2, 4 or 8; 4 as "
              "SWIFT's). With reactions=gadget2, over sedov_2d 64^2, 2 takes the energy error from 2.0e-3 to 1.7e-3 "
              "and the momentum error from 0.97e-4 to 1.16e-4 of sum m|v| (docs/sph.md)");
    o.choice("reactions", &Settings::reactions, {{"gadget2", Reactions::gadget2}, {"exchanged", Reactions::exchanged}},
             "timestep=individual: gadget2 = an inactive neighbour of an active particle takes no share of their "
             "pair now, only its own force when next active (GADGET-2; momentum and energy conserved to the "
             "time-integration error); exchanged = each pair's impulse over the smaller of its two steps enters "
             "both particles at once, as the meshless schemes' fluxes (momentum conserved to round-off), and "
             "the viscosity switch also reads the signal speeds of the pairs active neighbours evaluated "
             "meanwhile (solvers/sph/sph_exchange.hpp)");
    o.integer("mixed_bins", &Settings::mixed_bins, closed(0, 20),
              "test device for time steps on smooth flows: the step limit of a particle in the k-th of "
              "mixed_bins + 1 equal slabs along x is divided by 2^k (global steps take the smallest); "
              "0 = off");
    o.check([](const Settings& s) {
      if (s.alpha_min > s.alpha_max) throw ConfigError("command line", "opt.alpha_min", "alpha_min <= alpha_max");
      if (!std::has_single_bit(unsigned(s.limiter_ratio)))
        throw ConfigError("command line", "opt.limiter_ratio", "2, 4 or 8");
    });
    return o;
  }();
  return t;
}

Settings Settings::from(const SolverOptions& o) { return option_table().settings(o); }

}  // namespace sph

SolverInfo sph_info() {
  SolverInfo info;
  info.name = "sph";
  info.description =
      "smoothed particle hydrodynamics: pressure-energy PSPH (Hopkins 2013) or density-entropy TSPH (GADGET-2), "
      "grad-h terms, Cullen-Dehnen viscosity with the Balsara limiter, Price conductivity, KDK leapfrog";
  info.options = sph::option_table().specs();
  info.effects = {"hydro", "gravity.uniform", "scalar", "viscosity", "conduction"};
  info.make = [] {
    return std::make_unique<DimensionDispatch>(
        "sph", [](const Scene& s, const SolverOptions& o) { return sph::make_sph(s.dim, sph::Settings::from(o)); });
  };
  return info;
}

}  // namespace hb
