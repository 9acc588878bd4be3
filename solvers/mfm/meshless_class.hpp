// The meshless solver's class (MFM and MFV): its state (structure of arrays over particles), settings, workspace,
// small-matrix inverses and pair-flux records. Part of the one translation unit meshless.cpp, which includes it once,
// in its order: the rooms of a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "problems/ic_builders.hpp"
#include "solvers/common/default_init.hpp"
#include "solvers/common/outflow_buffer.hpp"
#include "problems/vocabulary/errors.hpp"
#include "solvers/common/active_pairs.hpp"
#include "solvers/common/kernels.hpp"
#include "solvers/common/neighbours.hpp"
#include "solvers/common/particle_base.hpp"
#include "solvers/common/smoothing_length.hpp"
#include "solvers/common/time_bins.hpp"
#include "solvers/effects/effects.hpp"
#include "solvers/mfm/interactions.hpp"
#include "solvers/step_clock.hpp"
#include "solvers/cpu_clock.hpp"

namespace hb::mfm {
namespace {

double cpu_seconds() { return process_cpu_seconds(); }

constexpr double kCondDanger = 1000;  // GIZMO's CONDITION_NUMBER_DANGER

// resize with 1/8 headroom when growing: list sizes fluctuate from step to step, and the default
// doubling would leave buffers twice as large as needed

template <int Dim>
using Mat = std::array<double, Dim * Dim>;

// Inverse of a symmetric positive semi-definite Dim x Dim matrix and its Frobenius condition number
// |E|_F |E^-1|_F / Dim; returns false when singular.
template <int Dim>
bool invert(const Mat<Dim>& e, Mat<Dim>& inv, double& cond) {
  double det;
  if constexpr (Dim == 1) {
    det = e[0];
    if (!(det > 0)) return false;
    inv[0] = 1 / det;
  } else if constexpr (Dim == 2) {
    det = e[0] * e[3] - e[1] * e[2];
    if (!(std::abs(det) > 1e-300)) return false;
    const double id = 1 / det;
    inv = {e[3] * id, -e[1] * id, -e[2] * id, e[0] * id};
  } else {
    const double c00 = e[4] * e[8] - e[5] * e[7], c01 = e[5] * e[6] - e[3] * e[8], c02 = e[3] * e[7] - e[4] * e[6];
    det = e[0] * c00 + e[1] * c01 + e[2] * c02;
    if (!(std::abs(det) > 1e-300)) return false;
    const double id = 1 / det;
    inv[0] = c00 * id;
    inv[1] = (e[2] * e[7] - e[1] * e[8]) * id;
    inv[2] = (e[1] * e[5] - e[2] * e[4]) * id;
    inv[3] = c01 * id;
    inv[4] = (e[0] * e[8] - e[2] * e[6]) * id;
    inv[5] = (e[2] * e[3] - e[0] * e[5]) * id;
    inv[6] = c02 * id;
    inv[7] = (e[1] * e[6] - e[0] * e[7]) * id;
    inv[8] = (e[0] * e[4] - e[1] * e[3]) * id;
  }
  double fe = 0, fi = 0;
  for (int k = 0; k < Dim * Dim; ++k) {
    fe += e[k] * e[k];
    fi += inv[k] * inv[k];
  }
  cond = std::sqrt(fe * fi) / Dim;
  return std::isfinite(cond);
}

// Writes the n distinct entries of `in` to `out` in increasing order. A gather list (a few tens of entries
// at most) is placed by rank, rank(e) = #{entries < e}: n^2 comparisons without a branch,
// where std::sort's insertion sort mispredicts at almost every step (the largest source of
// mispredicted branches of the MFM step in cachegrind). Long lists take std::sort.
inline void sort_unique(const NeighbourEntry* in, std::size_t n, NeighbourEntry* out) {
  if (n > 96) {
    std::copy(in, in + n, out);
    std::sort(out, out + n);
    return;
  }
  for (std::size_t a = 0; a < n; ++a) {
    const NeighbourEntry e = in[a];
    std::size_t rank = 0;
    for (std::size_t b = 0; b < n; ++b) rank += std::size_t(in[b] < e);
    out[rank] = e;
  }
}

// One pair's flux (through the face from the first particle to the second) and signal speed.
template <int Dim>
struct PairFlux {
  double mass = 0;
  std::array<double, Dim> mom{};
  double energy = 0;
  double vsig = 0;
};

struct Counters {
  std::int64_t exact_fallbacks = 0, face_fallbacks = 0, sph_faces = 0;
  void add(const Counters& o) {
    exact_fallbacks += o.exact_fallbacks;
    face_fallbacks += o.face_fallbacks;
    sph_faces += o.sph_faces;
  }
};

template <int Dim>
class Meshless final : public ParticleBase {
 public:
  static constexpr int NQ = Dim + 2;  // primitive quantities rho, v_0..v_{Dim-1}, P
  using Prim = std::array<double, NQ>;
  using Grad = std::array<double, NQ * Dim>;  // grad[q * Dim + b] = d q / d x_b

