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
  const double dt = vs > 0 ? set_.cfl * H_[i] / vs : std::numeric_limits<double>::infinity();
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
  if (h_geometry != 0) {
    const double f = std::exp(-h_geometry * div);
    p.w[0] *= f;
    p.w[NQ - 1] *= f;
  }
  p.c = sound(p.w);
  return p;
}

// Folds particle i back into the box after a drift; a reflection reverses its momentum, drift
// velocity and pending momentum alike.
template <int Dim>
void Meshless<Dim>::fold_particle(std::size_t i) {
  Vec3 sgn{1, 1, 1};
  if (!dom_.fold(x_[i], &sgn, false)) return;
  ++wall_reflections_;
  for (int a = 0; a < Dim; ++a) {
    p_[i][a] *= sgn[a];
    vdrift_[i][a] *= sgn[a];
    acc_[i][1 + a] *= sgn[a];
  }
}

// The ends of the steps of the active particles: accumulated fluxes applied, the entropy switch
// (as the global step), the trapezoidal position correction.
template <int Dim>
void Meshless<Dim>::close_steps(Tick now) {
  std::int64_t switched = 0;
  for (const std::uint32_t i : active_) {
    const double dt = tl_.span(bins_.begin(i), now);
    const double u0 = u_of(i);
    Cons& d = acc_[i];
    if (set_.motion == FaceMotion::mfv) m_[i] += d[0];
    for (int a = 0; a < Dim; ++a) p_[i][a] += d[1 + a];
    E_[i] += d[Dim + 1];
    d = Cons{};
    if (set_.entropy_switch) switched += apply_entropy_switch(i, u0, dt);
    for (int a = 0; a < Dim; ++a) {
      const double v1 = p_[i][a] / m_[i];
      x_[i][a] += 0.5 * dt * (v1 - vdrift_[i][a]);
      vdrift_[i][a] = v1;
    }
    fold_particle(i);
  }
  entropy_uses_ += switched;
}

// The geometry of the active particles of one bin (`members`, with their slots in the active set) at
// the middle of their step, positions drifted there; their gather lists appended to gathered_.
template <int Dim>
void Meshless<Dim>::group_geometry(Tick now, int bin, const std::vector<std::uint32_t>& members,
                                   const std::vector<std::uint32_t>& slots) {
  const std::size_t n = x_.size(), nm = members.size();
  const double h = 0.5 * tl_.span(now, now + TimeLine::step_ticks(bin)), tg = tl_.time(now) + h;
  group_positions(h);
  compute_geometry(xg_, H_, ws_, &members);
  const int nth = nm < kParallelMinActive ? 1 : omp_get_max_threads();  // as compute_geometry chose
  for (int t = 0; t < nth; ++t) {
    std::size_t pos = 0;
    for (std::size_t m = nm * t / nth; m < nm * (t + 1) / nth; ++m) {
      const std::uint32_t k = slots[m], len = ws_.goff[m + 1];
      gathered_.start[k] = std::uint32_t(gathered_.flat.size());
      gathered_.len[k] = len;
      gathered_.flat.insert(gathered_.flat.end(), ws_.parts[t].begin() + pos, ws_.parts[t].begin() + pos + len);
      pos += len;
    }
  }
  for (const std::uint32_t i : members) {
    t_geometry_[i] = tg;
    Prim& q = ws_.pk[i].w;
    const double rho = m_[i] / ws_.vol[i];
    q[0] = rho;
    double v2 = 0;
    for (int a = 0; a < Dim; ++a) {
      q[1 + a] = p_[i][a] / m_[i];
      v2 += q[1 + a] * q[1 + a];
    }
    q[NQ - 1] = (gamma_ - 1) * rho * (E_[i] / m_[i] - 0.5 * v2);
    ws_.pk[i].c = std::sqrt(gamma_ * std::max(q[NQ - 1], 0.0) / rho);
  }
  (void)n;
}

// Every particle drifted by h from now (folded as the global step's half-step positions) into xg_.
template <int Dim>
void Meshless<Dim>::group_positions(double h) {
  const std::size_t n = x_.size();
  xg_.resize(n);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t j = 0; j < n; ++j) {
    Vec3 y = x_[j];
    for (int a = 0; a < Dim; ++a) y[a] += h * vdrift_[j][a];
    dom_.fold(y, nullptr, true);
    xg_[j] = y;
  }
}

