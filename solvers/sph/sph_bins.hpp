// The step with individual time steps (timestep=individual): GADGET-2's scheme (Springel 2005, MNRAS
// 364, 1105, the time-integration section) on the integer timeline of solvers/common/time_bins.hpp.
//
// Each particle takes KDK steps of its own bin: the opening half kick at the start of its step, the
// closing one at its end, with the rates of a force evaluation at that end. Every system step (from
// one tick where some particle is active to the next) drifts all positions with their half-kicked
// velocities and predicts every particle's velocity and u (or A) to the current time; only the
// active particles get a density pass and forces. An inactive neighbour is seen at its state of its
// last density pass predicted along its own div v (rho ~ exp(-div v dt), H ~ exp(div v dt / d), as
// GADGET-2's drift and SWIFT's hydro_predict_extra do), with its predicted velocity and u.
//
// Pairs: an active particle's symmetric list {j' : r < max(H_i, H_j)} is its own gather list joined
// with the particles whose (predicted) support holds it, found by one query of every particle into a
// grid of the active ones. The force on an active particle is the one the global scheme gives. With
// reactions=gadget2 its inactive partners are not kicked by the reaction now (they get their own
// force when active), so momentum and energy are conserved only to the time-integration error, as in
// GADGET-2; with reactions=exchanged (the default) each pair is integrated on the smaller of its two
// steps and its impulses enter both particles at once (sph_exchange.hpp).
//
// Bins: the largest power-of-two step not above C H_i / v_sig,i, no larger than limiter_ratio (4 by
// default, as SWIFT's; settings.hpp has what 2 does) times any neighbour's (Saitoh & Makino 2009); a
// neighbour of an active particle whose step is more than that ratio times the new one is woken
// (Durier & Dalla Vecchia 2012): its step is cut to the next boundary of the allowed bin and its
// opening kick corrected to the new midpoint (time_bins.hpp).
// Part of the one translation unit sph_solver.cpp, which includes it once, in its order.
#pragma once
#include "solvers/sph/sph_class.hpp"

namespace hb::sph {
namespace {

template <int Dim>
double Sph<Dim>::dt_limit(std::size_t i) const {
  // H_ is the support of the particle's last density pass (= ws_.pk[i].H then), and a checkpoint holds it
  double dt = vsig_[i] > 0 ? set_.cfl * H_[i] / vsig_[i] : std::numeric_limits<double>::infinity();
  if (diffusion_) {
    // the global step's Delta t <= C Delta x^2 / D (next_dt) at this particle's own spacing: with
    // N_target = V_d H^d n (interactions.hpp), Delta x = n^(-1/d) = H (V_d / N_target)^(1/d)
    dt = std::min(dt, diffusion_dt(fx_, H_[i] * std::pow(unit_ball_volume(Dim) / n_target_, 1.0 / Dim), Dim));
  }
  return set_.mixed_bins > 0 ? std::ldexp(dt, -mixed_slab(i)) : dt;
}

template <int Dim>
int Sph<Dim>::mixed_slab(std::size_t i) const {
  const int k = int(std::floor((set_.mixed_bins + 1) * (x_[i][0] - dom_.lo[0]) / dom_.L[0]));
  return std::clamp(k, 0, set_.mixed_bins);
}

// Every particle starts a step at tick 0 of a new interval: bins from their limits, the limiter over
// all pairs within max(H_i, H_j) until no bin changes, then the opening kicks.
template <int Dim>
void Sph<Dim>::open_interval() {
  const std::size_t n = x_.size();
  bins_.resize(n);
  std::vector<int> b(n);
  for (std::size_t i = 0; i < n; ++i) {
    b[i] = tl_.bin_for(dt_limit(i));
    if (b[i] < 0) fail(i, "dt", dt_limit(i));
  }
  // gather pairs {j' : r < H_i}; each pair is used both ways, so the relation is max(H_i, H_j)
  CellGrid grid;
  build_search_grid(grid, x_, H_);
  std::vector<std::uint32_t> off(n + 1, 0);
  std::vector<NeighbourEntry> nb;
  for (std::size_t i = 0; i < n; ++i) {
    const double R2 = H_[i] * H_[i];
    grid.gather(x_[i], H_[i], [&](std::uint32_t j, std::uint8_t code) {
      const Vec3 d = dom_.displacement(x_[i], x_[j], code);
      if (j != i && dot(d, d) < R2) nb.push_back(pack_neighbour(j, code));
    });
    off[i + 1] = std::uint32_t(nb.size());
  }
  for (bool changed = set_.timestep_limiter; changed;) {
    changed = false;
    for (std::size_t i = 0; i < n; ++i)
      for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
        const std::uint32_t j = neighbour_index(nb[k]);
        if (b[j] < b[i] - set_.limiter_bins()) b[j] = b[i] - set_.limiter_bins(), changed = true;
        if (b[i] < b[j] - set_.limiter_bins()) b[i] = b[j] - set_.limiter_bins(), changed = true;
      }
  }
  std::int64_t floors = 0;
  for (std::size_t i = 0; i < n; ++i) bins_.start_step(i, 0, b[i]);
  if (exchanged()) {
    kmid_.resize(n);
    for (std::size_t i = 0; i < n; ++i) kmid_[i] = bins_.mid(i);
    inflight_.clear();
    vsig_nb_.assign(n, 0.0);  // every particle active at tick 0 reads its own
    exchange_open_interval(off, nb, floors);
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const double h = tl_.span(0, bins_.mid(i));
      for (int a = 0; a < Dim; ++a) v_[i][a] += h * acc_[i][a];
      s_[i] = positive(s_[i], h * ds_[i], floors);
    }
  }
  floors_ += floors;
  pk_base_ = ws_.pk;
  divv_base_ = ws_.divv;
}