  explicit Meshless(const Settings& s) : set_(s) {}

  std::string_view name() const override { return set_.motion == FaceMotion::mfm ? "mfm" : "mfv"; }
  void init(const Scene& scene, const SolverOptions& opts) override;
  double advance(double t_stop) override;
  Snapshot view() const override;
  StepStats stats() const override;
  void save(Checkpoint& c) const override;
  void load(const Checkpoint& c) override;

 private:
  // Per-step scratch: geometry, primitives, gradients, neighbour lists, accumulators.
  // What a face needs from one particle, packed so that a pair touches two contiguous records.
  struct Pack {
    Vec3 x;  // evaluation position
    double H = 1, inv_h = 1;
    double area_k = 0;  // V sigma / (omega H^d): A_ij's weight per unit kernel shape (H15 eq. 18)
    double sph_k = 0;   // V^2 sigma / H^(d+1): the SPH-like area's weight
    double c = 0;       // sound speed of w
    int ill = 0, smooth = 1;
    Mat<Dim> B{};
    Prim w{};  // centre primitives (predicted to the half step at order 2)
    Grad g{};  // limited gradients
  };

  struct Workspace {
    CellGrid grid;
    std::vector<double> omega, vol, cond;
    std::vector<Pack> pk;
    PairLists lists;                     // symmetric neighbour lists (solvers/common/pair_lists.hpp)
    std::vector<std::uint32_t> partner;  // stored mode: slot of the same pair in the partner's list
    std::vector<PairFlux<Dim>> pair;     // stored mode: flux of each owned entry
    std::vector<double> divv, vrel2, vsig;
    std::vector<double> dm, dE;
    std::vector<std::array<double, Dim>> dp;
    std::int64_t ill_count = 0;
    // list-building buffers, kept between steps (fresh allocations each step cost page faults)
    std::vector<std::vector<NeighbourEntry>> parts;  // per-thread gather lists
    std::vector<std::uint32_t> goff, fill;
    std::size_t bytes() const;
  };

  // With `subset` (individual time steps: the active particles, meshless_bins.hpp) only those particles'
  // entries are computed, w.goff holds their gather lengths by position in the subset, and the symmetric
  // lists are left to the caller; the others' entries stay as they are.
  void compute_geometry(const std::vector<Vec3>& pos, std::vector<double>& H, Workspace& w,
                        const std::vector<std::uint32_t>* subset = nullptr) const;
  void build_lists(int nth, Workspace& w) const;
  void primitives(Workspace& w) const;
  void primitive_of(std::size_t i, double vol, Pack& pk) const;
  // With `subset`, the gradients of those particles, the list of subset[k] in sub_nb[sub_begin[k] .. sub_end[k]).
  void gradients(const std::vector<Vec3>& pos, const std::vector<double>& H, Workspace& w,
                 const std::vector<std::uint32_t>* subset = nullptr, const std::uint32_t* sub_begin = nullptr,
                 const std::uint32_t* sub_end = nullptr, const NeighbourEntry* sub_nb = nullptr) const;
  void predict(double dt, Workspace& w) const;
  void fluxes(const std::vector<Vec3>& pos, const std::vector<double>& H, Workspace& w, Counters& cnt) const;
  PairFlux<Dim> pair_flux(const Pack& pa, const Pack& pb, std::uint8_t code, Counters& cnt) const;
  // The effective face area vector of the pair (a, b) at separation d, |d| = r (Hopkins 2015 eq.
  // 18: A = V_a W(r, H_a)/omega_a B_a d + V_b W(r, H_b)/omega_b B_b d), or the SPH-like face
  // -(dW_a + dW_b) d / r where a gradient matrix is ill-conditioned or A.d <= 0 (GIZMO's fallback;
  // `sph` says which). One function for the hydro fluxes and the diffusion fluxes.
  struct EffectiveFace {
    std::array<double, Dim> A;
    bool sph;
  };
  EffectiveFace effective_face(const Pack& pa, const Pack& pb, const std::array<double, Dim>& d, double r,
                               double inv_r) const;
  void transform_image(Pack& p, std::uint8_t code) const;
  void signal_speeds(const std::vector<Vec3>& pos, Workspace& w) const;
  bool apply_entropy_switch(std::size_t i, double u0, double dt);
  void take_adiabatic(std::size_t i, double u0, double dt);  // the dual-energy switch at a step's end
  void image_state(std::uint32_t j, std::uint8_t code, const Workspace& w, Prim& q) const;
  double sound(const Prim& q) const { return std::sqrt(gamma_ * q[NQ - 1] / q[0]); }
  void step(double dt);
  bool outside_outflow(const Vec3& x) const;
  void remove_outflowed();
  double next_dt(const Workspace& w) const;
  void health_check(const std::vector<std::uint32_t>* subset = nullptr) const;  // all particles, or these
  double u_of(std::size_t i) const {
    double v2 = 0;
    for (int a = 0; a < Dim; ++a) v2 += p_[i][a] * p_[i][a];
    return E_[i] / m_[i] - 0.5 * v2 / (m_[i] * m_[i]);
  }

