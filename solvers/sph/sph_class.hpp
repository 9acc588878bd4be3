// The SPH solver's class: its state (structure of arrays over particles), settings and workspace.
// Part of the one translation unit sph_solver.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <limits>
#include <optional>
#include <string>

#include "problems/ic_builders.hpp"
#include "solvers/common/outflow_buffer.hpp"
#include "problems/vocabulary/errors.hpp"
#include "solvers/common/kernels.hpp"
#include "solvers/common/neighbours.hpp"
#include "solvers/common/particle_base.hpp"
#include "solvers/common/slot_parts.hpp"
#include "solvers/common/smoothing_length.hpp"
#include "solvers/common/active_pairs.hpp"
#include "solvers/common/time_bins.hpp"
#include "solvers/effects/effects.hpp"
#include "solvers/sph/interactions.hpp"
#include "solvers/sph/sph_solver.hpp"
#include "solvers/cpu_clock.hpp"
#include "solvers/step_clock.hpp"

namespace hb::sph {
namespace {

double cpu_seconds() { return process_cpu_seconds(); }

template <int Dim>
class Sph final : public ParticleBase {
 public:
  explicit Sph(const Settings& s) : set_(s) {}
  std::string_view name() const override { return "sph"; }
  void init(const Scene& scene, const SolverOptions& opts) override;
  void init_for_restart(const Scene& scene, const SolverOptions& opts) override {
    restarting_ = true;
    init(scene, opts);
    restarting_ = false;
  }
  double advance(double t_stop) override;
  Snapshot view() const override;
  StepStats stats() const override;
  void save(Checkpoint& c) const override;
  void load(const Checkpoint& c) override;

 private:
  struct Workspace {
    CellGrid grid;
    std::vector<Part> pk;
    std::vector<double> divv, curl;
    std::vector<std::vector<NeighbourEntry>> parts;  // per-thread gather lists
    std::vector<std::uint32_t> goff;                 // gather list sizes, then offsets
    PairLists lists;                                 // symmetric lists (solvers/common/pair_lists.hpp)
    std::size_t bytes() const;
  };

  bool psph() const { return set_.formulation == Formulation::psph; }
  double u_from(double s, double rho) const { return psph() ? s : s * std::pow(rho, gamma_ - 1) / (gamma_ - 1); }
  void density(const std::vector<Vec3>& pos, const std::vector<Vec3>& vel, const std::vector<double>& s,
               std::vector<double>& H, Workspace& w, const std::vector<std::uint32_t>* subset = nullptr) const;
  void build_lists(int nth, Workspace& w) const;
  void update_alpha(double dt, Workspace& w);
  void alpha_of(std::size_t i, double dt, Workspace& w);
  void forces(const std::vector<Vec3>& pos, Workspace& w);
  enum class PairSeen { skip, own, pair };
  struct PairShare {
    std::array<double, Dim> F{};   // m_i dv_i/dt from the pair
    double ei = 0, ej = 0, vsig = 0;  // m_i du_i/dt, m_j du_j/dt, the pair's signal speed
  };
  PairSeen pair_seen_from(std::size_t i, NeighbourEntry entry, const std::vector<Vec3>& pos, const Workspace& w,
                          const Kernel& kernel, const PairParams& pp, PairShare& out) const;
  template <class OnPair>
  void force_on(std::size_t i, const std::vector<Vec3>& pos, const Workspace& w, const NeighbourEntry* b,
                const NeighbourEntry* e, const Kernel& kernel, const PairParams& pp, OnPair&& on_pair);
  void force_on(std::size_t i, const std::vector<Vec3>& pos, const Workspace& w, const NeighbourEntry* b,
                const NeighbourEntry* e, const Kernel& kernel, const PairParams& pp) {
    force_on(i, pos, w, b, e, kernel, pp, [](std::uint32_t, PairSeen, const PairShare&) {});
  }
  void image_part(Part& p, std::uint8_t code) const;
  bool settles(const Scene& scene, const ElementSet& e) const;
  void settle(const Scene& scene, const ElementSet& e);
  bool restarting_ = false;  // init_for_restart: the settled positions come from the checkpoint
  void step(double dt);
  double next_dt() const;
  void health_check() const;
  // s after adding ds, kept positive (half of the old value where the update would cross zero)
  double positive(double s, double ds, std::int64_t& floors) const {
    const double t = s + ds;
    if (t > 0) return t;
    ++floors;
    return 0.5 * s;
  }

