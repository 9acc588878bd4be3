// The particle base: what the two particle families (SPH, solvers/sph; MFM and MFV, solvers/mfm) hold
// and do alike, written once. Each family derives its solver from ParticleBase and keeps only its own
// physics (density and forces, or geometry, gradients and fluxes).
//
//  - the particles: positions, masses, kernel support radii H, the time, the step counters;
//  - the domain (solvers/common/outflow_buffer.hpp: 1D outflow walls get buffers of their state; the domain
//    evolved is the extended one, the one reported the scene's box) and the table of how each of the
//    125 images (periodic copies and wall mirrors, ParticleDomain) transforms a particle's state;
//  - the first guess of H and the cap on it;
//  - the effects' state: the parameters, the frozen wall layer that holds reflective walls along g in
//    hydrostatic balance (H15 §4.8), the passive scalar, the effect-phase clocks and their statistics;
//  - the global step (the place where a hierarchy of individual time bins belongs, once for both);
//  - the checkpoint of the shared state and the array helpers the families store theirs with.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "solvers/common/outflow_buffer.hpp"
#include "problems/scene.hpp"
#include "solvers/common/kernels.hpp"
#include "solvers/common/neighbours.hpp"
#include "solvers/common/pair_lists.hpp"
#include "solvers/common/thread_seconds.hpp"
#include "solvers/solver.hpp"
#include "solvers/step_clock.hpp"

namespace hb {

// How an image (periodic copy or wall mirror) transforms a particle's state: spatial sign per axis
// (gradients, matrices), velocity sign per component, or the fixed inflow state.
struct ImageTransform {
  std::array<double, 3> sx{1, 1, 1}, sv{1, 1, 1};
  bool mirror = false, inflow = false;
  Primitive inflow_state;
};

// The gather radius of the smoothing-length pass, in units of the previous H (the pass repeats with 1.6
// times the radius when it holds too few neighbours), and the fewest particles a pass is threaded for
// (below, OpenMP's overhead dominates).
constexpr double kSearchSlack = 1.08;
constexpr std::size_t kParallelMin = 2048;
// The same for a pass over the active particles of individual time steps alone: each of them costs
// a neighbour search and a kernel sum, so far fewer fill two threads.
constexpr std::size_t kParallelMinActive = 256;

class ParticleBase : public Solver {
 public:
  double time() const override { return t_; }

 protected:
  // Set-up, in the order init() calls them.
  // The domain, the image table, the H cap and the dt floor from the scene; returns the particles to
  // evolve (outflow buffers included). Throws ConfigError for fewer than 2 particles.
  ElementSet start_particles(const Scene& scene, int dim);
  // The first guess of H: the support that holds n_target neighbours at the particle's own IC
  // density (e.volume), capped at twice the largest box side.
  void first_supports(const ElementSet& e, double n_target, int dim);
  // The effects the scene lists; clears the effect clocks and the frozen layer.
  void start_effects(const Scene& scene);
  // The frozen wall layer: particles within `thickness` * H of a reflective wall along a non-zero g
  // keep their state and act only as neighbours.
  void freeze_wall_layer(const Scene& scene, int dim, double thickness);
  // The scalar's initial concentrations (the scene's uniform value, or the IC's tracer).
  void start_scalar(const Scene& scene);

  // One global step of size min(dt_next_, what is left to t_stop): step(dt), the time and counters
  // advanced, then next_dt() (after its health check) becomes dt_next_; a dt below the floor fails.
  template <class Step, class NextDt>
  double global_step(double t_stop, Step&& step, NextDt&& next_dt) {
    if (!(t_ < t_stop)) return t_;
    const StepClock clock = StepClock::plan(t_, dt_next_, t_stop);
    step(clock.dt);
    t_ = clock.end(t_, t_stop);
    ++steps_;
    updates_ += std::int64_t(x_.size());
    dt_next_ = next_dt();
    if (!(dt_next_ >= dt_floor_)) fail(0, "dt", dt_next_);
    return t_;
  }

  [[noreturn]] void fail(std::size_t i, const char* quantity, double value) const;

  // The neighbour grid of a smoothing-length pass over `pos`: cells of 0.6 times the mean gather
  // radius (measured fastest for 2D and 3D glasses).
  void build_search_grid(CellGrid& grid, const std::vector<Vec3>& pos, const std::vector<double>& H) const;

  // The snapshot rows of the particles in the scene's box (outflow buffers are evolved, not
  // reported) with what the base holds: x, mass, h (from the view's own supports H), id, scalar.
  // shown[k] is the particle of row k; the family fills v, rho, volume, u and P.
  Snapshot base_view(int dim, const std::vector<double>& H, std::vector<std::size_t>& shown) const;

  // The effects' seconds (phase_seconds["effect:<name>"]), the frozen-layer count, the step counts.
  void base_stats(StepStats& st) const;
  std::size_t base_bytes() const;

  // Checkpoint: the shared scalars under `pre` ("sph.", "mfm.", ...) plus the family's counters.
  void save_base(Checkpoint& c, const std::string& pre, int dim, const std::vector<std::int64_t>& counters) const;
  // Returns the particle count; `counters` must hold `ncounters` values.
  std::size_t load_base(const Checkpoint& c, const std::string& pre, int dim, std::size_t ncounters,
                        std::vector<std::int64_t>& counters);
  static void put_vectors(Checkpoint& c, const std::string& key, const std::vector<Vec3>& v);
  static std::vector<Vec3> get_vectors(const Checkpoint& c, const std::string& key, std::size_t n);
  static std::vector<double> get_reals(const Checkpoint& c, const std::string& key, std::size_t n);

  ParticleDomain dom_;
  BufferedParticles measured_;  // the scene's box within the evolved domain (outflow buffers); e empty
  std::array<ImageTransform, 125> xf_{};
  double H_cap_ = 1;

  std::vector<Vec3> x_;
  std::vector<double> m_, H_;
  double t_ = 0, dt_next_ = 0, dt_floor_ = 0;
  std::int64_t steps_ = 0, updates_ = 0, wall_reflections_ = 0;

  EffectParams fx_;
  std::optional<GravityParams> gravity_;
  std::vector<std::uint32_t> frozen_;  // indices of the frozen wall layer, sorted
  bool scalar_ = false, diffusion_ = false;
  std::vector<double> c_;  // scalar concentrations
  double sec_gravity_ = 0, sec_scalar_ = 0, sec_diffusion_ = 0;
  // the diffusion pair terms where individual steps evaluate them inside the hydro pair loop: their
  // seconds, taken out of that loop's phase into sec_diffusion_ (take_pair_diffusion_seconds)
  mutable ThreadSeconds pair_diffusion_clock_;
  double take_pair_diffusion_seconds() {
    const double s = pair_diffusion_clock_.take();
    sec_diffusion_ += s;
    return s;
  }
};

}  // namespace hb