  Settings set_;
  Kernel kernel_;
  double gamma_ = 5.0 / 3.0, n_target_ = 32, da_eps_ = 0;
  bool stored_ = false;

  // x_, m_, H_ and the effects' state are the particle base's (solvers/common/particle_base.hpp).
  std::vector<Vec3> p_;
  std::vector<double> E_;
  Workspace ws_;
  std::vector<Vec3> xh_;  // half-step positions

  std::int64_t entropy_uses_ = 0, outflowed_ = 0;
  Counters cnt_;
  double sec_geometry_ = 0, sec_gradients_ = 0, sec_fluxes_ = 0, sec_update_ = 0;

  // Effects (solvers/effects/effects.hpp), built only when the scene lists them.
  //  gravity.uniform: the predictor's face states get the half-step kick g dt/2 (so that a
  //   hydrostatic -grad P/rho + g = 0 predicts no motion), and after the flux update every particle is
  //   kicked p += dt m g with the work g . (p^n + p^{n+1})/2 dt added to E (exact for a free fall; zero
  //   in balance, where the kick of the pressure and of gravity cancel) and drifted the extra g dt^2/2. Reflective
  //   walls along g are held in balance by a frozen layer of particles (H15 §4.8 holds the particles near the RT walls
  //   fixed): those within one kernel support H of the wall at t = 0 keep their position and state;
  //   they act only as neighbours. Frozen particles are restored after the update, so the hydro loop
  //   itself has no branch for them.
  //  scalar: an MFM particle carries its concentration c unchanged, exactly (no mass flux); an MFV
  //   particle's tracer mass m c moves with each pair's mass flux, upwind (F_c = F_m c of the particle
  //   the mass leaves; the stored pair fluxes are reused, so MFV with a scalar always stores them).
  //   With individual time steps the kick comes at each particle's step close, over its own step, and
  //   its drift follows the free fall between kicks (meshless_bins.hpp close_steps).
  void gravity_kick(double dt, const std::vector<Vec3>& p_start);
  //  viscosity / conduction: explicit Navier-Stokes fluxes through each pair's effective face A_ij,
  //   added to the step's flux sums (so the update loop applies them): the face velocity gradient is
  //   the mean of the two particles' gradients with the compact correction along their separation
  //   d, G_f = G_mean + ((v_j - v_i)/|d| - G_mean d^) d^, as GIZMO's diffusion operators (Hopkins 2017,
  //   MNRAS 466, 3387, §2.2, eqs. 8-10); tau = rho_f nu (G + G^T - 2/3 tr G I), momentum tau.A, energy
  //   (tau.A).v_f + rho_f chi (u_j - u_i)/|d| |A|. From the half-step (time-centred) states; walls are
  //   free slip and adiabatic (no flux with mirror images). Each pair's flux is one pure function of
  //   the pair taken in a fixed order, entering both particles with opposite signs (conservative).
  //   With individual time steps each pair's flux is taken with its hydro flux, once, over the smaller
  //   of the two steps, from the same records (an inactive side's predicted, its gradients those of its
  //   step's start), and the step limit of each particle includes the diffusion limit at its own spacing.
  double nu_ = 0, chi_ = 0;
  void diffusion_flux(const Pack& pa, const Pack& pb, std::uint8_t code, std::array<double, Dim>& mom,
                      double& en) const;
  void diffusion_fluxes(Workspace& w);