// The groups of active particles by bin: (bin, slot) pairs sorted, so a group's members are in index order.
inline std::vector<std::pair<int, std::uint32_t>> groups_by_bin(const std::vector<int>& b,
                                                                const std::vector<std::uint32_t>& which) {
  std::vector<std::pair<int, std::uint32_t>> g;
  g.reserve(which.size());
  for (const std::uint32_t k : which) g.push_back({b[k], k});
  std::sort(g.begin(), g.end());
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
  t_geometry_.resize(n);
  gathered_.flat.clear();
  gathered_.start.resize(na);
  gathered_.len.resize(na);
  std::vector<int> b(na);
  std::vector<std::uint32_t> all(na);
  for (std::size_t k = 0; k < na; ++k) {
    const double dt = dt_limit(active_[k]);
    b[k] = tl_.bin_for(dt);
    if (b[k] < 0) fail(active_[k], "dt", dt);
    b[k] = aligned_bin(now, b[k]);
    all[k] = std::uint32_t(k);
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
  // the symmetric lists, from the gather lists in slot order
  gathered_.part.resize(1);
  auto& part = gathered_.part[0];
  part.clear();
  gathered_.glen.assign(na + 1, 0);
  for (std::size_t k = 0; k < na; ++k) {
    part.insert(part.end(), gathered_.flat.begin() + gathered_.start[k],
                gathered_.flat.begin() + gathered_.start[k] + gathered_.len[k]);
    gathered_.glen[k + 1] = gathered_.len[k];
  }
  if (na == n)  // every particle active: the lists are the gather lists and their transpose
    ap_.build_all_active(n, gathered_.part, gathered_.glen, 1, na >= kParallelMinActive);
  else
    ap_.build(dom_, x_, active_, gathered_.part, gathered_.glen, 1, n < kParallelMin ? 1 : omp_get_max_threads(),
              na >= kParallelMinActive, [&](std::size_t j) { return H_[j]; });
  // the limiter over the lists until no bin changes (an active neighbour's new bin, an inactive one's
  // current bin); the particles it moves get their geometry again
  const std::vector<int> b_cfl = b;
  for (bool changed = set_.timestep_limiter; changed;) {
    changed = false;
    for (std::size_t k = 0; k < na; ++k)
      for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
        const std::uint32_t j = neighbour_index(ap_.nb[e]);
        const int bj = is_active_[j] ? b[ap_.slot[j]] : bins_.bin(j);
        if (b[k] < bj - TimeLine::kLimiterBins) b[k] = aligned_bin(now, bj - TimeLine::kLimiterBins), changed = true;
      }
  }
  std::vector<std::uint32_t> moved;
  for (std::size_t k = 0; k < na; ++k) {
    if (b[k] != b_cfl[k]) moved.push_back(std::uint32_t(k));
    bins_.start_step(active_[k], now, b[k]);
  }
  if (!moved.empty()) geometry_of(moved);
  if (set_.timestep_limiter && !interval_start) {
    std::vector<std::pair<std::uint32_t, int>> need;
    for (std::size_t k = 0; k < na; ++k) {
      const int bi = bins_.bin(active_[k]) - TimeLine::kLimiterBins;
      for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
        const std::uint32_t j = neighbour_index(ap_.nb[e]);
        if (!is_active_[j] && bins_.bin(j) < bi) need.push_back({j, bi});
      }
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
    std::vector<std::uint32_t> members, off, seen;
    for (std::size_t q = 0; q < g.size();) {
      std::size_t r = q;
      members.clear();
      off.assign(1, 0);
      std::vector<NeighbourEntry>& nb = gathered_.part[0];  // reused: this group's lists back to back
      nb.clear();
      seen.clear();
      for (; r < g.size() && g[r].first == g[q].first; ++r) {
        const std::uint32_t k = g[r].second;
        members.push_back(active_[k]);
        const auto s0 = gathered_.flat.begin() + gathered_.start[k];
        nb.insert(nb.end(), s0, s0 + gathered_.len[k]);
        off.push_back(std::uint32_t(nb.size()));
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
      gradients(xg_, H_, ws_, &members, off.data(), nb.data());
      q = r;
    }
  }
  for (const std::uint32_t i : active_) base_[i] = ws_.pk[i];
  const double c2 = cpu_seconds();
  sec_gradients_ += c2 - c1;
  active_fluxes(now);
  sec_fluxes_ += cpu_seconds() - c2;
}

// One flux per pair with an active side (file comment), then the accumulators in one serial pass.
template <int Dim>
void Meshless<Dim>::active_fluxes(Tick now) {
  const std::size_t na = active_.size(), ne = ap_.nb.size();
  // Each active particle's record at the middle of its own step, once: every pair in which it has
  // the smaller step (all of them on an interval's first tick but those across bins) takes it from here.
  fit(own_pk_, na);
  auto at_face = [&](std::uint32_t i, double tf) {
    Vec3 y = x_[i];
    const double h = tf - tl_.time(now);
    for (int a = 0; a < Dim; ++a) y[a] += h * vdrift_[i][a];
    return predicted(base_[i], tf - tl_.time(bins_.begin(i)), tf - t_geometry_[i], y);
  };
#pragma omp parallel for schedule(static) if (na >= kParallelMinActive)
  for (std::size_t k = 0; k < na; ++k) {
    const std::uint32_t i = active_[k];
    own_pk_[k] = at_face(i, tl_.time(now) + 0.5 * tl_.span(now, bins_.end(i)));
  }
  // The flux of pair (o, p through image `code`) times the pair's step, in the orientation of o (the
  // pair's owner, at active slot ko): the same bits from whichever side computes it. Returns the
  // signal speed, 0 for a pair drifted apart by the face's time (both kernels vanish there: no face).
  auto amount = [&](std::size_t ko, std::uint32_t o, std::uint32_t p, std::uint8_t code, Counters& c, Pack& scratch,
                    Cons& amt) {
    // a mirror image's face is the particle's own: over its own step
    const bool mirror = ParticleDomain::mirrored(code);
    const Tick end = mirror ? bins_.end(o) : std::min(bins_.end(o), bins_.end(p));
    const double dt = tl_.span(now, end), h = 0.5 * dt;
    Vec3 xa = x_[o], xb = x_[p];
    for (int a = 0; a < Dim; ++a) {
      xa[a] += h * vdrift_[o][a];
      xb[a] += h * vdrift_[p][a];
    }
    const Vec3 d = dom_.displacement(xa, xb, code);
    const double reach = std::max(base_[o].H, base_[p].H);
    if (!(dot(d, d) < reach * reach)) {
      amt = Cons{};
      return 0.0;
    }
    const double tf = tl_.time(now) + h;  // the face's time
    const Pack& pa = end == bins_.end(o) ? own_pk_[ko] : (scratch = at_face(o, tf));
    Pack pb = is_active_[p] && end == bins_.end(p) ? own_pk_[ap_.slot[p]] : at_face(p, tf);
    if (xf_[code].mirror) transform_image(pb, code);
    const PairFlux<Dim> f = pair_flux(pa, pb, code, c);
    amt[0] = dt * f.mass;
    for (int a = 0; a < Dim; ++a) amt[1 + a] = dt * f.mom[a];
    amt[Dim + 1] = dt * f.energy;
    return f.vsig;
  };
  auto owner = [](std::uint32_t i, std::uint32_t j, std::uint8_t code) {
    return ParticleDomain::mirrored(code) || i < j || (i == j && code < ParticleDomain::inverse(code));
  };
  std::int64_t ex = 0, ff = 0, sf = 0;
  auto add_counts = [&] {
    cnt_.exact_fallbacks += ex;
    cnt_.face_fallbacks += ff;
    cnt_.sph_faces += sf;
  };
  // Stored amounts take 48 bytes an entry: with pair_fluxes=auto, beyond 1 GiB of them (about 22 M
  // entries, a 3D glass of 500 k particles) an interval's first tick, where every particle is active,
  // does without them; pair_fluxes=stored / recomputed choose one way always.
  constexpr std::size_t kMaxStoredEntries = (std::size_t(1) << 30) / (sizeof(Cons) + sizeof(double));
  const bool recompute = set_.pair_storage == 0 || (set_.pair_storage < 0 && ne > kMaxStoredEntries);
  if (na == x_.size() && recompute) {
    // As the global step: each particle sums its own pairs, the partner's-owned ones evaluated again
    // in the owner's orientation (the same bits), so nothing is stored per pair and every particle
    // writes only its own accumulator: parallel, the same for any number of threads, and the same
    // sums as the stored way (each accumulator adds its list's pairs in list order either way). Measured
    // sedov_thesis 128^3 mfm (~65 M entries): 27.05 -> 22.39 CPU s, peak RSS 9.3 -> 6.3 GB; at 64^3
    // (8 M entries) the second evaluation costs more than the storage (1.60 against 1.79 CPU s).
#pragma omp parallel reduction(+ : ex, ff, sf) if (na >= kParallelMinActive)
    {
      Counters c, dummy;
      Pack scratch;
      Cons amt;
#pragma omp for schedule(dynamic, 16)
      for (std::size_t k = 0; k < na; ++k) {
        const std::uint32_t i = active_[k];
        double vs = 0;
        for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
          const std::uint32_t j = neighbour_index(ap_.nb[e]);
          const std::uint8_t code = neighbour_image(ap_.nb[e]);
          const bool own = owner(i, j, code);
          const double v = own ? amount(k, i, j, code, c, scratch, amt)
                               : amount(ap_.slot[j], j, i, ParticleDomain::inverse(code), dummy, scratch, amt);
          const double sign = own ? -1.0 : 1.0;
          for (int q = 0; q < Dim + 2; ++q) acc_[i][q] += sign * amt[q];
          vs = std::max(vs, v);
        }
        ws_.vsig[i] = vs;
      }
      ex += c.exact_fallbacks;
      ff += c.face_fallbacks;
      sf += c.sph_faces;
    }
    add_counts();
    return;
  }
  // Some particles inactive: one evaluation per pair, stored, then the accumulators in one serial
  // pass (an inactive partner's accumulator is written from many active particles).
  fit(pair_amount_, ne);
  fit(pair_vsig_, ne);
#pragma omp parallel reduction(+ : ex, ff, sf) if (na >= kParallelMinActive)
  {
    Counters c;
    Pack scratch;
#pragma omp for schedule(dynamic, 16)
    for (std::size_t k = 0; k < na; ++k) {
      const std::uint32_t i = active_[k];
      for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
        const std::uint32_t j = neighbour_index(ap_.nb[e]);
        const std::uint8_t code = neighbour_image(ap_.nb[e]);
        // between two active particles, the pair's owner evaluates it (as the global step's lists)
        if (is_active_[j] && !owner(i, j, code)) {
          pair_vsig_[e] = -1;
          continue;
        }
        pair_vsig_[e] = amount(k, i, j, code, c, scratch, pair_amount_[e]);
      }
    }
    ex += c.exact_fallbacks;
    ff += c.face_fallbacks;
    sf += c.sph_faces;
  }
  add_counts();
  for (const std::uint32_t i : active_) ws_.vsig[i] = 0;
  for (std::size_t k = 0; k < na; ++k) {
    const std::uint32_t i = active_[k];
    for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
      if (pair_vsig_[e] < 0) continue;
      const std::uint32_t j = neighbour_index(ap_.nb[e]);
      const Cons& amt = pair_amount_[e];
      for (int q = 0; q < Dim + 2; ++q) acc_[i][q] -= amt[q];
      ws_.vsig[i] = std::max(ws_.vsig[i], pair_vsig_[e]);
      if (ParticleDomain::mirrored(neighbour_image(ap_.nb[e]))) continue;
      for (int q = 0; q < Dim + 2; ++q) acc_[j][q] += amt[q];
      ws_.vsig[j] = std::max(ws_.vsig[j], pair_vsig_[e]);
    }
  }
}

