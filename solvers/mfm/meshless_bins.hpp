// The step with individual time steps (timestep=individual) for MFM and MFV, on the integer timeline
// of solvers/common/time_bins.hpp, with conservative pair fluxes as SWIFT's implementation of the
// meshless schemes exchanges them.
//
// A particle's step starts at a tick where it is active: its geometry (support, volume partition,
// B matrix: H15 eqs. 7-18), primitives and least-squares gradients are computed at the current
// positions, seeing each inactive neighbour at the state of the start of its own step predicted to
// now (the MUSCL-Hancock time extrapolation: v -= h grad P / rho, rho *= exp(-h div v), P *=
// exp(-gamma h div v)); its geometry and gradients are reused, not recomputed. Then every pair with an
// active side gets one Riemann flux, integrated over the pair's step: from now to the earlier of the
// two particles' step ends, i.e. the active particle's step against an inactive partner, the smaller of
// the two between active ones (an inactive neighbour always has the longer step: a finer bin's
// boundaries include every coarser one's). The face states are both particles' predicted to the
// middle of that step, at positions drifted there. The flux times the step goes into an accumulator of
// each particle, with opposite signs (one sign only for a wall's mirror image, whose face belongs to
// the particle alone), and a particle's conserved state takes its accumulator when its step ends: mass,
// momentum and energy are conserved to round-off, whatever the bins. Every pair is covered once over
// time: it is evaluated at each tick where either side starts a step, up to the next such tick. One
// exception: a particle woken by the limiter (below) ends its step early, and the pairs it shares with
// inactive neighbours, already integrated to the old end, are integrated again from the new one (SWIFT
// has the same overlap); the fluxes stay antisymmetric, so conservation holds, and the overlap is
// limited to particles ahead of a steepening front.
//
// Positions drift with the velocity of the step's start and take the trapezoidal correction dt/2
// (v_end - v_start) when the step ends, so a run whose particles all share one bin takes the global
// scheme's x^{n+1} = x^n + dt (v^n + v^{n+1}) / 2.
//
// Bins: the largest power-of-two step not above C H_i / v_sig,i (v_sig from the particle's last
// fluxes, or twice its sound speed), no larger than 4 times any neighbour's (Saitoh & Makino 2009); a
// neighbour whose step is more than 4 times an active particle's new one is woken (Durier & Dalla
// Vecchia 2012): its step is cut to the next boundary of the allowed bin (time_bins.hpp).
//
// Deterministic: the pair fluxes are pure functions of the pair, and the accumulators are summed in one
// serial pass in the order of the active set and its sorted lists, so results do not depend on the
// number of threads; everything a tick reads is in the checkpoint, so a restart is bit-identical.
// Part of the one translation unit meshless.cpp, which includes it once, in its order.
#pragma once
#include "solvers/common/thread_part.hpp"
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

template <int Dim>
int Meshless<Dim>::mixed_slab(std::size_t i) const {
  const int k = int(std::floor((set_.mixed_bins + 1) * (x_[i][0] - dom_.lo[0]) / dom_.L[0]));
  return std::clamp(k, 0, set_.mixed_bins);
}

template <int Dim>
double Meshless<Dim>::dt_limit(std::size_t i) const {
  const double u = u_of(i);
  const double c = std::sqrt(gamma_ * (gamma_ - 1) * std::max(u, 0.0));
  const double vs = std::max(ws_.vsig[i], 2 * c);
  double dt = vs > 0 ? set_.cfl * H_[i] / vs : std::numeric_limits<double>::infinity();
  if (diffusion_) {
    // The global step's Delta t <= C Delta x^2 / D (next_dt) at this particle's own spacing: V_i =
    // 1/omega_i = V_d H_i^d / N_target where H_i solves the neighbour number (smoothing_length.hpp),
    // so Delta x = H_i (V_d / N_target)^(1/d), from the state alone (H_ is checkpointed).
    const double unit_ball = Dim == 1 ? 2.0 : Dim == 2 ? std::numbers::pi : 4.0 * std::numbers::pi / 3.0;
    dt = std::min(dt, diffusion_dt(fx_, H_[i] * std::pow(unit_ball / n_target_, 1.0 / Dim), Dim));
  }
  return set_.mixed_bins > 0 ? std::ldexp(dt, -mixed_slab(i)) : dt;
}

