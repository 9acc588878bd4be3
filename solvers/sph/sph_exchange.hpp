// Individual time steps with the pairs' impulses exchanged (timestep=individual reactions=exchanged).
//
// GADGET-2's scheme (sph_bins.hpp) gives an active particle the force of all its pairs and its
// inactive partners nothing: each takes its own force, from its own pairs, when it is next active,
// so a pair's two impulses are integrated over different steps and momentum and energy are
// conserved only to the time-integration error. Here each pair is integrated on the smaller of its
// two steps, and every impulse enters both particles with opposite signs at once, as the meshless
// schemes' fluxes do (SWIFT's GIZMO, solvers/mfm/meshless_bins.hpp): momentum is conserved to
// round-off whatever the bins, and energy to the time integration of each pair on its own step.
//
// A pair's KDK on its step: at a tick where the pair's shorter particle i is active, its force F
// (evaluated once, with the predicted state of an inactive partner j) gives the closing half kick of
// the pair's step that ends and the opening half kick of the one that starts. Hence:
//  - closing, with particle i's half step h_i = t - t_mid,i: F min(h_i, h_j) for an active partner
//    (the half step of the one whose step began last, when a wake-up cut a step: below), F h_i for an
//    inactive one (whose step, on the aligned power-of-two bins, holds i's);
//  - opening, after the new bins: F h'_j for an active partner whose new step is shorter (h' the
//    half of the new step), F h'_i for the others (an inactive partner's step holds i's new one);
//  - an inactive partner j receives -F (h_i + h'_i) and the pair's m du_j (h_i + h'_i) at once.
// An inactive particle's own rates (acc, ds), which predict its velocity and u (or A) for the
// active ones' sums and kick it at the interval's end, are the sums over the pairs it integrates
// itself (partners of its step or longer).
// A woken particle keeps the opening kick of its longer step: its partners took the same impulses,
// and cutting them for it alone (GADGET-2 corrects the woken particle's kick) would break momentum
// conservation (over sedov_2d 64^2: 2.4e-10 of sum m|v| instead of 1e-18, energy error alike).
// Its own pairs' closing half is instead measured from the midpoint of the step it opened (kmid_,
// its kicks' time), which may lie past its new end: a negative half kick, so that the two halves of
// each pair sum to the step it took.
// Part of the one translation unit sph_solver.cpp, which includes it once, in its order.
#pragma once
#include "solvers/common/thread_part.hpp"
#include "solvers/sph/sph_class.hpp"

