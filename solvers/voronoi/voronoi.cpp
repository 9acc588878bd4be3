// Options and registration of the moving Voronoi mesh solver; the dimension is chosen when init()
// sees the scene.
#include "solvers/voronoi/voronoi.hpp"

#include "solvers/dimension_dispatch.hpp"
#include "solvers/voronoi/moving_mesh.hpp"

namespace hb {

namespace voronoi {

const OptionTable<Settings>& option_table() {
  static const OptionTable<Settings> t = [] {
    OptionTable<Settings> o;
    o.real("cfl", &Settings::cfl, above(0, 1),
           "Courant factor: dt = cfl R / v_signal, R the radius of a sphere (circle) of the cell's volume "
           "(AREPO's CourantFac)");
    o.integer("order", &Settings::order, closed(1, 2),
              "2: least-squares gradients and Pakmor et al. 2016's Runge-Kutta step; 1: first order (piecewise "
              "constant, forward Euler)");
    o.choice("riemann", &Settings::riemann,
             {{"hllc", riemann::Kind::hllc}, {"hlle", riemann::Kind::hlle}, {"exact", riemann::Kind::exact}},
             "Riemann solver in the face frame: HLLC, HLLE, or exact (Toro ch. 4)");
    o.boolean("hlle_fallback", &Settings::hlle_fallback,
              "HLLE on faces where the HLLC star state is not positive (counted as hlle_fallbacks)");
    o.boolean("static", &Settings::static_mesh, "keep the mesh-generating points fixed (a static Voronoi mesh)");
    o.choice("regularize", &Settings::regularize,
             {{"angle", Regularize::angle}, {"distance", Regularize::distance}, {"none", Regularize::none}},
             "mesh regularisation (Springel 2010 §4): drift towards the centroid when the maximum face "
             "angle (AREPO's REGULARIZE_MESH_FACE_ANGLE) or the centroid distance d/R exceeds 0.75 of its "
             "threshold; 1D always uses the distance");
    o.real("max_angle", &Settings::max_angle, above(0, 1e300), "face-angle threshold (AREPO CellMaxAngleFactor)");
    o.real("shaping_factor", &Settings::shaping_factor, above(0, 1e300),
           "centroid-distance threshold eta: d > eta R (Springel 2010 eq. 63)");
    o.real("shaping_speed", &Settings::shaping_speed, closed(0, 10),
           "drift speed in units of max(c, R |curl v|) at full ramp (AREPO CellShapingSpeed)");
    o.choice("shaping_sound_speed", &Settings::shaping_coldest, {{"own", false}, {"coldest", true}},
             "the sound speed the drift speed scales with: own (the cell's, Springel 2010 eq. 39, as AREPO) or "
             "coldest (the least of the cell's and its neighbours': a hot cell is not reshaped through its "
             "colder neighbours faster than they are; sedov 32^3 takes 120 steps instead of 933, docs/voronoi.md)");
    o.boolean("kick", &Settings::kick,
              "mesh velocity includes the half-step pressure acceleration -dt/2 grad P / rho (as AREPO)");
    o.choice(
        "limiter", &Settings::limiter,
        {{"minmax", Limiter::minmax}, {"face", Limiter::face}, {"smooth", Limiter::smooth}, {"none", Limiter::none}},
        "gradient limiter: minmax (Springel 2010 eq. 30: face values within the neighbours' range), "
        "face (the same range imposed on each face value, the gradient unscaled), smooth (Venkatakrishnan 1995), none");
    o.real("smooth_k", &Settings::smooth_k, above(0, 1e300), "K of the smooth limiter's threshold eps^2 = (K h)^3 q^2");
    o.choice("positivity", &Settings::positivity,
             {{"cells", Positivity::cells}, {"step", Positivity::step}, {"none", Positivity::none}},
             "a second-order step leaving rho <= 0 or P <= 0 somewhere is taken again: cells (first-order "
             "fluxes on the faces of those cells only, a posteriori as MOOD, Clain et al. 2011; counted as "
             "first_order_cells), step (the whole step at first order, counted as first_order_retries), "
             "none (the run fails)");
    o.choice("predict_frame", &Settings::predict_frame, {{"lab", PredictFrame::lab}, {"cell", PredictFrame::cell}},
             "pass 2's time prediction: lab (the t^n state at the old centroid plus dt dW/dt, extrapolated "
             "to the new faces, Pakmor et al. 2016) or cell (following the cell, with the velocity "
             "relative to its centroid, extrapolated from the new centroid)");
    o.choice("timestep", &Settings::timestep,
             {{"global", TimeStepping::global}, {"individual", TimeStepping::individual}},
             "global: every cell on the smallest step; individual: power-of-two time bins on an integer timeline "
             "(solvers/common/time_bins.hpp), each face's flux integrated over the smaller of its two cells' steps "
             "and applied to both (mass, momentum and energy conserved exactly), inactive cells' primitives "
             "predicted from their last gradients (Springel 2010 §7; moving_mesh_bins.hpp); the tracer and the "
             "viscous and conductive fluxes go with each face's halves, gravity's source over each cell's step; 3D "
             "blasts need shaping_sound_speed=coldest (docs/voronoi.md)");
    o.boolean("timestep_limiter", &Settings::timestep_limiter,
              "timestep=individual: the limiter (no step above 4x a neighbour's) and the wake-up of a neighbour of a "
              "cell that takes a much smaller step (Saitoh & Makino 2009; Durier & Dalla Vecchia 2012); off only to "
              "measure what they are for");
    o.choice("tick_mesh", &Settings::local_mesh, {{"local", true}, {"full", false}},
             "timestep=individual: the mesh each tick builds: local (the active cells' faces and their "
             "neighbours', certified against the whole point set, tess2d_local.hpp and tess3d_local.hpp; 1D "
             "builds the whole mesh) or full (the whole mesh: in 3D the same faces bit for bit, in 2D to "
             "rounding; slower; for tests)");
    o.integer("mixed_bins", &Settings::mixed_bins, closed(0, 20),
              "test device for time steps on smooth flows: the step limit of a cell in the k-th of mixed_bins + 1 "
              "equal slabs along x is divided by 2^k (global steps take the smallest); 0 = off");
    return o;
  }();
  return t;
}

Settings Settings::from(const SolverOptions& o) { return option_table().settings(o); }

}  // namespace voronoi

SolverInfo voronoi_info() {
  SolverInfo info;
  info.name = "voronoi";
  info.description =
      "moving Voronoi mesh (AREPO-like, CGAL): least-squares gradients, Pakmor 2016 RK2, HLLC in the face frame";
  info.options = voronoi::option_table().specs();
  info.effects = {"hydro", "gravity.uniform", "scalar", "viscosity", "conduction"};
  info.make = [] {
    return std::make_unique<DimensionDispatch>(
        "voronoi",
        [](const Scene& s, const SolverOptions&) -> std::unique_ptr<Solver> { return voronoi::make_solver(s.dim); });
  };
  return info;
}

}  // namespace hb