// A particle's record predicted (file comment) by h_state from the time of its primitives (the start
// of its step) and by h_geometry from the time of its geometry (the middle of its step), placed at x.
// A record of the start of the step predicted by half the step is the global step's prediction.
template <int Dim>
typename Meshless<Dim>::Pack Meshless<Dim>::predicted(const Pack& base, double h_state, double h_geometry,
                                                      const Vec3& x) const {
  Pack p = base;
  p.x = x;
  if (set_.order < 2) return p;
  const Grad& g = p.g;
  const double rho = p.w[0];
  double div = 0;
  for (int a = 0; a < Dim; ++a) {
    p.w[1 + a] -= h_state * g[(NQ - 1) * Dim + a] / rho;
    div += g[(1 + a) * Dim + a];
  }
  p.w[NQ - 1] *= std::exp(-(gamma_ - 1) * h_state * div);
  if (gravity_)  // the half-step kick of the global step's face states (predict)
    for (int a = 0; a < Dim; ++a) p.w[1 + a] += h_state * gravity_->g[a];
  if (h_geometry != 0) {
    const double f = std::exp(-h_geometry * div);
    p.w[0] *= f;
    p.w[NQ - 1] *= f;
  }
  p.c = sound(p.w);
  return p;
}

// MFV with individual steps: a pair's mass exchange over its step, dm (from o to p when positive),
// takes at most a tenth of the donor's mass, as GIZMO limits each pair's mass flux in MFV
// (hydra_evaluate.h, dmass_limiter): the mass only, the momentum and energy fluxes are left as they are.
// Returns 1 if it capped. A particle on a long step is drained by the fluxes of its neighbours' several
// shorter steps while its own state is predicted, not refreshed; at the far edge of an outflow buffer
// (outflow_buffer.hpp, outside the measured box) that took einfeldt_123's outermost particle to
// negative mass at t = 0.0082. With global steps every particle's step fits its own signal speed and
// its mass is refreshed each step, and the cap is not applied, so global runs keep their bits.
template <int Dim>
int Meshless<Dim>::cap_mass_exchange(std::uint32_t o, std::uint32_t p, double& dm) const {
  constexpr double kMaxFraction = 0.1;
  const double cap = kMaxFraction * m_[dm > 0 ? o : p];
  if (!(std::abs(dm) > cap)) return 0;
  dm = std::copysign(cap, dm);
  return 1;
}

// Folds particle i back into the box after a drift; a reflection reverses its momentum, drift
// velocity and pending momentum alike. Touches particle i only (the drift calls it in parallel);
// returns whether it was reflected.
template <int Dim>
bool Meshless<Dim>::fold_particle(std::size_t i) {
  Vec3 sgn{1, 1, 1};
  if (!dom_.fold(x_[i], &sgn, false)) return false;
  for (int a = 0; a < Dim; ++a) {
    p_[i][a] *= sgn[a];
    vdrift_[i][a] *= sgn[a];
    acc_[i][1 + a] *= sgn[a];
  }
  return true;
}

// The groups of active particles by bin: (bin, slot) pairs sorted, so a group's members are in index order.
// `which` ascending: a counting sort by bin keeps that order within a bin, the order a sort of the
// (bin, slot) pairs gives, in one pass instead of a sort (an interval's first tick has every particle).
inline std::vector<std::pair<int, std::uint32_t>> groups_by_bin(const std::vector<int>& b,
                                                                const std::vector<std::uint32_t>& which) {
  int top = 0;
  for (const std::uint32_t k : which) top = std::max(top, b[k]);
  std::vector<std::size_t> at(std::size_t(top) + 2, 0);
  for (const std::uint32_t k : which) ++at[std::size_t(b[k]) + 1];
  for (std::size_t q = 1; q < at.size(); ++q) at[q] += at[q - 1];
  std::vector<std::pair<int, std::uint32_t>> g(which.size());
  for (const std::uint32_t k : which) g[at[std::size_t(b[k])]++] = {b[k], k};
  return g;
}