namespace hb::sph {
namespace {

// m du (a pair's energy share) as the change of particle i's s: u itself (psph) or A (tsph, at i's
// current or predicted density)
template <int Dim>
double Sph<Dim>::s_rate(double e, std::size_t i) const {
  const double du = e / m_[i];
  if (psph()) return du;
  const double gm1 = gamma_ - 1;
  return gm1 * du / std::pow(ws_.pk[i].rho, gm1);
}

// The active particles' forces, their closing kicks' weighted sums and the pairs with inactive
// partners (file comment). A thread takes whole particles, so the pairs come out per active slot in
// list order; sorted by slot they are the same for any thread count.
template <int Dim>
void Sph<Dim>::exchange_forces(const Kernel& kernel, const PairParams& pp) {
  const std::size_t na = active_.size();
  fit(kc_, na);
  fit(ec_, na);
  fit(hp_, na);
  const bool par = na >= kParallelMinActive;
  react_slots_.reset(na, omp_get_max_threads());
  for (std::size_t k = 0; k < na; ++k) hp_[k] = t_ - tl_.time(kick_mid(active_[k]));
#pragma omp parallel if (par)
  {
    typename SlotParts<Reaction>::Writer out(react_slots_, omp_get_thread_num());
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < na; ++k) {
      const std::uint32_t i = active_[k];
      out.open(k);
      const double hi = hp_[k];
      std::array<double, Dim> kc{};
      double ec = 0;
      force_on(i, x_, ws_, al_.nb.data() + al_.off[k], al_.nb.data() + al_.off[k + 1], kernel, pp,
               [&](std::uint32_t j, PairSeen seen, const PairShare& sh) {
                 const bool partner = seen == PairSeen::pair;
                 double c = hi;
                 if (partner && is_active_[j]) {
                   // the pair's half step is that of the particle whose step began last (it opened the
                   // pair's step); on the same tick the smaller opening of the two (a woken particle's
                   // kick midpoint lies later). Without wake-ups: min(h_i, h_j).
                   const Tick bi = bins_.begin(i), bj = bins_.begin(j);
                   const double hj = hp_[al_.slot[j]];
                   c = bi > bj ? hi : bj > bi ? hj : std::max(hi, hj);
                 }
                 for (int a = 0; a < Dim; ++a) kc[a] += sh.F[a] * c;
                 ec += sh.ei * c;
                 if (partner && !is_active_[j]) out.push_back({std::uint32_t(k), j, sh.F, sh.ej, sh.vsig});
               });
      out.close();
      kc_[k] = kc;
      ec_[k] = ec;
    }
  }
  react_slots_.gather(reactions_, par);
  exchanged_ += std::int64_t(reactions_.size());
}

// The closing kicks of the active particles from their pairs' weighted sums.
template <int Dim>
void Sph<Dim>::exchange_close(std::int64_t& floors) {
  const std::size_t na = active_.size();
  std::int64_t fl = 0;
#pragma omp parallel for schedule(static) reduction(+ : fl) if (na >= kParallelMinActive)
  for (std::size_t k = 0; k < na; ++k) {
    const std::uint32_t i = active_[k];
    const double im = 1 / m_[i];
    for (int a = 0; a < Dim; ++a) v_[i][a] += kc_[k][a] * im;
    if (gravity_)  // the external g is no pair's: it closes the particle's own half step
      for (int a = 0; a < Dim; ++a) v_[i][a] += hp_[k] * gravity_->g[a];
    s_[i] = positive(s_[i], s_rate(ec_[k], i), fl);
  }
  floors += fl;
}

// Particle i's opening kick over its half step h, with Fs / es the sums of F and m du over its
// partners on shorter new steps and Fo / eo the same sums weighted by each partner's half step; its
// rates become its own (the pairs it integrates itself).
template <int Dim>
void Sph<Dim>::open_kick(std::size_t i, double h, const std::array<double, Dim>& Fs, const std::array<double, Dim>& Fo,
                         double es, double eo, std::int64_t& floors) {
  const double im = 1 / m_[i];
  for (int a = 0; a < Dim; ++a) acc_[i][a] -= Fs[a] * im;
  ds_[i] -= s_rate(es, i);
  for (int a = 0; a < Dim; ++a) v_[i][a] += h * acc_[i][a] + Fo[a] * im;
  s_[i] = positive(s_[i], h * ds_[i] + s_rate(eo, i), floors);
}

// The opening kicks of the active particles after their new bins (tick now).
template <int Dim>
void Sph<Dim>::exchange_open(Tick now, const Kernel& kernel, const PairParams& pp, std::int64_t& floors) {
  const std::size_t na = active_.size();
  std::int64_t fl = 0;
  open_slots_.reset(na, omp_get_max_threads());
  fit(hn_, na);
  for (std::size_t k = 0; k < na; ++k) hn_[k] = tl_.span(now, bins_.mid(active_[k]));
#pragma omp parallel reduction(+ : fl) if (na >= kParallelMinActive)
  {
    typename SlotParts<InFlight>::Writer out(open_slots_, omp_get_thread_num());
    // static blocks: most slots evaluate few pairs here, and a dynamic schedule's chunks of 16
    // interleaved the threads' writes (gresho_g53 128^2: 0.18 s on two threads against 0.09 on one)
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < na; ++k) {
      const std::uint32_t i = active_[k];
      out.open(k);
      std::array<double, Dim> Fs{}, Fo{};
      double es = 0, eo = 0;
      for (std::uint32_t e = al_.off[k]; e < al_.off[k + 1]; ++e) {
        const std::uint32_t j = neighbour_index(al_.nb[e]);
        if (!is_active_[j] || bins_.end(j) >= bins_.end(i)) continue;
        PairShare sh;
        if (pair_seen_from(i, al_.nb[e], x_, ws_, kernel, pp, sh) != PairSeen::pair) continue;
        const double hj = hn_[al_.slot[j]];
        for (int a = 0; a < Dim; ++a) {
          Fs[a] += sh.F[a];
          Fo[a] += sh.F[a] * hj;
        }
        es += sh.ei;
        eo += sh.ei * hj;
        out.push_back(in_flight(j, i, sh.F, sh.ei));
      }
      out.close();
      open_kick(i, hn_[k], Fs, Fo, es, eo, fl);
    }
  }
  floors += fl;
}