template <int Dim>
double Meshless<Dim>::advance_individual(double t_stop) {
  const std::size_t n = x_.size();
  const double c0 = cpu_seconds();
  if (!tl_.started() || tl_.at_end()) {
    // a new interval: every particle starts a step at its tick 0
    tl_.start(t_, t_stop);
    bins_.resize(n);
    acc_.assign(n, Cons{});
    base_.resize(n);
    vdrift_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) vdrift_[i][a] = a < Dim ? p_[i][a] / m_[i] : 0.0;
    if (ws_.vsig.size() != n) throw std::logic_error("mfm: signal speeds out of step with the particles");
    active_.resize(n);
    for (std::size_t i = 0; i < n; ++i) active_[i] = std::uint32_t(i);
    is_active_.assign(n, 1);
    ap_.slot.resize(n);
    for (std::size_t i = 0; i < n; ++i) ap_.slot[i] = std::uint32_t(i);
    sec_update_ += cpu_seconds() - c0;
    open_steps(0, true);
    updates_ += std::int64_t(n);
    active_updates_ += std::int64_t(n);
  } else if (t_stop != tl_.t_end()) {
    throw std::logic_error("mfm: the end of a time-bin interval moved while the particles are out of step");
  }
  const double c1 = cpu_seconds();
  const Tick now0 = tl_.now(), now = bins_.next_tick();
  const double dt = tl_.span(now0, now);
  tl_.set_now(now);
  const double t_prev = t_;
  t_ = tl_.time(now);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < Dim; ++a) x_[i][a] += dt * vdrift_[i][a];
  for (std::size_t i = 0; i < n; ++i) fold_particle(i);
  bins_.active_set(now, active_);
  is_active_.assign(n, 0);
  ap_.slot.resize(n);
  for (std::size_t k = 0; k < active_.size(); ++k) {
    is_active_[active_[k]] = 1;
    ap_.slot[active_[k]] = std::uint32_t(k);
  }
  close_steps(now);
  health_check();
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
