// Options and registration of `mfm` and `mfv`; the dimension is chosen when init() sees the scene.
#include "solvers/mfm/mfm.hpp"

#include "solvers/dimension_dispatch.hpp"
#include "solvers/mfm/meshless.hpp"
#include "solvers/mfm/settings.hpp"

namespace hb {

namespace mfm {

namespace {

OptionTable<Settings> make_table(FaceMotion motion) {
  Settings defaults;
  defaults.motion = motion;
  OptionTable<Settings> o(defaults);
  o.choice("kernel", &Settings::kernel, kernel_choices(),
           "smoothing kernel (solvers/common/kernels.hpp): cubic spline (thesis, GIZMO default), "
           "quintic spline (H15 eq. 4), Wendland C2/C4 with the Dehnen & Aly 2012 correction");
  o.real("neighbours", &Settings::neighbours, closed(0, 1000),
         "effective neighbour number V_d H^d sum W; 0 = the kernel's default (cubic 4/20/32 in "
         "1D/2D/3D: thesis and GIZMO; quintic 6/40/64; Wendland C2 5/40/100, C4 6/60/200)");
  o.real("cfl", &Settings::cfl, above(0, 1),
         "Courant factor C of dt = C H_i / v_sig,i (thesis eqs. 3.17-3.18, H = kernel support "
         "radius, v_sig = max_j c_i + c_j - min(0, v_ij . x_ij / r_ij)); global steps");
  o.choice("limiter", &Settings::limiter,
           {{"pairwise", SlopeLimiter::pairwise}, {"gradient", SlopeLimiter::gradient}, {"none", SlopeLimiter::none}},
           "slope limiting: pairwise = per-particle gradient limiter + H15 appendix B pairwise "
           "limiter (GIZMO's scheme); gradient = per-particle limiter only; none = unlimited");
  o.choice("riemann", &Settings::riemann, {{"hllc", riemann::Kind::hllc}, {"exact", riemann::Kind::exact}},
           "Riemann solver at the faces: HLLC (Toro ch. 10) with the exact solver (Toro ch. 4) "
           "where the HLLC star state is unphysical, or the exact solver everywhere");
  o.integer("order", &Settings::order, closed(1, 2),
            "2: least-squares gradients, limited linear reconstruction and MUSCL-Hancock "
            "half-step prediction; 1: first order (centre values at the faces)");
  o.boolean("entropy_switch", &Settings::entropy_switch,
            "energy-entropy (dual energy) switch of H15 §2.5: where the thermal energy from the total "
            "energy is below 1% of the local kinetic energy and the flow is not shocked, take it from "
            "adiabatic evolution instead (counted as entropy_switch_uses)");
  o.choice("quadrature", &Settings::quadrature,
           {{"midpoint", Quadrature::midpoint}, {"h_weighted", Quadrature::h_weighted}},
           "face point x_ij: midpoint (GIZMO's current choice) or x_i + h_i/(h_i+h_j)(x_j-x_i) "
           "(H15 §2.3)");
  o.choice("masses", &Settings::masses, {{"matched", Masses::matched}, {"equal", Masses::equal}},
           motion == FaceMotion::mfm
               ? "initial particle masses: matched = m_i = rho(x_i) V_i with the kernel volume V_i "
                 "where the initial density is smooth over the kernel (an equal-mass glass differs "
                 "by its ~0.1% volume noise), equal masses elsewhere; equal = as built"
               : "initial particle masses: matched = rho(x_i) V_i where the IC is smooth over the "
                 "kernel; equal = as built");
  o.real("h_tolerance", &Settings::h_tolerance, closed(1e-12, 0.1),
         "relative tolerance of the smoothing-length Newton solve");
  o.choice("pair_fluxes", &Settings::pair_storage, {{"auto", -1}, {"stored", 1}, {"recomputed", 0}},
           "stored: each pair's flux computed once and kept for both particles (more memory); "
           "recomputed: computed identically from both sides; auto: stored in 1D/2D, recomputed "
           "in 3D (keeps 3D under 1 KiB per particle). Both give bit-identical results. With "
           "timestep=individual it chooses for an interval's first tick (every particle active): stored "
           "and auto evaluate each pair once, keeping only the pairs across the threads' blocks of "
           "particles (none with one thread; auto evaluates from both sides instead beyond 1 GiB of "
           "them); the two ways agree (bit for bit but for a particle's pairs with its own periodic "
           "images)");
  o.choice("timestep", &Settings::timestep,
           {{"global", TimeStepping::global}, {"individual", TimeStepping::individual}},
           "global: every particle on the smallest CFL step; individual: power-of-two time bins on an integer "
           "timeline (solvers/common/time_bins.hpp), each pair's flux computed once at the smaller of its two "
           "steps and applied to both (mass, momentum and energy conserved exactly), inactive particles' "
           "primitives predicted from their last gradients, the limiter and wake-up of Saitoh & Makino 2009; "
           "outputs synchronise; viscosity and conduction go with each pair's hydro flux, and the diffusion limit "
           "into each particle's step, MFV's scalar with each pair's mass amount, gravity's kick at each step's "
           "close with the drift in free fall");
  o.boolean("timestep_limiter", &Settings::timestep_limiter,
            "timestep=individual: the limiter (no step above 4x a neighbour's) and the wake-up of a neighbour of "
            "a particle that takes a much smaller step (Saitoh & Makino 2009; Durier & Dalla Vecchia 2012); off "
            "only to measure what they are for");
  o.integer("mixed_bins", &Settings::mixed_bins, closed(0, 20),
            "test device for time steps on smooth flows: the step limit of a particle in the k-th of "
            "mixed_bins + 1 equal slabs along x is divided by 2^k (global steps take the smallest); 0 = off");
  return o;
}

}  // namespace

const OptionTable<Settings>& option_table(FaceMotion motion) {
  static const OptionTable<Settings> mfm = make_table(FaceMotion::mfm), mfv = make_table(FaceMotion::mfv);
  return motion == FaceMotion::mfm ? mfm : mfv;
}

Settings Settings::from(const SolverOptions& o, FaceMotion motion) { return option_table(motion).settings(o); }

}  // namespace mfm

SolverInfo mfm_info() {
  SolverInfo info;
  info.name = "mfm";
  info.description =
      "meshless finite mass (Hopkins 2015): kernel volume partition, least-squares gradients, pairwise-limited "
      "MUSCL-Hancock, HLLC at Lagrangian faces (no mass flux)";
  info.options = mfm::option_table(mfm::FaceMotion::mfm).specs();
  info.effects = {"hydro", "gravity.uniform", "scalar", "viscosity", "conduction"};
  info.make = [] {
    return std::make_unique<DimensionDispatch>("mfm", [](const Scene& s, const SolverOptions& o) {
      return mfm::make_meshless(s.dim, mfm::Settings::from(o, mfm::FaceMotion::mfm));
    });
  };
  return info;
}

SolverInfo mfv_info() {
  SolverInfo info;
  info.name = "mfv";
  info.description =
      "meshless finite volume (Hopkins 2015): as mfm, but faces move with the interpolated particle velocity and "
      "HLLC mass fluxes change the particle masses";
  info.options = mfm::option_table(mfm::FaceMotion::mfv).specs();
  info.effects = {"hydro", "gravity.uniform", "scalar", "viscosity", "conduction"};
  info.make = [] {
    return std::make_unique<DimensionDispatch>("mfv", [](const Scene& s, const SolverOptions& o) {
      return mfm::make_meshless(s.dim, mfm::Settings::from(o, mfm::FaceMotion::mfv));
    });
  };
  return info;
}

}  // namespace hb