// The impulse in flight of a pair whose source's step set the receiver's opening kick: F and m du as
// the receiver sees them.
template <int Dim>
typename Sph<Dim>::InFlight Sph<Dim>::in_flight(std::uint32_t source, std::uint32_t recv,
                                                const std::array<double, Dim>& F, double e) const {
  InFlight f;
  f.source = source;
  f.recv = recv;
  f.mid = bins_.mid(source);
  f.t_mid = tl_.time(f.mid);
  const double im = 1 / m_[recv];
  for (int a = 0; a < Dim; ++a) f.a[a] = F[a] * im;
  f.ds = s_rate(e, recv);
  return f;
}

// Every particle's predicted velocity and s carry its impulses in flight on to the current time.
// The predicted s is floored as the own rates' prediction is (predict_all): a woken neighbour's
// closing half, measured from its longer step's midpoint, is negative and weights its new heating,
// which the wake-up's cause (the blast arriving) has made far larger than the opening half's, so
// the sum of a cold particle's impulses in flight could take its predicted u below zero (sedov_2d
// 128^2: P < 0 at step 18; test PredictedInternalEnergyStaysPositiveBesideTheBlast).
template <int Dim>
void Sph<Dim>::predict_inflight() {
  std::int64_t dummy = 0;
  for (const InFlight& f : inflight_) {
    const double h = t_ - f.t_mid;
    for (int a = 0; a < Dim; ++a) vp_[f.recv][a] += h * f.a[a];
    sp_[f.recv] = positive(sp_[f.recv], h * f.ds, dummy);
  }
}

// After a tick's kicks: the impulses whose source was active now have landed (its new pair
// evaluations replace them); this tick's opening corrections and reactions are in flight. In order:
// the ones still in flight, the openings by receiver (the active slots' order), the reactions.
// Threaded over blocks of the list, each block's survivors counted, then moved to their offsets.
template <int Dim>
void Sph<Dim>::renew_inflight() {
  const std::size_t m = inflight_.size();
  const bool par = m + reactions_.size() >= kParallelMin;
  const int nb = par ? omp_get_max_threads() : 1;
  auto reaction = [&](const Reaction& r) {
    std::array<double, Dim> F;
    for (int a = 0; a < Dim; ++a) F[a] = -r.F[a];
    return in_flight(active_[r.k], r.j, F, r.ej);
  };
  if (nb == 1) {  // one pass in place
    std::erase_if(inflight_, [&](const InFlight& f) { return is_active_[f.source] != 0; });
    open_slots_.gather(inflight_, inflight_.size(), false, [](std::size_t, const InFlight& f) { return f; });
    for (const Reaction& r : reactions_) inflight_.push_back(reaction(r));
    return;
  }
  std::vector<std::size_t> kept(std::size_t(nb) + 1, 0);
#pragma omp parallel for schedule(static, 1) num_threads(nb) if (par)
  for (int b = 0; b < nb; ++b) {
    std::size_t c = 0;
    for (std::size_t q = m * b / nb; q < m * (b + 1) / nb; ++q) c += is_active_[inflight_[q].source] == 0;
    kept[b + 1] = c;
  }
  for (int b = 0; b < nb; ++b) kept[b + 1] += kept[b];
  std::vector<InFlight>& next = inflight_next_;
  next.resize(kept[nb]);
#pragma omp parallel for schedule(static, 1) num_threads(nb) if (par)
  for (int b = 0; b < nb; ++b) {
    std::size_t w = kept[b];
    for (std::size_t q = m * b / nb; q < m * (b + 1) / nb; ++q)
      if (is_active_[inflight_[q].source] == 0) next[w++] = inflight_[q];
  }
  open_slots_.gather(next, kept[nb], par, [](std::size_t, const InFlight& f) { return f; });
  const std::size_t at = next.size();
  next.resize(at + reactions_.size());
#pragma omp parallel for schedule(static)
  for (std::size_t q = 0; q < reactions_.size(); ++q) next[at + q] = reaction(reactions_[q]);
  inflight_.swap(next);
}

