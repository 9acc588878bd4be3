// The moving-mesh solver's class (AREPO-like): its state (conserved quantities per cell, generators, the mesh),
// settings and the images of cells across walls. Part of the one translation unit moving_mesh.cpp, which includes it
// once, in its order: the rooms of a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one
// unit.
#pragma once
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <ctime>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "problems/ic_builders.hpp"
#include "problems/vocabulary/errors.hpp"
#include "solvers/effects/effects.hpp"
#include "solvers/voronoi/moving_mesh.hpp"
#include "solvers/cpu_clock.hpp"

namespace hb::voronoi {
namespace {

double cpu_seconds() { return process_cpu_seconds(); }

inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// The far side of a face entry: the image of a real cell under x -> R x + shift (R = diag(+-1)).
struct Image {
  unsigned reflect = 0, flip = 0;
  Vec3 shift{0, 0, 0};
  const Primitive* inflow = nullptr;
  Vec3 apply(const Vec3& x) const {
    Vec3 y;
    for (int k = 0; k < 3; ++k) y[k] = ((reflect >> k) & 1u ? -x[k] : x[k]) + shift[k];
    return y;
  }
  // The source cell's frame: R (x - shift).
  Vec3 to_source(const Vec3& x) const {
    Vec3 y;
    for (int k = 0; k < 3; ++k) {
      const double d = x[k] - shift[k];
      y[k] = (reflect >> k) & 1u ? -d : d;
    }
    return y;
  }
  Vec3 rotate(const Vec3& d) const {
    Vec3 y = d;
    for (int k = 0; k < 3; ++k)
      if ((reflect >> k) & 1u) y[k] = -d[k];
    return y;
  }
  Vec3 flip_velocity(const Vec3& v) const {
    Vec3 y = v;
    for (int k = 0; k < 3; ++k)
      if ((flip >> k) & 1u) y[k] = -v[k];
    return y;
  }
};

inline Image image_of(const Mesh& m, const Face& f, int side);

// The far side of a cell's face entry e (mesh.hpp's 2 f + side): the neighbour cell, its image, and
// the face normal seen from the cell.
struct Across {
  int j;
  Image im;
  Vec3 nrm;
};
inline Across across(const Mesh& m, int e) {
  const int code = m.cell_faces[e];
  const Face& f = m.faces[code >> 1];
  const int side = code & 1;
  return {side ? f.a : f.b, image_of(m, f, side), side ? -1.0 * f.normal : f.normal};
}

inline Image image_of(const Mesh& m, const Face& f, int side) {
  const GhostTransform& T = m.transforms[f.t];
  Image im;
  if (side == 0) {
    im.reflect = T.reflect;
    im.flip = T.flip;
    im.shift = T.shift;
    im.inflow = T.inflow ? &T.inflow_state : nullptr;
  } else {
    im.shift = -1.0 * T.shift;  // two-sided faces are translations
  }
  return im;
}

// x as a float no further from zero than x (a limiter bound stored this way never widens the range).
// Where rounding went outward, the float one step nearer zero: its bit pattern minus one (IEEE
// magnitudes are ordered as their bits; 0 never rounds outward, inf steps to the largest float), the
// same value as std::nextafter(f, 0.f). Without the libm call and the branch, taken for half the
// values at random: 10 per cell and gradient pass, this was 0.4 of 0.7 CPU s of the gradients of 300
// gresho_g53 128^2 steps.
inline float bound_float(double x) {
  const float f = float(x);
  const std::uint32_t outward = std::abs(double(f)) > std::abs(x);
  return std::bit_cast<float>(std::bit_cast<std::uint32_t>(f) - outward);
}

template <int Dim>
double cell_radius(double V) {
  if constexpr (Dim == 1)
    return 0.5 * V;
  else if constexpr (Dim == 2)
    return std::sqrt(V / M_PI);
  else
    return std::cbrt(3 * V / (4 * M_PI));
}

struct Prim {
  double rho;
  Vec3 v;
  double P;
};

template <int Dim>
class Voronoi final : public MovingMeshSolver {
 public:
  static constexpr int NT = Dim - 1;
  static constexpr int NV = Dim + 2;  // rho, v_0..v_{Dim-1}, P

