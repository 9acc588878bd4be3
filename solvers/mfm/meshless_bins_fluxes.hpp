// The fluxes of a tick with individual time steps (meshless_bins.hpp, whose file comment has the
// scheme): one Riemann flux per pair with an active side at the smaller of the two steps, stored and
// added to both particles' accumulators in one serial pass. On an interval's first tick, where every
// particle is active, the same additions in the same order without storing more than the pairs across
// the threads' blocks of particles (all_active_fluxes); or, with pair_fluxes=recomputed, each particle
// sums its pairs from both sides in the owner's orientation.
// Part of the one translation unit meshless.cpp, which includes it once, after meshless_bins.hpp.
#pragma once
#include "solvers/common/thread_part.hpp"
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

// Every particle active (an interval's first tick): the active slots in one contiguous block per
// thread, each pair evaluated once, by its owner's thread. A pair within a block goes into both
// accumulators at once; only a pair whose partner lies in a later block is stored, and that block's
// thread adds it before its own pairs. Every accumulator so takes the additions of the serial pass of
// active_fluxes in their order (an owner's slot is below its partner's, so a particle's pairs from
// earlier blocks precede its own block's), for any number of threads; with one thread nothing is
// stored (sedov_thesis 64^3 stored 190 MB of amounts before, 47 k page faults of the tick).
// Returns false, having done nothing, with pair_fluxes=auto where the stored pairs would take more than
// 1 GiB (the caller then evaluates each pair from both sides).
template <int Dim>
template <class Amount, class Owner>
bool Meshless<Dim>::all_active_fluxes(const Amount& amount, const Owner& owner, std::int64_t& ex, std::int64_t& ff,
                                      std::int64_t& sf, std::int64_t& mc) {
  const std::size_t na = active_.size();
  const int nth = na >= kParallelMinActive ? omp_get_max_threads() : 1;
  std::vector<std::size_t> bound(std::size_t(nth) + 1);
  for (int t = 0; t <= nth; ++t) bound[t] = na * std::size_t(t) / std::size_t(nth);
  // the evaluated pairs of slot k: (owner, partner, image code) and the partner's slot (a mirror
  // image's, the owner's own: never stored)
  auto each_pair = [&](std::size_t k, auto&& f) {
    const std::uint32_t i = active_[k];
    for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
      const std::uint32_t j = neighbour_index(ap_.nb[e]);
      const std::uint8_t code = neighbour_image(ap_.nb[e]);
      if (owner(i, j, code)) f(i, j, code, ParticleDomain::mirrored(code) ? k : std::size_t(ap_.slot[j]));
    }
  };
  if (nth > 1 && set_.pair_storage < 0) {
    constexpr std::size_t kMaxStored = (std::size_t(1) << 30) / sizeof(CrossAmount);
    std::size_t stored = 0;
#pragma omp parallel for schedule(static, 1) num_threads(nth) reduction(+ : stored)
    for (int t = 0; t < nth; ++t)
      for (std::size_t k = bound[t]; k < bound[t + 1]; ++k)
        each_pair(k, [&](std::uint32_t, std::uint32_t, std::uint8_t, std::size_t kj) { stored += kj >= bound[t + 1]; });
    if (stored > kMaxStored) return false;
  }
  if (int(cross_.size()) < nth) cross_.resize(std::size_t(nth));
  for (const std::uint32_t i : active_) ws_.vsig[i] = 0;
  bool misordered = false;  // thrown after the parallel region (an exception must not leave it)
#pragma omp parallel num_threads(nth) reduction(+ : ex, ff, sf, mc) reduction(|| : misordered)
  {
    const int t = omp_get_thread_num();
    Counters c;
    Pack scratch[2];
    Cons amt;
    // appended outside the shared array, back in it before the barrier for the later blocks (thread_part.hpp)
    ThreadPart<CrossAmount> part(cross_[std::size_t(t)]);
    std::vector<CrossAmount>& stored = part.get();
    stored.clear();
    // 1. the pairs into later blocks, stored in slot and list order
    if (nth > 1)
      for (std::size_t k = bound[t]; k < bound[t + 1]; ++k)
        each_pair(k, [&](std::uint32_t i, std::uint32_t j, std::uint8_t code, std::size_t kj) {
          misordered = misordered || kj < bound[t];
          if (kj < bound[t + 1]) return;
          CrossAmount x;
          x.vsig = amount(i, j, code, c, scratch, x.amt, mc);
          x.j = j;
          stored.push_back(x);
        });
    part.put_back();
#pragma omp barrier
    const std::vector<CrossAmount>& mine = cross_[std::size_t(t)];
    // 2. what the earlier blocks' stored pairs bring to this block's particles, in their order
    for (int u = 0; u < t; ++u)
      for (const CrossAmount& x : cross_[std::size_t(u)]) {
        const std::size_t kj = ap_.slot[x.j];
        if (kj < bound[t] || kj >= bound[t + 1]) continue;
        for (int q = 0; q < Dim + 2; ++q) acc_[x.j][q] += x.amt[q];
        ws_.vsig[x.j] = std::max(ws_.vsig[x.j], x.vsig);
      }
    // 3. this block's pairs in order: its own stored ones taken back, the others evaluated now
    std::size_t s = 0;
    for (std::size_t k = bound[t]; k < bound[t + 1]; ++k)
      each_pair(k, [&](std::uint32_t i, std::uint32_t j, std::uint8_t code, std::size_t kj) {
        const bool stored = kj >= bound[t + 1];
        const double vs = stored ? mine[s].vsig : amount(i, j, code, c, scratch, amt, mc);
        const Cons& a = stored ? mine[s++].amt : amt;
        for (int q = 0; q < Dim + 2; ++q) acc_[i][q] -= a[q];
        ws_.vsig[i] = std::max(ws_.vsig[i], vs);
        if (stored || ParticleDomain::mirrored(code)) return;
        for (int q = 0; q < Dim + 2; ++q) acc_[j][q] += a[q];
        ws_.vsig[j] = std::max(ws_.vsig[j], vs);
      });
    ex += c.exact_fallbacks;
    ff += c.face_fallbacks;
    sf += c.sph_faces;
  }
  if (misordered) throw std::logic_error("mfm: a pair's owner after its partner on a first tick");
  return true;
}