// The inactive partners' shares of the tick's pairs, in slot and list order (one serial pass: a
// partner is written from many active particles).
template <int Dim>
void Sph<Dim>::exchange_reactions(std::int64_t& floors) {
  for (const Reaction& r : reactions_) {
    const std::uint32_t j = r.j;
    vsig_nb_[j] = std::max(vsig_nb_[j], r.vsig);
    const double w = hp_[r.k] + hn_[r.k];
    const double im = 1 / m_[j];
    for (int a = 0; a < Dim; ++a) v_[j][a] -= r.F[a] * w * im;
    s_[j] = positive(s_[j], s_rate(r.ej * w, j), floors);
  }
}

// An interval's opening kicks, every particle at tick 0 (open_interval): a particle whose partner
// opens a shorter step takes that step's share of their pair. gather: each particle's gather list
// (r < H_i) from off / nb; the rates are those of the last force pass, at this time.
template <int Dim>
void Sph<Dim>::exchange_open_interval(const std::vector<std::uint32_t>& off, const std::vector<NeighbourEntry>& nb,
                                      std::int64_t& floors) {
  const std::size_t n = x_.size();
  std::vector<std::pair<std::uint32_t, NeighbourEntry>> cross;  // (longer, the shorter as the longer sees it)
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t k = off[i]; k < off[i + 1]; ++k) {
      const std::uint32_t j = neighbour_index(nb[k]);
      if (bins_.end(j) < bins_.end(i)) cross.push_back({std::uint32_t(i), nb[k]});
      if (bins_.end(i) < bins_.end(j))
        cross.push_back({j, pack_neighbour(std::uint32_t(i), ParticleDomain::inverse(neighbour_image(nb[k])))});
    }
  std::sort(cross.begin(), cross.end());
  cross.erase(std::unique(cross.begin(), cross.end()), cross.end());
  const Kernel kernel = kernel_;
  PairParams pp;
  pp.psph = psph();
  pp.alpha_conduction = set_.alpha_conduction;
  std::size_t q = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::array<double, Dim> Fs{}, Fo{};
    double es = 0, eo = 0;
    for (; q < cross.size() && cross[q].first == i; ++q) {
      PairShare sh;
      if (pair_seen_from(i, cross[q].second, x_, ws_, kernel, pp, sh) != PairSeen::pair) continue;
      const double hj = tl_.span(0, bins_.mid(neighbour_index(cross[q].second)));
      for (int a = 0; a < Dim; ++a) {
        Fs[a] += sh.F[a];
        Fo[a] += sh.F[a] * hj;
      }
      es += sh.ei;
      eo += sh.ei * hj;
      inflight_.push_back(in_flight(neighbour_index(cross[q].second), std::uint32_t(i), sh.F, sh.ei));
    }
    open_kick(i, tl_.span(0, bins_.mid(i)), Fs, Fo, es, eo, floors);
  }
}

}  // namespace
}  // namespace hb::sph