  // Individual time steps (timestep=individual; meshless_bins.hpp): the interval's timeline, each
  // particle's bin and step, the active set of the current tick and its symmetric lists, each
  // particle's record of the start of its step (geometry, primitives, gradients), which its neighbours
  // read predicted to the time they need while it is inactive, the fluxes it has received since (applied
  // when its step ends) and the velocity it drifts with.
  bool individual() const { return set_.timestep == TimeStepping::individual; }
  double advance_individual(double t_stop);
  void open_steps(Tick now, bool interval_start);
  std::vector<std::vector<std::pair<std::uint32_t, int>>> wake_parts_;  // the wake-up's candidates per thread
  void group_geometry(Tick now, int bin, const std::vector<std::uint32_t>& members,
                      const std::vector<std::uint32_t>& slots);
  void group_positions(double h);
  NeighbourEntry tick_frame(std::uint32_t i, NeighbourEntry e, double h) const;
  static int aligned_bin(Tick now, int bin) { return TimeLine::aligned_bin(now, bin); }
  void close_steps(Tick now, bool last);
  bool switch_candidate(std::size_t i, double u0, double divv) const;
  void decide_entropy_switch(std::uint32_t i, double tg);
  void active_fluxes(Tick now);
  template <class Amount, class Owner>
  bool all_active_fluxes(const Amount& amount, const Owner& owner, std::int64_t& ex, std::int64_t& ff,
                         std::int64_t& sf, std::int64_t& mc);
  Pack predicted(const Pack& base, double h_state, double h_geometry, const Vec3& x) const;
  bool fold_particle(std::size_t i);
  double dt_limit(std::size_t i) const;
  int cap_mass_exchange(std::uint32_t o, std::uint32_t p, double& dm) const;
  int mixed_slab(std::size_t i) const;       // option mixed_bins: the slab of particle i
  using Cons = std::array<double, Dim + 2>;  // mass, momentum, energy
  static constexpr std::size_t kPackReals = 10 + Dim * Dim + NQ + NQ * Dim;  // a Pack in a checkpoint
  TimeLine tl_;
  TimeBins bins_;
  std::vector<std::uint32_t> active_;
  std::vector<char> is_active_;
  ActivePairs ap_;
  std::vector<Pack> base_;
  std::vector<double> t_geometry_;  // the time of each particle's last geometry (the middle of its step)
  std::vector<Cons> acc_;
  // MFV's scalar with individual steps: the tracer mass m c each particle has received since its step
  // began, each pair's mass amount times the donor's concentration (the global step's upwind rule),
  // applied with acc_ when the step closes
  std::vector<double> acc_tracer_;
  bool mfv_tracer() const { return scalar_ && set_.motion == FaceMotion::mfv; }
  std::vector<char> frozen_flag_;  // per particle: in the frozen wall layer (empty without one)
  std::vector<Vec3> vdrift_;
  ScratchVector<Cons> pair_amount_;  // per entry of ap_ evaluated here (active_fluxes): the flux times the pair's step
  ScratchVector<double> pair_vsig_;  // its signal speed
  std::vector<std::uint32_t> pair_start_;   // active slot k's first evaluated entry in those two
  struct CrossAmount {
    Cons amt;
    double vsig;
    std::uint32_t j;  // the partner, in a later block
  };
  std::vector<std::vector<CrossAmount>> cross_;  // per thread: a first tick's pairs into a later block
  struct Gathered {                         // the active set's gather lists, from the geometry of each bin's group
    std::vector<NeighbourEntry> flat;       // appended group by group, member by member
    std::vector<NeighbourEntry> flat_tick;  // the same entries with image codes of the tick's positions
    bool tick_same = true;                  // no drift of this tick folded a particle: flat_tick not made, flat is it
    const NeighbourEntry* tick_lists() const { return tick_same ? flat.data() : flat_tick.data(); }
    std::vector<std::uint32_t> start, len;  // of active slot k's list in flat
    std::vector<std::uint32_t> glen;        // len by slot, glen[k + 1], as ActivePairs::build reads
    std::vector<std::vector<NeighbourEntry>> part;  // per thread: the lists in slot order (some particles inactive)
    std::vector<const NeighbourEntry*> at;          // slot k's list in tick_lists() (every particle active)
  } gathered_;
  std::vector<Vec3> xg_;                                    // positions at a group's geometry time
  std::vector<char> folded_;                                // xg_ folded back into the box (a side crossed)
  double xg_h_ = std::numeric_limits<double>::quiet_NaN();  // the drift xg_ holds, within one open_steps
  bool xg_folded_ = false;                                  // some particle of xg_ folded
  std::int64_t active_updates_ = 0, sync_points_ = 0, woken_ = 0, mass_caps_ = 0;
  struct PendingSwitch {
    std::uint32_t i;
    double u0, dt;  // the closed step's start thermal energy and length
  };
  std::vector<PendingSwitch> pending_switch_;  // by particle index, from close_steps to their next geometry
};

}  // namespace
}  // namespace hb::mfm