// The starts of the steps of the active particles (all of them at the interval's start): bins, the
// geometry of each bin's particles at the middle of their step (the global step's half-step
// geometry), lists, the limiter and wake-up (a particle the limiter moves to a smaller bin has its
// geometry recomputed for it), the inactive neighbours predicted, gradients, fluxes.
template <int Dim>
void Meshless<Dim>::open_steps(Tick now, bool interval_start) {
  const std::size_t n = x_.size(), na = active_.size();
  const double c0 = cpu_seconds();
  const double t_now = tl_.time(now);
  xg_h_ = std::numeric_limits<double>::quiet_NaN();  // the positions moved since the last tick
  t_geometry_.resize(n);
  gathered_.flat.clear();
  gathered_.flat_tick.clear();
  gathered_.tick_same = true;
  gathered_.start.resize(na);
  gathered_.len.resize(na);
  const bool par = na >= kParallelMinActive;
  std::vector<int> b(na);
  std::vector<std::uint32_t> all(na);
#pragma omp parallel for schedule(static) if (par)
  for (std::size_t k = 0; k < na; ++k) {
    b[k] = tl_.bin_for(dt_limit(active_[k]));
    all[k] = std::uint32_t(k);
  }
  for (std::size_t k = 0; k < na; ++k) {  // the first failure in slot order, outside the threads
    if (b[k] < 0) fail(active_[k], "dt", dt_limit(active_[k]));
    b[k] = aligned_bin(now, b[k]);
  }
  auto geometry_of = [&](const std::vector<std::uint32_t>& which) {
    const auto g = groups_by_bin(b, which);
    std::vector<std::uint32_t> members, slots;
    for (std::size_t q = 0; q < g.size();) {
      std::size_t r = q;
      members.clear();
      slots.clear();
      for (; r < g.size() && g[r].first == g[q].first; ++r) {
        slots.push_back(g[r].second);
        members.push_back(active_[g[r].second]);
      }
      group_geometry(now, g[q].first, members, slots);
      q = r;
    }
  };
  geometry_of(all);
  if (!pending_switch_.empty()) throw std::logic_error("mfm: an entropy-switch candidate without a new geometry");
  // the symmetric lists, from the gather lists in slot order, one part per thread (the joins thread
  // their counting over the parts; the lists are the same for any number)
  const int nthp = na >= kParallelMinActive ? omp_get_max_threads() : 1;
  gathered_.glen.assign(na + 1, 0);
  for (std::size_t k = 0; k < na; ++k) gathered_.glen[k + 1] = gathered_.len[k];
  if (na == n) {  // every particle active: the lists are the gather lists and their transpose, read in place
    gathered_.at.resize(na);
    for (std::size_t k = 0; k < na; ++k) gathered_.at[k] = gathered_.tick_lists() + gathered_.start[k];
    // built in the global step's lists, which individual steps do not use after the set-up
    ap_.build_all_active(n, gathered_.at.data(), gathered_.glen, nthp, na >= kParallelMinActive, ws_.lists);
  } else {
    gathered_.part.resize(std::size_t(nthp));
#pragma omp parallel for schedule(static, 1) num_threads(nthp) if (nthp > 1)
    for (int t = 0; t < nthp; ++t) {
      ThreadPart<NeighbourEntry> own(gathered_.part[t]);  // not appended through the shared array (thread_part.hpp)
      auto& part = own.get();
      part.clear();
      for (std::size_t k = na * t / nthp; k < na * (t + 1) / nthp; ++k)
        part.insert(part.end(), gathered_.tick_lists() + gathered_.start[k],
                    gathered_.tick_lists() + gathered_.start[k] + gathered_.len[k]);
    }
    ap_.build(dom_, x_, active_, gathered_.part, gathered_.glen, nthp, n < kParallelMin ? 1 : omp_get_max_threads(),
              na >= kParallelMinActive, [&](std::size_t j) { return H_[j]; });
  }
  // the limiter over the lists until no bin changes (an active neighbour's new bin, an inactive one's
  // current bin); the particles it moves get their geometry again. Each pass reads the last pass's
  // bins (threaded): b_k -> max(b_k, aligned(b_j - 2)) is monotone, so passes in any order end at the
  // same bins, the least ones that satisfy every pair.
  const std::vector<int> b_cfl = b;
  std::vector<int> b_next(na);
  for (bool changed = set_.timestep_limiter; changed;) {
    changed = false;
#pragma omp parallel for schedule(static) reduction(|| : changed) if (par)
    for (std::size_t k = 0; k < na; ++k) {
      int v = b[k];
      for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
        const std::uint32_t j = neighbour_index(ap_.nb[e]);
        const int bj = is_active_[j] ? b[ap_.slot[j]] : bins_.bin(j);
        if (v < bj - TimeLine::kLimiterBins) v = aligned_bin(now, bj - TimeLine::kLimiterBins);
      }
      changed = changed || v != b[k];
      b_next[k] = v;
    }
    if (changed) b.swap(b_next);
  }
  std::vector<std::uint32_t> moved;
  for (std::size_t k = 0; k < na; ++k)
    if (b[k] != b_cfl[k]) moved.push_back(std::uint32_t(k));