// Every particle's velocity and u (or A) predicted to t_ from its kicked state and last rates, and
// the inactive particles' Parts from their last density pass predicted to t_ (file comment).
template <int Dim>
void Sph<Dim>::predict_all() {
  const std::size_t n = x_.size();
  const double gm1 = gamma_ - 1;
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t j = 0; j < n; ++j) {
    std::int64_t dummy = 0;
    const double h = t_ - tl_.time(kick_mid(j));
    Vec3 vp = v_[j];
    for (int a = 0; a < Dim; ++a) vp[a] += h * acc_[j][a];
    vp_[j] = vp;
    sp_[j] = positive(s_[j], h * ds_[j], dummy);
  }
  if (exchanged()) predict_inflight();
  for (std::size_t k = 0; k < frozen_.size(); ++k) {
    vp_[frozen_[k]] = held_[k].v;
    sp_[frozen_[k]] = held_[k].s;
  }
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t j = 0; j < n; ++j) {
    if (is_active_[j]) continue;
    Part p = pk_base_[j];
    const double dt = t_ - tl_.time(bins_.begin(j)), divv = divv_base_[j];
    const double rho = p.rho * std::exp(-divv * dt);
    p.H = p.H * std::exp(divv * dt / Dim);
    p.v = vp_[j];
    const double s = sp_[j];
    if (psph()) {
      const double xw_base = p.xw;
      p.xw = gm1 * m_[j] * s;
      // the smoothed pressure follows the compression only: it is a sum over the neighbours' u, which
      // a cold particle beside a hot one does not share (scaling it by the particle's own u, which a
      // hot neighbour raises by orders of magnitude within a step, blows it up)
      p.y = p.y * (rho / p.rho);
      // ... and, where the pairs' heat reaches it while inactive (reactions=exchanged), its own term of
      // the sum, x_j W(0, H_j): without it x_j / y_j, and with it the pair's force and heating, would
      // grow in proportion to u_j, which they raise (a cold particle beside the Sedov blast runs away)
      if (exchanged()) p.y += (p.xw - xw_base) * kernel_.norm(p.H) * (1 - da_eps_) * kernel_.f(0.0);
      p.P = p.y;
      p.c = std::sqrt(gamma_ * gm1 * std::max(s, 0.0));
    } else {
      p.y = rho;
      p.P = s * std::pow(rho, gamma_);
      p.c = std::sqrt(gamma_ * std::max(p.P, 0.0) / rho);
    }
    p.rho = rho;
    p.u = u_from(s, rho);
    ws_.pk[j] = p;
  }
}