  Settings set_;
  Kernel kernel_;
  double gamma_ = 5.0 / 3.0, n_target_ = 32, da_eps_ = 0;

  // x_, m_, H_ and the effects' state are the particle base's (solvers/common/particle_base.hpp).
  std::vector<Vec3> v_, acc_;
  std::vector<double> s_, ds_, alpha_, divv_old_, vsig_;
  Workspace ws_;
  std::vector<Vec3> vp_;  // predicted velocities
  std::vector<double> sp_;

  std::int64_t floors_ = 0, settle_sweeps_ = 0;
  double sec_density_ = 0, sec_forces_ = 0, sec_update_ = 0;

  // Effects (solvers/effects/effects.hpp), built only when the scene lists them; a hydro-only run
  // takes none of these branches (each is tested once per step, outside the particle loops).
  //  gravity.uniform: g joins the acceleration of every force evaluation (effect_rates), so both
  //   half kicks and the prediction of the KDK leapfrog carry it: a free fall is integrated exactly
  //   and the work v.g appears as kinetic energy (u and A are untouched: gravity does no work on the
  //   thermal energy). Reflective walls along g are held in hydrostatic balance by a frozen layer of
  //   particles (H15 §4.8 fixes the particles near the Rayleigh-Taylor walls; as solvers/mfm does): the
  //   particles within `wall_layer` support radii H of such a wall at t = 0 keep x, v and u (or A) and
  //   act only as neighbours. Two supports, not one: a free particle then interacts only with frozen
  //   particles whose own sums (pressure, density, grad-h terms) hold no wall mirror images, which
  //   bend the smoothed hydrostatic profile at the wall. (Measured, docs/sph.md: 0, 1 and 2 supports hold
  //   the 32x64 hydrostatic box alike, 4.2e-3 / 4.8e-3 / 4.6e-3: the SPH mirror images nearly balance a
  //   wall by themselves; the residual comes from the interior.) Frozen neighbours are at rest: for the
  //   viscosity they are a no-slip wall.
  //  scalar: a particle carries its concentration unchanged (Lagrangian, exact; no work at all).
  //  viscosity / conduction: interactions.hpp diffusion_pair, a pair pass of its own after the force
  //   pass with the same predicted state, added to acc and du/dt; time step joins the CFL step.
  void effect_rates(const std::vector<Vec3>& pos, Workspace& w);
  // With individual steps the diffusion pair enters each pair's share (pair_seen_from), so that the
  // exchange of sph_exchange.hpp integrates it on the pair's step, as the hydro force (sph_bins.hpp).
  bool diffusion_in_pairs_ = false;
  void add_diffusion(std::size_t i, std::uint32_t j, const Vec3& d, std::uint8_t code, const std::vector<Vec3>& pos,
                     const Workspace& w, PairShare& out) const;
  DiffusionPart diffusion_part(std::uint32_t i, const Workspace& w) const;
  void hold_frozen_state();  // individual steps: the frozen layer back to its held state
  void capture_frozen_state();
  struct Held {
    Vec3 x, v;
    double s;
  };
  std::vector<Held> held_;

