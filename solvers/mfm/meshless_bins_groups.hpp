// A bin group's start of step with individual time steps (meshless_bins.hpp, whose file comment has
// the scheme): every particle drifted to the group's geometry time, the group's geometry there, and its
// gather lists kept for the tick, with the image codes of the tick's frame.
// Part of the one translation unit meshless.cpp, which includes it once, after meshless_bins.hpp.
#pragma once
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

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
  // The tick-frame copy is made only once a group's drift has moved a particle by a fold: until then
  // it would equal flat (a blast's first tick: 32 MB at 64^3 spared).
  Gathered& ga = gathered_;
  if (xg_folded_ && ga.tick_same) {
    ga.flat_tick.assign(ga.flat.begin(), ga.flat.end());
    ga.tick_same = false;
  }
  // room for the group's lists at once: growing by doubling would write each list up to twice more,
  // into fresh pages (an interval's first tick appends almost every particle's list here)
  std::size_t total = 0;
  for (std::size_t m = 0; m < nm; ++m) total += ws_.goff[m + 1];
  for (auto* v : {&ga.flat, &ga.flat_tick})
    if ((v == &ga.flat || !ga.tick_same) && v->size() + total > v->capacity())
      v->reserve(v->size() + total + (v->size() + total) / 8);
  for (int t = 0; t < nth; ++t) {
    std::size_t pos = 0;
    for (std::size_t m = nm * t / nth; m < nm * (t + 1) / nth; ++m) {
      const std::uint32_t k = slots[m], len = ws_.goff[m + 1];
      gathered_.start[k] = std::uint32_t(gathered_.flat.size());
      gathered_.len[k] = len;
      gathered_.flat.insert(gathered_.flat.end(), ws_.parts[t].begin() + pos, ws_.parts[t].begin() + pos + len);
      if (ga.tick_same) {
        pos += len;
        continue;
      }
      bool moved = false;
      const std::uint32_t i = members[m];
      for (std::uint32_t q = 0; q < len; ++q) {
        const NeighbourEntry e = ws_.parts[t][pos + q];
        const NeighbourEntry f = folded_[i] || folded_[neighbour_index(e)] ? tick_frame(i, e, h) : e;
        moved = moved || f != e;
        gathered_.flat_tick.push_back(f);
      }
      if (moved)  // the lists' joins read sorted gather lists
        std::sort(gathered_.flat_tick.end() - std::ptrdiff_t(len), gathered_.flat_tick.end());
      pos += len;
    }
  }
  if (!pending_switch_.empty())
    for (const std::uint32_t i : members) decide_entropy_switch(i, tg);
#pragma omp parallel for schedule(static) if (nm >= kParallelMinActive)
  for (std::size_t m = 0; m < nm; ++m) {
    const std::uint32_t i = members[m];
    t_geometry_[i] = tg;
    primitive_of(i, ws_.vol[i], ws_.pk[i]);
  }
  (void)n;
}

// Every particle drifted by h from now (folded as the global step's half-step positions) into xg_;
// kept when xg_ already holds that drift (a bin's gradients follow its geometry at the same positions).
template <int Dim>
void Meshless<Dim>::group_positions(double h) {
  const std::size_t n = x_.size();
  if (h == xg_h_ && xg_.size() == n) return;
  xg_h_ = h;
  xg_.resize(n);
  folded_.resize(n);
  bool any = false;
#pragma omp parallel for schedule(static) reduction(|| : any) if (n >= kParallelMin)
  for (std::size_t j = 0; j < n; ++j) {
    Vec3 y = x_[j];
    for (int a = 0; a < Dim; ++a) y[a] += h * vdrift_[j][a];
    const Vec3 unfolded = y;
    dom_.fold(y, nullptr, true);
    xg_[j] = y;
    folded_[j] = y != unfolded;  // crossed a side within the drift (tick_frame)
    any = any || folded_[j];
  }
  xg_folded_ = any;
}

// A gather entry (j, code) of particle i from a group's geometry, whose positions xg_ are the tick's
// drifted by h and folded into the box, with the image code it has among the tick's positions drifted
// by h unfolded (what the fluxes and the tick's query of every particle use): a particle that crossed a
// periodic side within the drift shifts the image by a box length (cold_flow, a fast uniform flow
// across the box, lost such faces: l1_density 20x the global run's; on ticks with inactive particles
// the tick's query also found such a pair under the other code, and both were kept).
template <int Dim>
NeighbourEntry Meshless<Dim>::tick_frame(std::uint32_t i, NeighbourEntry e, double h) const {
  const std::uint32_t j = neighbour_index(e);
  const std::uint8_t code = neighbour_image(e);
  int digits[3] = {0, 0, 0};
  bool changed = false;
  for (int a = 0; a < 3; ++a) {
    digits[a] = ParticleDomain::image_digit(code, a);
    if (a >= Dim || !dom_.periodic[a] || digits[a] >= 3) continue;
    auto fold_shift = [&](std::uint32_t k) {  // xg_ = x + h v + shift L
      return std::lround((xg_[k][a] - (x_[k][a] + h * vdrift_[k][a])) / dom_.L[a]);
    };
    const long c = (digits[a] == 1 ? 1 : digits[a] == 2 ? -1 : 0) + fold_shift(j) - fold_shift(i);
    if (c < -1 || c > 1) return e;  // not one image away: left as it was
    const int d = c == 1 ? 1 : c == -1 ? 2 : 0;
    changed = changed || d != digits[a];
    digits[a] = d;
  }
  if (!changed) return e;
  return pack_neighbour(j, std::uint8_t(digits[0] + 5 * digits[1] + 25 * digits[2]));
}

}  // namespace
}  // namespace hb::mfm