// The closing kicks of the active particles; unless the interval ends, their new bins (limiter),
// the wake-up of their neighbours, and the opening kicks.
template <int Dim>
void Sph<Dim>::close_and_reopen(Tick now, bool last) {
  const std::size_t na = active_.size();
  std::int64_t floors = 0;
  if (exchanged()) exchange_close(floors);
  const bool par = na >= kParallelMinActive;
  std::int64_t fl = 0;
#pragma omp parallel for schedule(static) reduction(+ : fl) if (par)
  for (std::size_t k = 0; k < na; ++k) {
    const std::uint32_t i = active_[k];
    if (!exchanged()) {
      const double h = t_ - tl_.time(bins_.mid(i));
      for (int a = 0; a < Dim; ++a) v_[i][a] += h * acc_[i][a];
      s_[i] = positive(s_[i], h * ds_[i], fl);
    }
    pk_base_[i] = ws_.pk[i];
    divv_base_[i] = ws_.divv[i];
    divv_old_[i] = ws_.divv[i];
  }
  floors += fl;
  if (!last) {
    std::vector<int> b(na);
#pragma omp parallel for schedule(static) if (par)
    for (std::size_t k = 0; k < na; ++k) b[k] = tl_.bin_for(dt_limit(active_[k]));
    for (std::size_t k = 0; k < na; ++k)  // the first failure in slot order, outside the threads
      if (b[k] < 0) fail(active_[k], "dt", dt_limit(active_[k]));
    // the limiter: within limiter_ratio (4) of every neighbour's step (an active neighbour's new one)
    std::vector<int> lim(b);
#pragma omp parallel for schedule(static) if (par && set_.timestep_limiter)
    for (std::size_t k = 0; k < na; ++k) {
      if (!set_.timestep_limiter) continue;
      for (std::uint32_t e = al_.off[k]; e < al_.off[k + 1]; ++e) {
        const std::uint32_t j = neighbour_index(al_.nb[e]);
        const int bj = is_active_[j] ? b[al_.slot[j]] : bins_.bin(j);
        lim[k] = std::max(lim[k], bj - set_.limiter_bins());
      }
    }
#pragma omp parallel for schedule(static) if (par)
    for (std::size_t k = 0; k < na; ++k) bins_.start_step(active_[k], now, lim[k]);
    // the wake-up: a neighbour whose step is more than limiter_ratio times an active particle's new one
    // (the candidates sorted, then one pass in index order, so the result does not depend on threads)
    std::vector<std::pair<std::uint32_t, int>>& need = wake_need_;
    const int nth = par ? omp_get_max_threads() : 1;
    if (int(wake_parts_.size()) < nth) wake_parts_.resize(std::size_t(nth));
#pragma omp parallel num_threads(nth) if (par && set_.timestep_limiter)
    {
      ThreadPart<std::pair<std::uint32_t, int>> part(wake_parts_[std::size_t(omp_get_thread_num())]);
      auto& out = part.get();
      out.clear();
#pragma omp for schedule(static)
      for (std::size_t k = 0; k < na; ++k) {
        if (!set_.timestep_limiter) continue;
        const int bi = bins_.bin(active_[k]) - set_.limiter_bins();
        for (std::uint32_t e = al_.off[k]; e < al_.off[k + 1]; ++e) {
          const std::uint32_t j = neighbour_index(al_.nb[e]);
          if (bins_.bin(j) < bi) out.push_back({j, bi});
        }
      }
    }
    need.clear();
    for (int t = 0; t < nth; ++t) {
      const auto& part = wake_parts_[std::size_t(t)];
      need.insert(need.end(), part.begin(), part.end());
    }
    std::sort(need.begin(), need.end());
    for (std::size_t q = 0; q < need.size(); ++q) {
      if (q + 1 < need.size() && need[q + 1].first == need[q].first) continue;  // the largest bin of j
      const std::uint32_t j = need[q].first;
      const Tick mid_old = bins_.mid(j);
      const bool inactive = bins_.begin(j) < now;
      if (!bins_.wake(j, now, need[q].second)) continue;
      ++woken_;
      // an active particle has not had its opening kick yet; with reactions=exchanged the partners took
      // the same opening impulses, so cutting them for the woken particle alone would break momentum
      // conservation (sph_exchange.hpp)
      if (!inactive || exchanged()) continue;
      const double h = tl_.time(bins_.mid(j)) - tl_.time(mid_old);  // the opening kick to the new midpoint
      for (int a = 0; a < Dim; ++a) v_[j][a] += h * acc_[j][a];
      s_[j] = positive(s_[j], h * ds_[j], floors);
    }
    if (exchanged()) {
      for (std::uint32_t i : active_) kmid_[i] = bins_.mid(i);
      exchange_open(now, kernel_, pair_params(), floors);
      exchange_reactions(floors);
      renew_inflight();
    } else {
      for (std::size_t k = 0; k < na; ++k) {
        const std::uint32_t i = active_[k];
        const double h = tl_.span(now, bins_.mid(i));
        for (int a = 0; a < Dim; ++a) v_[i][a] += h * acc_[i][a];
        s_[i] = positive(s_[i], h * ds_[i], floors);
      }
    }
  } else if (exchanged()) {
    if (!reactions_.empty()) throw std::logic_error("sph: an inactive particle at the end of a time-bin interval");
    inflight_.clear();
  }
  floors_ += floors;
  hold_frozen_state();
}