  void init(const Scene& scene, const SolverOptions& opts) override {
    init_elements(scene, Settings::from(opts), build_mesh_points(scene));
  }
  void init_elements(const Scene& scene, const Settings& s, const ElementSet& cells) override;
  double advance(double t_stop) override;
  double time() const override { return t_; }
  Snapshot view() const override;
  StepStats stats() const override;
  void save(Checkpoint& c) const override;
  void load(const Checkpoint& c) override;
  const Mesh& mesh() const override { return mesh_; }
  const std::vector<Vec3>& generators() const override { return r_; }
  double next_dt() override {
    prepare_step(std::numeric_limits<double>::infinity(), set_.order);
    return dt_;
  }

 private:
  void resize(int n);
  void rebuild_mesh();
  void primitives_and_check();
  [[noreturn]] void fail(int i, const std::string& q, double val) const;
  // Least-squares gradients and limiter bounds of `cells` (all when null), the cells' centroids given.
  void gradients(const std::vector<std::uint32_t>* cells, const std::vector<Vec3>& centroid);
  void wall_density_scales(const std::vector<std::uint32_t>* cells, const std::vector<Vec3>& centroid);
  void prepare_step(double t_stop, int order);  // gradients, mesh velocities, dt_
  struct OpenFrame {                            // open_wall_frame's field u_open = u_lo + u_du (x - lo) / L
    bool open = false;
    Vec3 u_lo{0, 0, 0}, u_du{0, 0, 0};
  };
  double signal_dt(int i) const;
  double mesh_velocity(int i, int order, double dt0, const OpenFrame& fr, Vec3& w_out, std::int64_t& reg) const;
  Vec3 kicked(int i, int order, double dt, const Vec3& w0) const;
  void take_step(double t_stop, int order);
  void face_fluxes(const std::vector<double>& rho0, const std::vector<Vec3>& v0, const std::vector<double>& P0,
                   bool extrapolate, double weight, bool first);
  void face_flux_range(int f0, int f1, const std::vector<double>& rho0, const std::vector<Vec3>& v0,
                       const std::vector<double>& P0, bool extrapolate, std::int64_t& hlle, std::int64_t& recon);
  void face_fluxes_by_block(const std::vector<double>& rho0, const std::vector<Vec3>& v0, const std::vector<double>& P0,
                            bool extrapolate, double weight, bool first, std::int64_t& hlle, std::int64_t& recon,
                            double& t_scalar);
  void face_fluxes_by_cell(const std::vector<double>& rho0, const std::vector<Vec3>& v0, const std::vector<double>& P0,
                           bool extrapolate, double weight, bool first, std::int64_t& hlle, std::int64_t& recon,
                           double& t_scalar);
  // One face's fluxes times its area, from a to b (lab frame); lo: first order (the t^n states).
  struct FaceFlux {
    double m = 0, e = 0;
    Vec3 p{0, 0, 0};
  };
  [[gnu::always_inline]] inline Prim reconstruct(int c, const Vec3& x, const std::vector<double>& rho,
                                                 const std::vector<Vec3>& vel, const std::vector<double>& P,
                                                 bool extrapolate, bool lo, std::int64_t& recon) const;
  [[gnu::always_inline]] inline FaceFlux face_flux(const Face& f, const std::vector<double>& rho0,
                                                   const std::vector<Vec3>& v0, const std::vector<double>& P0,
                                                   bool extrapolate, bool lo, std::int64_t& hlle,
                                                   std::int64_t& recon) const;
  std::vector<int> failing_cells() const;
  bool repair_failed_update(const NumericalFailure& e);
  void repair_second_pass(const std::vector<int>& fresh);
  void predict(bool comoving);
  // Cell i's state (rho, v, P) predicted by dt with its gradients in the frame moving with velocity
  // v - u (predict); false, with the state unchanged, where the prediction is not positive.
  bool predict_cell(int i, double dt, double rho, const Vec3& v, double P, const Vec3& u, double& r_out, Vec3& v_out,
                    double& p_out) const;
  bool open_wall_frame(Vec3& u_lo, Vec3& u_du) const;
  Vec3 wall_velocity(int i) const;  // a wall cell's velocity as open_wall_frame reads it
  int dt_limiting_cell() const;
  void wrap(Vec3& x) const;