// One flux per pair with an active side (file comment), then the accumulators in one serial pass.
template <int Dim>
void Meshless<Dim>::active_fluxes(Tick now) {
  const std::size_t na = active_.size();
  // Each active particle's record at the middle of its own step, once: every pair in which it has
  // the smaller step (all of them on an interval's first tick but those across bins) takes it from
  // here. It is kept in the workspace's records, which nothing reads after this tick's gradients (a
  // restart does not restore them): a first tick of 262 144 particles, 3D, writes 82 MB fewer fresh
  // pages than with an array of its own.
  std::vector<Pack>& own_pk = ws_.pk;
  auto at_face = [&](std::uint32_t i, double tf) {
    Vec3 y = x_[i];
    const double h = tf - tl_.time(now);
    for (int a = 0; a < Dim; ++a) y[a] += h * vdrift_[i][a];
    return predicted(base_[i], tf - tl_.time(bins_.begin(i)), tf - t_geometry_[i], y);
  };
#pragma omp parallel for schedule(static) if (na >= kParallelMinActive)
  for (std::size_t k = 0; k < na; ++k) {
    const std::uint32_t i = active_[k];
    own_pk[i] = at_face(i, tl_.time(now) + 0.5 * tl_.span(now, bins_.end(i)));
  }
  // The flux of pair (o, p through image `code`) times the pair's step, in the orientation of o (the
  // pair's owner): the same bits from whichever side computes it. Returns the
  // signal speed, 0 for a pair drifted apart by the face's time (both kernels vanish there: no face).
  auto amount = [&](std::uint32_t o, std::uint32_t p, std::uint8_t code, Counters& c, Pack* scratch,
                    Cons& amt, std::int64_t& caps) {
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
    const Pack& pa = end == bins_.end(o) ? own_pk[o] : (scratch[0] = at_face(o, tf));
    // p's record read in place where it is p's own (most pairs), copied only to be predicted or mirrored
    const Pack* pb = is_active_[p] && end == bins_.end(p) ? &own_pk[p] : &(scratch[1] = at_face(p, tf));
    if (xf_[code].mirror) {
      if (pb != &scratch[1]) pb = &(scratch[1] = *pb);
      transform_image(scratch[1], code);
    }
    const PairFlux<Dim> f = pair_flux(pa, *pb, code, c);
    amt[0] = dt * f.mass;
    if (set_.motion == FaceMotion::mfv) caps += cap_mass_exchange(o, p, amt[0]);
    for (int a = 0; a < Dim; ++a) amt[1 + a] = dt * f.mom[a];
    amt[Dim + 1] = dt * f.energy;
    if (diffusion_ && !mirror) {  // viscosity, conduction: the same pair, records and step (walls adiabatic)
      std::array<double, Dim> mom;
      double en;
      pair_diffusion_clock_.time([&] { diffusion_flux(pa, *pb, code, mom, en); });  // into o: the amount leaves o
      for (int a = 0; a < Dim; ++a) amt[1 + a] -= dt * mom[a];
      amt[Dim + 1] -= dt * en;
    }
    return f.vsig;
  };
  auto owner = [](std::uint32_t i, std::uint32_t j, std::uint8_t code) {
    return ParticleDomain::mirrored(code) || i < j || (i == j && code < ParticleDomain::inverse(code));
  };
  std::int64_t ex = 0, ff = 0, sf = 0, mc = 0;
  auto add_counts = [&] {
    cnt_.exact_fallbacks += ex;
    cnt_.face_fallbacks += ff;
    cnt_.sph_faces += sf;
    mass_caps_ += mc;
  };
  // An interval's first tick, where every particle is active: pairs stored only across the threads'
  // blocks (all_active_fluxes), unless pair_fluxes=recomputed, or auto and they would take more than
  // 1 GiB (56 bytes a stored pair in 3D, about 19 M of them).
  // MFV's scalar takes the stored way below on every tick: its upwind tracer amounts are added in the
  // serial pass beside the accumulators.
  if (na == x_.size() && !mfv_tracer() && set_.pair_storage != 0 &&
      all_active_fluxes(amount, owner, ex, ff, sf, mc)) {
    add_counts();
    return;
  }
  if (na == x_.size() && !mfv_tracer()) {
    // As the global step: each particle sums its own pairs, the partner's-owned ones evaluated again
    // in the owner's orientation (the same bits), so nothing is stored per pair and every particle
    // writes only its own accumulator: parallel, the same for any number of threads, and the same
    // sums as the stored way (each accumulator adds its list's pairs in list order either way). Measured
    // sedov_thesis 128^3 mfm (~65 M entries) against storing every pair: 27.05 -> 22.39 CPU s, peak RSS
    // 9.3 -> 6.3 GB; at 64^3 (8 M entries) the second evaluation cost more than the storage (1.60
    // against 1.79 CPU s).
#pragma omp parallel reduction(+ : ex, ff, sf, mc) if (na >= kParallelMinActive)
    {
      Counters c, dummy;
      std::int64_t mc_dummy = 0;
      Pack scratch[2];
      Cons amt;
#pragma omp for schedule(dynamic, 16)
      for (std::size_t k = 0; k < na; ++k) {
        const std::uint32_t i = active_[k];
        double vs = 0;
        for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
          const std::uint32_t j = neighbour_index(ap_.nb[e]);
          const std::uint8_t code = neighbour_image(ap_.nb[e]);
          const bool own = owner(i, j, code);
          const double v =
              own ? amount(i, j, code, c, scratch, amt, mc)
                  : amount(j, i, ParticleDomain::inverse(code), dummy, scratch, amt, mc_dummy);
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
  // pass (an inactive partner's accumulator is written from many active particles). Between two active
  // particles the pair's owner evaluates it (as the global step's lists), so only the evaluated entries
  // are stored, back to back in entry order (half the entries on an interval's first tick).
  auto evaluated = [&](std::uint32_t i, NeighbourEntry e) {
    const std::uint32_t j = neighbour_index(e);
    return !is_active_[j] || owner(i, j, neighbour_image(e));
  };
  fit(pair_start_, na + 1);
  pair_start_[0] = 0;
#pragma omp parallel for schedule(static) if (na >= kParallelMinActive)
  for (std::size_t k = 0; k < na; ++k) {
    std::uint32_t m = 0;
    for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) m += evaluated(active_[k], ap_.nb[e]);
    pair_start_[k + 1] = m;
  }
  for (std::size_t k = 0; k < na; ++k) pair_start_[k + 1] += pair_start_[k];
  fit(pair_amount_, pair_start_[na]);
  fit(pair_vsig_, pair_start_[na]);
#pragma omp parallel reduction(+ : ex, ff, sf, mc) if (na >= kParallelMinActive)
  {
    Counters c;
    Pack scratch[2];
#pragma omp for schedule(dynamic, 16)
    for (std::size_t k = 0; k < na; ++k) {
      const std::uint32_t i = active_[k];
      std::uint32_t s = pair_start_[k];
      for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
        if (!evaluated(i, ap_.nb[e])) continue;
        const std::uint32_t j = neighbour_index(ap_.nb[e]);
        pair_vsig_[s] = amount(i, j, neighbour_image(ap_.nb[e]), c, scratch, pair_amount_[s], mc);
        ++s;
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
    std::uint32_t s = pair_start_[k];
    for (std::uint32_t e = ap_.off[k]; e < ap_.off[k + 1]; ++e) {
      if (!evaluated(i, ap_.nb[e])) continue;
      const std::uint32_t j = neighbour_index(ap_.nb[e]);
      const Cons& amt = pair_amount_[s];
      const double vs = pair_vsig_[s++];
      for (int q = 0; q < Dim + 2; ++q) acc_[i][q] -= amt[q];
      ws_.vsig[i] = std::max(ws_.vsig[i], vs);
      const std::uint8_t code = neighbour_image(ap_.nb[e]);
      if (mfv_tracer()) {
        // the mass leaves i (amt[0] > 0) or its partner, whose image at an inflow side carries c = 0
        const double tr = amt[0] * (amt[0] >= 0 ? c_[i] : xf_[code].inflow ? 0.0 : c_[j]);
        acc_tracer_[i] -= tr;
        if (!ParticleDomain::mirrored(code)) acc_tracer_[j] += tr;
      }
      if (ParticleDomain::mirrored(code)) continue;
      for (int q = 0; q < Dim + 2; ++q) acc_[j][q] += amt[q];
      ws_.vsig[j] = std::max(ws_.vsig[j], vs);
    }
  }
}

}  // namespace
}  // namespace hb::mfm