  // Individual time steps (timestep=individual; sph_bins.hpp): the interval's timeline, each
  // particle's bin and step, the active set of the current tick and its symmetric lists, and each
  // particle's state at its last density pass (the start of its step), which its neighbours' sums
  // read, predicted to the current time, while it is inactive.
  bool individual() const { return set_.timestep == TimeStepping::individual; }
  double advance_individual(double t_stop);
  void open_interval();
  void predict_all();
  void close_and_reopen(Tick now, bool last);
  double dt_limit(std::size_t i) const;
  int mixed_slab(std::size_t i) const;  // option mixed_bins: the slab of particle i
  TimeLine tl_;
  TimeBins bins_;
  std::vector<std::uint32_t> active_;
  std::vector<char> is_active_;
  std::vector<Part> pk_base_;
  std::vector<double> divv_base_;
  ActivePairs al_;  // the symmetric lists of the active set (solvers/common/active_pairs.hpp)
  // the wake-up's candidates (neighbour, bin), per thread and joined (close_and_reopen)
  std::vector<std::vector<std::pair<std::uint32_t, int>>> wake_parts_;
  std::vector<std::pair<std::uint32_t, int>> wake_need_;
  std::int64_t active_updates_ = 0, sync_points_ = 0, woken_ = 0;

  // reactions=exchanged (sph_exchange.hpp): per active slot the closing kick's weighted sums and half
  // step, and the tick's pairs with an inactive partner (in slot order), whose shares it receives
  bool exchanged() const { return individual() && set_.reactions == Reactions::exchanged; }
  struct Reaction {
    std::uint32_t k, j;         // active slot, inactive partner
    std::array<double, Dim> F;  // m_i dv_i/dt of the pair (the partner receives -F)
    double ej;                  // the partner's m_j du_j/dt
    double vsig;                // the pair's signal speed
  };
  // per particle, the largest signal speed of the pairs its active neighbours evaluated while it was
  // inactive (exchange_reactions); its viscosity switch reads it when next active (alpha_of)
  std::vector<double> vsig_nb_;
  double s_rate(double e, std::size_t i) const;
  PairParams pair_params() const {
    PairParams pp;
    pp.psph = psph();
    pp.alpha_conduction = set_.alpha_conduction;
    return pp;
  }
  void exchange_forces(const Kernel& kernel, const PairParams& pp);
  void exchange_close(std::int64_t& floors);
  void open_kick(std::size_t i, double h, const std::array<double, Dim>& Fs, const std::array<double, Dim>& Fo,
                 double es, double eo, std::int64_t& floors);
  void exchange_open(Tick now, const Kernel& kernel, const PairParams& pp, std::int64_t& floors);
  void exchange_reactions(std::int64_t& floors);
  void exchange_open_interval(const std::vector<std::uint32_t>& off, const std::vector<NeighbourEntry>& nb,
                              std::int64_t& floors);
  // An impulse in flight: a pair's opening half kick that receiver recv took from source's step,
  // whose midpoint is mid; recv's predicted velocity and s carry it on (a (t - t_mid), ds (t - t_mid))
  // until source is next active.
  struct InFlight {
    std::uint32_t source, recv;
    Tick mid;
    double t_mid;  // its time
    std::array<double, Dim> a;
    double ds;
  };
  std::vector<InFlight> inflight_;
  std::vector<Tick> kmid_;  // the midpoint of the step each particle's last opening kick was for
  Tick kick_mid(std::size_t i) const { return exchanged() ? kmid_[i] : bins_.mid(i); }
  SlotParts<InFlight> open_slots_;    // this tick's opening corrections, per active slot
  std::vector<InFlight> inflight_next_;  // renew_inflight's new list (swapped with inflight_)
  InFlight in_flight(std::uint32_t source, std::uint32_t recv, const std::array<double, Dim>& F, double e) const;
  void predict_inflight();
  void load_exchange(const Checkpoint& c, const std::string& pre, std::size_t n);
  void renew_inflight();
  std::vector<std::array<double, Dim>> kc_;
  std::vector<double> ec_, hp_, hn_;  // hp_ / hn_: each active slot's closing and opening half step
  SlotParts<Reaction> react_slots_;
  std::vector<Reaction> reactions_;
  std::int64_t exchanged_ = 0;
};

}  // namespace
}  // namespace hb::sph
