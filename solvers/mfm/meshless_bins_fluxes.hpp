// The fluxes of a tick with individual time steps (meshless_bins.hpp, whose file comment has the
// scheme): one Riemann flux per pair with an active side at the smaller of the two steps, stored and
// added to both particles' accumulators in one serial pass; or, on an interval's first tick, summed
// by each particle from both sides in the owner's orientation without storage.
// Part of the one translation unit meshless.cpp, which includes it once, after meshless_bins.hpp.
#pragma once
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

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
  auto amount = [&](std::size_t ko, std::uint32_t o, std::uint32_t p, std::uint8_t code, Counters& c, Pack* scratch,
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
    const Pack& pa = end == bins_.end(o) ? own_pk_[ko] : (scratch[0] = at_face(o, tf));
    // p's record read in place where it is p's own (most pairs), copied only to be predicted or mirrored
    const Pack* pb = is_active_[p] && end == bins_.end(p) ? &own_pk_[ap_.slot[p]] : &(scratch[1] = at_face(p, tf));
    if (xf_[code].mirror) {
      if (pb != &scratch[1]) pb = &(scratch[1] = *pb);
      transform_image(scratch[1], code);
    }
    const PairFlux<Dim> f = pair_flux(pa, *pb, code, c);
    amt[0] = dt * f.mass;
    if (set_.motion == FaceMotion::mfv) caps += cap_mass_exchange(o, p, amt[0]);
    for (int a = 0; a < Dim; ++a) amt[1 + a] = dt * f.mom[a];
    amt[Dim + 1] = dt * f.energy;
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
              own ? amount(k, i, j, code, c, scratch, amt, mc)
                  : amount(ap_.slot[j], j, i, ParticleDomain::inverse(code), dummy, scratch, amt, mc_dummy);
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
        pair_vsig_[s] = amount(k, i, j, neighbour_image(ap_.nb[e]), c, scratch, pair_amount_[s], mc);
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
      if (ParticleDomain::mirrored(neighbour_image(ap_.nb[e]))) continue;
      for (int q = 0; q < Dim + 2; ++q) acc_[j][q] += amt[q];
      ws_.vsig[j] = std::max(ws_.vsig[j], vs);
    }
  }
}

}  // namespace
}  // namespace hb::mfm