#pragma omp parallel for schedule(static) if (par)
  for (std::size_t k = 0; k < na; ++k) bins_.start_step(active_[k], now, b[k]);
  if (!moved.empty()) geometry_of(moved);
  if (set_.timestep_limiter && !interval_start) {
    // the candidates per thread, joined and sorted: the same list for any number of threads
    const int nth = par ? omp_get_max_threads() : 1;
    if (int(wake_parts_.size()) < nth) wake_parts_.resize(std::size_t(nth));
#pragma omp parallel num_threads(nth) if (par)
    {
      ThreadPart<std::pair<std::uint32_t, int>> part(wake_parts_[std::size_t(omp_get_thread_num())]);
      auto& out = part.get();
      out.clear();
#pragma omp for schedule(static)
      for (std::size_t k = 0; k < na; ++k) {
        const int bi = bins_.bin(active_[k]) - TimeLine::kLimiterBins;
        for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
          const std::uint32_t j = neighbour_index(ap_.nb[e]);
          if (!is_active_[j] && bins_.bin(j) < bi) out.push_back({j, bi});
        }
      }
    }
    std::vector<std::pair<std::uint32_t, int>> need;
    for (int t = 0; t < nth; ++t) {
      const auto& part = wake_parts_[std::size_t(t)];
      need.insert(need.end(), part.begin(), part.end());
    }
    std::sort(need.begin(), need.end());
    for (std::size_t q = 0; q < need.size(); ++q) {
      if (q + 1 < need.size() && need[q + 1].first == need[q].first) continue;  // the largest bin of j
      if (bins_.wake(need[q].first, now, need[q].second)) ++woken_;
    }
  }
  const double c1 = cpu_seconds();
  sec_geometry_ += c1 - c0;
  // gradients, bin by bin at the geometry's time: the inactive neighbours predicted to it
  {
    std::vector<std::uint32_t> sorted(na);
    for (std::size_t k = 0; k < na; ++k) sorted[k] = std::uint32_t(k);
    const auto g = groups_by_bin(b, sorted);
    std::vector<std::uint32_t> members, begin, end, seen;
    for (std::size_t q = 0; q < g.size();) {
      std::size_t r = q;
      members.clear();
      // this group's lists read in place in flat
      begin.clear();
      end.clear();
      seen.clear();
      for (; r < g.size() && g[r].first == g[q].first; ++r) {
        const std::uint32_t k = g[r].second;
        members.push_back(active_[k]);
        begin.push_back(gathered_.start[k]);
        end.push_back(gathered_.start[k] + gathered_.len[k]);
        const auto s0 = gathered_.flat.begin() + gathered_.start[k];
        if (na == n) continue;  // no inactive neighbour to predict
        for (auto e = s0; e != s0 + gathered_.len[k]; ++e) {
          const std::uint32_t j = neighbour_index(*e);
          if (!is_active_[j]) is_active_[j] = 2, seen.push_back(j);  // marked as seen until below
        }
      }
      const double h = 0.5 * tl_.span(now, now + TimeLine::step_ticks(g[q].first)), tg = t_now + h;
#pragma omp parallel for schedule(static) if (seen.size() >= kParallelMinActive)
      for (std::size_t s = 0; s < seen.size(); ++s) {
        const std::uint32_t j = seen[s];
        ws_.pk[j] = predicted(base_[j], t_now - tl_.time(bins_.begin(j)), tg - t_geometry_[j], x_[j]);
      }
      for (const std::uint32_t j : seen) is_active_[j] = 0;
      group_positions(h);
      gradients(xg_, H_, ws_, &members, begin.data(), end.data(), gathered_.flat.data());
      q = r;
    }
  }