// The frozen wall layer (sph_class.hpp, effects) with individual steps: its state is taken at the
// start of each system step and put back after the drift and the kicks (its partners' shares and
// its own kicks are dropped), and its predicted state is the held one.
template <int Dim>
void Sph<Dim>::capture_frozen_state() {
  held_.resize(frozen_.size());
  for (std::size_t k = 0; k < frozen_.size(); ++k) {
    const std::uint32_t i = frozen_[k];
    held_[k] = {x_[i], v_[i], s_[i]};
  }
}

template <int Dim>
void Sph<Dim>::hold_frozen_state() {
  for (std::size_t k = 0; k < frozen_.size(); ++k) {
    const std::uint32_t i = frozen_[k];
    x_[i] = held_[k].x;
    v_[i] = held_[k].v;
    s_[i] = held_[k].s;
  }
}

template <int Dim>
double Sph<Dim>::advance_individual(double t_stop) {
  if (!(t_ < t_stop)) return t_;
  if (!tl_.started() || tl_.at_end()) {
    double dt_min = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < x_.size(); ++i) dt_min = std::min(dt_min, dt_limit(i));
    tl_.start(t_, TimeLine::interval_end(t_, t_stop, dt_min));
    open_interval();
  } else if (t_stop < tl_.t_end()) {  // a later stop is fine: the interval ends short of it
    throw std::logic_error("sph: the next output moved before the end of the time-bin interval");
  }
  const std::size_t n = x_.size();
  const double c0 = cpu_seconds();
  const Tick now0 = tl_.now(), now = bins_.next_tick();
  const double dt = tl_.span(now0, now);
  std::int64_t folds = 0;
  // drift every particle; then predict velocities and u (or A) to the new time
  fit(vp_, n);
  fit(sp_, n);
  tl_.set_now(now);
  const double t_prev = t_;
  t_ = tl_.time(now);
  capture_frozen_state();
  if (gravity_) {
    // in free fall: v_ is the velocity at the particle's kick midpoint, and g the part of its rate
    // known to hold over the whole step, so the system step's drift takes v_ + g (t_m - t_kick) at
    // the system step's midpoint t_m. Over a particle's own step the drifts sum to the KDK drift (the
    // extra terms' mean is zero); between its kicks its neighbours see it on its parabola, not its
    // chord (a uniform box falls as one to round-off in mixed bins).
    const Vec3 g = gravity_->g;
    const double tm = 0.5 * (t_prev + t_);
#pragma omp parallel for schedule(static) reduction(+ : folds) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      const double lag = dt * (tm - tl_.time(kick_mid(i)));
      for (int a = 0; a < Dim; ++a) x_[i][a] += dt * v_[i][a] + lag * g[a];
      folds += dom_.fold(x_[i], &v_[i]);
    }
  } else {
#pragma omp parallel for schedule(static) reduction(+ : folds) if (n >= kParallelMin)
    for (std::size_t i = 0; i < n; ++i) {
      for (int a = 0; a < Dim; ++a) x_[i][a] += dt * v_[i][a];
      folds += dom_.fold(x_[i], &v_[i]);
    }
  }
  wall_reflections_ += folds;
  hold_frozen_state();
  bins_.active_set(now, active_);
  is_active_.assign(n, 0);
  al_.slot.resize(n);
  for (std::size_t k = 0; k < active_.size(); ++k) {
    is_active_[active_[k]] = 1;
    al_.slot[active_[k]] = std::uint32_t(k);
  }
  predict_all();
  const double c1 = cpu_seconds();
  sec_update_ += c1 - c0;
  density(x_, vp_, sp_, H_, ws_, &active_);