  Settings set_;
  Scene scene_;
  double gamma_ = 5.0 / 3.0;
  std::unique_ptr<Tessellator> tess_;
  Mesh mesh_;
  int n_ = 0;
  std::vector<Vec3> r_, w_, origin_;
  std::vector<double> qm_, qe_;
  std::vector<Vec3> qp_;
  std::vector<double> rho_, P_, cs_;
  std::vector<Vec3> v_;
  std::vector<Vec3> grho_, gP_;
  std::array<std::vector<Vec3>, 3> gv_;
  // Face limiter and predictor bounds: the allowed range of face values minus the cell value. Floats,
  // rounded towards zero (bound_float), so the stored range lies inside the true one: the limiter
  // stays monotone (no new extrema), just stricter by at most 6e-8 of the range; 40 bytes a cell saved.
  std::vector<std::array<float, 5>> blo_, bhi_;
  std::vector<double> rho1_, P1_;
  std::vector<Vec3> v1_;
  std::vector<double> dm_, de_;  // summed A F of the passes (per cell)
  std::vector<Vec3> dp_;
  std::vector<double> fm_, fe_;            // per face of the block being summed (face_fluxes), times area
  std::vector<double> keep_qm_, keep_qe_;  // the state at t^n, for a first-order retry
  std::vector<Vec3> keep_qp_, keep_r_;
  Mesh keep_mesh_;          // 1D, 2D: the mesh of t^n, for a retried step (valid while mesh_kept_)
  bool mesh_kept_ = false;  // this step's rebuild swapped the t^n mesh into keep_mesh_
  std::vector<Vec3> fp_;
  double t_ = 0, dt_ = 0, dt_floor_ = 0;
  bool dt_last_ = false;
  std::int64_t steps_ = 0, updates_ = 0, hlle_fallbacks_ = 0, recon_fallbacks_ = 0, predictor_fallbacks_ = 0,
               regularised_ = 0, first_order_retries_ = 0, first_order_cells_ = 0, cell_retries_ = 0,
               pass2_repairs_ = 0;
  // Cells whose faces the step being repaired or retried takes at first order (advance(),
  // positivity=cells).
  bool lo_order_ = false;
  std::vector<char> lo_cell_;
  bool final_check_ = false;  // take_step is checking the updated state of t^{n+1}
  double sec_tess_ = 0, sec_grad_ = 0, sec_flux_ = 0, sec_other_ = 0;