#pragma omp parallel for schedule(static) if (par)
  for (std::size_t k = 0; k < na; ++k) base_[active_[k]] = ws_.pk[active_[k]];
  const double c2 = cpu_seconds();
  sec_gradients_ += c2 - c1;
  active_fluxes(now);
  sec_fluxes_ += cpu_seconds() - c2;
  if (diffusion_) sec_fluxes_ -= take_pair_diffusion_seconds();
}

template <int Dim>
double Meshless<Dim>::advance_individual(double t_stop) {
  const std::size_t n = x_.size();
  const double c0 = cpu_seconds();
  if (!tl_.started() || tl_.at_end()) {
    // a new interval: every particle starts a step at its tick 0
    if (ws_.vsig.size() != n) throw std::logic_error("mfm: signal speeds out of step with the particles");
    double dt_min = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) dt_min = std::min(dt_min, dt_limit(i));
    tl_.start(t_, TimeLine::interval_end(t_, t_stop, dt_min));
    bins_.resize(n);
    acc_.assign(n, Cons{});
    if (mfv_tracer()) acc_tracer_.assign(n, 0.0);
    base_.resize(n);
    vdrift_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) vdrift_[i][a] = a < Dim ? p_[i][a] / m_[i] : 0.0;
    for (const std::uint32_t f : frozen_) vdrift_[f] = Vec3{0, 0, 0};  // held where it is
    active_.resize(n);
    for (std::size_t i = 0; i < n; ++i) active_[i] = std::uint32_t(i);
    is_active_.assign(n, 1);
    ap_.slot.resize(n);
    for (std::size_t i = 0; i < n; ++i) ap_.slot[i] = std::uint32_t(i);
    sec_update_ += cpu_seconds() - c0;
    open_steps(0, true);
    updates_ += std::int64_t(n);
    active_updates_ += std::int64_t(n);
  } else if (t_stop < tl_.t_end()) {  // a later stop is fine: the interval ends short of it
    throw std::logic_error("mfm: the next output moved before the end of the time-bin interval");
  }
  const double c1 = cpu_seconds();
  // the wall layer's flags, from frozen_ (kept by the set-up, a restart and the outflow's removals)
  frozen_flag_.assign(frozen_.empty() ? 0 : n, 0);
  for (const std::uint32_t f : frozen_) frozen_flag_[f] = 1;
  const Tick now0 = tl_.now(), now = bins_.next_tick();
  const double dt = tl_.span(now0, now);
  tl_.set_now(now);
  const double t_prev = t_;
  t_ = tl_.time(now);
  std::int64_t folds = 0;
#pragma omp parallel for schedule(static) reduction(+ : folds) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    if (gravity_ && (frozen_flag_.empty() || !frozen_flag_[i])) {  // free fall between its kicks (close_steps)
      for (int a = 0; a < Dim; ++a) {
        x_[i][a] += dt * (vdrift_[i][a] + 0.5 * dt * gravity_->g[a]);
        vdrift_[i][a] += dt * gravity_->g[a];
      }
    } else {
      for (int a = 0; a < Dim; ++a) x_[i][a] += dt * vdrift_[i][a];
    }
    folds += fold_particle(i);
  }
  wall_reflections_ += folds;
  bins_.active_set(now, active_);
  is_active_.assign(n, 0);
  ap_.slot.resize(n);
  for (std::size_t k = 0; k < active_.size(); ++k) {
    is_active_[active_[k]] = 1;
    ap_.slot[active_[k]] = std::uint32_t(k);
  }
  close_steps(now, now == TimeLine::kTicks);
  health_check(&active_);  // only the active particles' conserved states changed
  sec_update_ += cpu_seconds() - c1;
  const bool last = now == TimeLine::kTicks;
  if (!last) {
    open_steps(now, false);
    updates_ += std::int64_t(active_.size());
    active_updates_ += std::int64_t(active_.size());
  }
  ++steps_;
  if (last) {
    ++sync_points_;
    dt_next_ = t_ - t_prev;
    remove_outflowed();
  } else {
    dt_next_ = tl_.span(now, bins_.next_tick());
  }
  return t_;
}

}  // namespace
}  // namespace hb::mfm
