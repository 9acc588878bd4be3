// The Solver interface (DESIGN.md). A solver knows numerics only: it gets a Scene (geometry, EOS,
// boundaries, an initial condition to sample) and its options, advances in time, and shows its state
// through a solver-neutral Snapshot. Everything the harness needs goes through here.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "problems/scene.hpp"
#include "solvers/checkpoint.hpp"
#include "solvers/options.hpp"
#include "solvers/snapshot.hpp"

namespace hb {

struct StepStats {
  std::int64_t steps = 0;
  std::int64_t element_updates = 0;              // elements advanced, summed over steps
  std::map<std::string, double> phase_seconds;   // CPU seconds per phase ("reconstruct", "riemann"...)
  std::map<std::string, std::int64_t> counters;  // e.g. positivity fixes used ("hlle_fallbacks")
  double last_dt = 0;
  std::size_t bytes = 0;  // memory the solver holds for its state and scratch
  // Individual time steps (solvers/common/time_bins.hpp): elements per bin (index = bin, bin k steps
  // 2^-k of the output interval); empty with global steps.
  std::vector<std::int64_t> time_bins;
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual std::string_view name() const = 0;
  virtual void init(const Scene&, const SolverOptions&) = 0;
  // One (possibly hierarchical) step, never beyond t_stop; returns the new time. A health check after
  // the step throws NumericalFailure (NaN/Inf, rho <= 0, P <= 0, dt below floor).
  virtual double advance(double t_stop) = 0;
  virtual double time() const = 0;
  virtual Snapshot view() const = 0;
  virtual StepStats stats() const = 0;
  // Full state: init(scene, options) followed by load() continues bit-identically.
  virtual void save(Checkpoint&) const = 0;
  virtual void load(const Checkpoint&) = 0;
  // init() for a restart, whose state load() replaces: it may skip work that only shapes the initial
  // state (SPH's glass settling, minutes at 256^2), as long as init_for_restart + load still
  // continues bit-identically and reports the same counters.
  virtual void init_for_restart(const Scene& s, const SolverOptions& o) { init(s, o); }
};

// What the harness knows of a solver before making one.
struct SolverInfo {
  std::string name;
  std::string description;
  std::vector<OptionSpec> options;   // its OptionTable's specs
  std::vector<std::string> effects;  // the effects it implements (problems/effect_params.hpp names)
  std::function<std::unique_ptr<Solver>()> make;
};

}  // namespace hb