#pragma omp parallel for schedule(static) if (active_.size() >= kParallelMinActive)
  for (std::size_t k = 0; k < active_.size(); ++k) alpha_of(active_[k], tl_.span(bins_.begin(active_[k]), now), ws_);
  {
    // the gather lists as the density pass left them (it threads as this does)
    const std::size_t na = active_.size();
    const int nth = na < kParallelMinActive ? 1 : omp_get_max_threads();
    al_.build(dom_, x_, active_, ws_.parts, ws_.goff, nth, n < kParallelMin ? 1 : omp_get_max_threads(),
              na >= kParallelMinActive, [&](std::size_t j) { return ws_.pk[j].H; });
  }
  const double c2 = cpu_seconds();
  sec_density_ += c2 - c1;
  const Kernel kernel = kernel_;
  const PairParams pp = pair_params();
  const std::size_t na = active_.size();
  if (exchanged()) {
    exchange_forces(kernel, pp);
  } else {
#pragma omp parallel for schedule(dynamic, 16) if (na >= kParallelMinActive)
    for (std::size_t k = 0; k < na; ++k)
      force_on(active_[k], x_, ws_, al_.nb.data() + al_.off[k], al_.nb.data() + al_.off[k + 1], kernel, pp);
  }
  double c3 = cpu_seconds();
  sec_forces_ += c3 - c2;
  if (gravity_) {  // g joins the active particles' rates: both half kicks and their prediction carry it
    const Vec3 g = gravity_->g;
    for (std::uint32_t i : active_)
      for (int a = 0; a < Dim; ++a) acc_[i][a] += g[a];
    const double c = cpu_seconds();
    sec_gravity_ += c - c3;
    c3 = c;
  }
  if (diffusion_in_pairs_) sec_forces_ -= take_pair_diffusion_seconds();
  close_and_reopen(now, now == TimeLine::kTicks);
  ++steps_;
  updates_ += std::int64_t(na);
  active_updates_ += std::int64_t(na);
  dt_next_ = now == TimeLine::kTicks ? t_ - t_prev : tl_.span(now, bins_.next_tick());
  if (now == TimeLine::kTicks) ++sync_points_;
  sec_update_ += cpu_seconds() - c3;
  if (diffusion_in_pairs_) sec_update_ -= take_pair_diffusion_seconds();  // the opening kicks' pairs
  health_check();
  return t_;
}

}  // namespace
}  // namespace hb::sph