  // gravity.uniform (solvers/effects/effects.hpp), built only when the scene lists it. The source
  // (m g, g . p) enters each pass with that pass's weight and state (U^n, then the predicted state at
  // t^{n+1}, whose velocity prediction includes g dt), so a free fall is exact. Reflective walls are
  // well balanced through their mirror images: in the gradient estimate a mirrored cell's density and
  // pressure are continued by its local hydrostatic state instead of copied, so a wall cell sees the
  // weight of the gas beyond its face and its face pressure (extrapolated with that gradient, mirrored
  // on the other side) balances its weight (as the Cartesian hydrostatic ghosts, cartesian/effects.hpp,
  // after the local equilibrium reconstruction of Käppeli & Mishra 2014, JCP 259, 199): with
  // lambda_j = grad ln rho of cell j from its real neighbours only (least squares, wall_dlnrho_) and
  // d = x_image - x_j, xi = lambda_j . d,
  //   rho_image = rho_j e^xi,  P_image = P_j + rho_j (g . d) (e^xi - 1)/xi,
  // dP = g rho integrated exactly along d over the exponential density. Exact for isothermal layers
  // (hydrostatic_box: ln rho linear, which least squares reproduces) and for uniform-density ones
  // (rayleigh_taylor: lambda = 0, P linear, the former P_j + rho_j g . d with rho mirrored).
  std::optional<GravityParams> gravity_;
  std::vector<Vec3> wall_dlnrho_;
  double sec_gravity_ = 0;
  // scalar (effects.hpp): the tracer mass q_c = m c of each cell moves with the face mass fluxes of
  // each pass, upwind: F_c = F_m c_upwind (first order in space: c of the cell the mass leaves), so a
  // uniform c stays uniform to round-off and the tracer mass is conserved exactly like the mass.
  bool scalar_ = false;
  std::vector<double> qs_, ds_, keep_qs_;
  double sec_scalar_ = 0;
  // viscosity / conduction: explicit Navier-Stokes fluxes through every face after the step (first-
  // order operator splitting, as the Cartesian solver), from face velocity gradients = the mean of the
  // two cells' least-squares gradients with the compact correction along the generator separation d,
  //   G_f = G_mean + ((v_b - v_a)/|d| - G_mean d^) d^   (the usual face-gradient form on unstructured
  // meshes, which removes the odd-even decoupling of the mean alone; e.g. Jasak 1996 §3.3.1),
  //   tau = rho_f nu (G + G^T - 2/3 tr G I), momentum tau.n A into a, energy (tau.n).v_f A + heat,
  //   heat = rho_f chi (u_b - u_a)/|d| A.
  // Walls are free slip and adiabatic (no flux through wall faces). Each face's flux enters both
  // cells with opposite signs: momentum and energy conserved to round-off.
  EffectParams fx_;
  bool diffusion_ = false;
  double nu_ = 0, chi_ = 0, sec_diffusion_ = 0;
  void diffuse(double dt);
  void diffusive_flux(const Face& f, const std::vector<double>& rho, const std::vector<Vec3>& v,
                      const std::vector<double>& P, const std::vector<Vec3>& centroid, Vec3& mom, double& en) const;
  std::vector<Vec3> fdp_;  // individual steps: a block's diffusive face fluxes (half_fluxes)
  std::vector<double> fde_;
  void gravity_source(double weight, const std::vector<double>& m, const std::vector<Vec3>& v, bool use_p);

  // timestep=individual (moving_mesh_bins.hpp). Per cell, the state of the start of its current step
  // (primitives, the centroid's offset from the generator) from which it is predicted while inactive;
  // the fluxes accumulated over its step (am_, ap_, ae_, and the tracer's as_), taken when it ends.
  bool individual() const { return set_.timestep == TimeStepping::individual; }
  double advance_individual(double t_stop);
  void mark_involved();
  void predict_involved(Tick now);
  void half_fluxes(Tick now, bool closing);
  Tick segment_start(const Face& f, bool two) const;
  Tick segment_end(const Face& f, bool two) const;
  void accumulate(const Face& f, bool two, double dm, const Vec3& dp, double de);
  double tracer_flux(const Face& f, double dm) const;  // the upwind tracer mass of a mass flux dm (a to b)
  void repair_closing(Tick now);
  void close_steps(Tick now);
  void open_steps(Tick now, bool interval_start);
  void save_bins(Checkpoint& c) const;
  void load_bins(const Checkpoint& c);
  TimeLine tl_;
  TimeBins bins_;
  std::vector<std::uint32_t> active_, involved_;
  std::vector<char> is_active_, is_involved_;
  std::vector<int> tick_faces_;   // the faces with an active side
  std::vector<int> newbin_;       // the bins of the steps being opened
  std::vector<double> dt_limit_;  // their Courant limits
  double sweep_dt(int i, int e, int c) const;
  std::vector<double> rhoS_, PS_, volS_, am_, ae_, as_;
  std::vector<Vec3> vS_, offS_, ap_;
  std::int64_t active_updates_ = 0, sync_points_ = 0, woken_ = 0;
  std::int64_t adiabatic_closes_ = 0;  // steps closed with the start's entropy (close_steps)
};

}  // namespace
}  // namespace hb::voronoi
