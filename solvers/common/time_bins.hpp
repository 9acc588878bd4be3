// Individual time steps on an integer timeline, for the particle families (and the moving mesh).
//
// As GADGET-2 (Springel 2005, MNRAS 364, 1105, its time-integration section: power-of-two steps on an integer timeline)
// and SWIFT: one synchronisation interval [t_begin, t_end] (the start or an output, to the next output) is divided into
// 2^kDepth ticks; an element in bin k takes steps of 2^(kDepth - k) ticks, i.e. (t_end - t_begin) / 2^k, and is active
// at the ticks where its step ends. An element's new bin is the one of the largest such step not above its own limit
// (CFL and effects); a step may only grow where the current tick is a boundary of the larger step, so every element
// ends the interval at its last tick: outputs are synchronisation points, everything else (checkpoints included) is
// not.
//
// The limiter of Saitoh & Makino (2009, ApJ 697, L99: the factor 4) and Durier & Dalla
// Vecchia (2012, MNRAS 419, 465: the wake-up): no element's step exceeds 4 times a neighbour's
// (two bins), and when an element takes a small step, a neighbour whose step is more than 4 times
// longer is woken at once: its current step is cut to end at the next boundary of the allowed bin
// (not at its own end). (Ending it now instead and opening a short step with the old rates, as
// SWIFT's limiter does, measured worse here: SPH Sedov 2D 64^2 energy error 2.6e-3 against 2.0e-3.)
//
// Everything is integer arithmetic on ticks or exact doubles (a tick count below 2^53 converts
// exactly), so the schedule is bit-reproducible, independent of the thread count, and restartable.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace hb {

using Tick = std::int64_t;

class TimeLine {
 public:
  // 2^52 ticks per interval: a tick converts to double exactly, and a step can be 2^-52 of the
  // interval (a dt below that is below the solvers' dt floor anyway).
  static constexpr int kDepth = 52;
  static constexpr Tick kTicks = Tick(1) << kDepth;
  // The factor between the steps of neighbours the limiter allows, as a bin difference (4 = 2^2).
  static constexpr int kLimiterBins = 2;

  static Tick step_ticks(int bin) { return Tick(1) << (kDepth - bin); }
  // The bin a step that starts at tick now takes when bin is asked for: the largest finer bin whose
  // boundaries include now (as TimeBins::start_step places it).
  static int aligned_bin(Tick now, int bin);

  // A new interval from t_begin to t_end (> t_begin), at its tick 0.
  void start(double t_begin, double t_end);
  // The end of a new interval from t toward the next output t_stop, for elements whose smallest step
  // limit is dt_min: t_stop, unless that is more than 2^kSpanSteps such steps away (a driver that asks
  // for a far stop, advance(1e30)), where the interval's finest step could not hold dt_min; then the
  // interval ends there, a synchronisation point short of t_stop. Real runs never reach the cap
  // (2^40 = 1.1e12 steps to the next output), so their intervals stay the outputs'.
  static constexpr int kSpanSteps = 40;
  static double interval_end(double t, double t_stop, double dt_min) {
    return dt_min > 0 && std::isfinite(dt_min) ? std::min(t_stop, t + std::ldexp(dt_min, kSpanSteps)) : t_stop;
  }
  bool started() const { return t_end_ > t_begin_; }
  // At the end of the interval (or not yet started): every element is synchronised.
  bool at_end() const { return now_ == kTicks; }
  double t_begin() const { return t_begin_; }
  double t_end() const { return t_end_; }
  Tick now() const { return now_; }
  void set_now(Tick t) { now_ = t; }
  // The time of tick t (t_end exactly at the last tick).
  double time(Tick t) const;
  // The time between ticks a and b.
  double span(Tick a, Tick b) const { return time(b) - time(a); }
  // The bin of the largest step (t_end - t_begin) / 2^k not above dt; -1 if dt is below the
  // smallest step the timeline holds (bin kMaxBin: a step keeps an even number of ticks, so its
  // midpoint is a tick).
  int bin_for(double dt) const;
  static constexpr int kMaxBin = kDepth - 1;

 private:
  double t_begin_ = 0, t_end_ = 0;
  Tick now_ = kTicks;
};

// The bins and current steps of a set of elements on one timeline.
class TimeBins {
 public:
  void resize(std::size_t n) {
    bin_.resize(n, 0);
    begin_.resize(n, 0);
    end_.resize(n, 0);
  }
  std::size_t size() const { return bin_.size(); }
  int bin(std::size_t i) const { return bin_[i]; }
  Tick begin(std::size_t i) const { return begin_[i]; }
  Tick end(std::size_t i) const { return end_[i]; }

  // Element i starts a step at tick now in bin `bin`, or in the largest finer bin whose boundaries
  // include now (a step grows only at a boundary of the larger step).
  void start_step(std::size_t i, Tick now, int bin);
  // Wakes element j if its bin is below `min_bin`: its current step is cut to end at the first
  // boundary of bin min_bin after now (a step that begins now simply takes bin min_bin). Returns
  // true if it was woken.
  bool wake(std::size_t j, Tick now, int min_bin);
  // The midpoint tick of element i's current step (where KDK's half kicks meet).
  Tick mid(std::size_t i) const { return begin_[i] + (end_[i] - begin_[i]) / 2; }
  // The next tick at which some element is active (the end of the interval at most).
  Tick next_tick() const;
  // The elements active at tick now, in index order.
  void active_set(Tick now, std::vector<std::uint32_t>& out) const;
  // How many elements sit in each bin (index = bin).
  std::vector<std::int64_t> histogram() const;

  // Raw arrays for checkpoints (ticks as doubles: exact below 2^53).
  std::vector<double> bins_as_reals() const;
  std::vector<double> begins_as_reals() const;
  std::vector<double> ends_as_reals() const;
  void assign(const std::vector<double>& bins, const std::vector<double>& begins, const std::vector<double>& ends);

 private:
  std::vector<std::int8_t> bin_;
  std::vector<Tick> begin_, end_;
};

// The work a bin histogram (elements per bin) implies over one interval relative to every element
// on the smallest occupied step: N 2^kmax / sum_k n_k 2^k (1 when every element shares one bin).
double ideal_speedup(const std::vector<std::int64_t>& histogram);

// The option every Lagrangian solver takes: timestep=global|individual.
enum class TimeStepping { global, individual };

}  // namespace hb
