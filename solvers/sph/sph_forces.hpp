// Pair interactions: the viscosity switch per particle and the force pass over the symmetric lists.
// Part of the one translation unit sph_solver.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/sph/sph_class.hpp"

namespace hb::sph {
namespace {

// ------------------------------------------------------------------------------------------------ switches

template <int Dim>
void Sph<Dim>::update_alpha(double dt, Workspace& w) {
  const std::size_t n = x_.size();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) alpha_of(i, dt, w);
}

// The switched viscosity of particle i after a step dt of its own.
template <int Dim>
void Sph<Dim>::alpha_of(std::size_t i, double dt, Workspace& w) {
  Part& p = w.pk[i];
  const double H = p.H, divv = w.divv[i];
  double vs = std::max(vsig_[i], 2 * p.c);
  // With individual steps (reactions=exchanged) vsig_ is the particle's own last force pass's, up to
  // its whole step old, where the global step's lags one (smallest) step: a cold particle woken by an
  // arriving shock saw the switch's denominator of the cold gas, took alpha_max at the first sign of
  // compression, and the shock broadened (sedov 32^3 density jump 0.850 against 0.899). The pairs
  // its active neighbours evaluated meanwhile carry the signal speed of now (sph_exchange.hpp).
  if (!vsig_nb_.empty()) {
    vs = std::max(vs, vsig_nb_[i]);
    vsig_nb_[i] = 0;
  }
  double a = alpha_[i];
  switch (set_.av_switch) {
    case ViscositySwitch::none:
      a = set_.alpha_max;
      break;
    case ViscositySwitch::cullen_dehnen: {
      // Cullen & Dehnen (2010) §3: shock indicator from the rate of change of div v
      double S = 0;
      if (dt > 0 && divv < 0) S = std::max(0.0, -(divv - divv_old_[i]) / dt);
      const double hs = H * H * S;
      const double aloc = std::max(set_.alpha_min, set_.alpha_max * hs / (hs + vs * vs));
      if (aloc >= a)
        a = aloc;
      else if (dt > 0)
        a = aloc + (a - aloc) * std::exp(-dt * 2 * set_.av_length * vs / H);
      break;
    }
    case ViscositySwitch::morris_monaghan: {
      // Morris & Monaghan (1997) eq. 12, implicit in alpha over the step
      if (dt > 0) {
        const double itau = 2 * set_.av_length * p.c / H, src = std::max(0.0, -divv);
        a = (a + dt * (set_.alpha_min * itau + src * set_.alpha_max)) / (1 + dt * (itau + src));
      }
      break;
    }
  }
  alpha_[i] = a;
  double bal = 1;
  if (set_.balsara) {
    // Balsara (1995): suppresses viscosity in shear flows
    const double ad = std::abs(divv);
    bal = ad / (ad + w.curl[i] + 1e-4 * p.c / H);
  }
  p.alpha = a * bal;
}

// ------------------------------------------------------------------------------------------------ forces

template <int Dim>
void Sph<Dim>::forces(const std::vector<Vec3>& pos, Workspace& w) {
  const std::size_t n = pos.size();
  fit(acc_, n);
  fit(ds_, n);
  fit(vsig_, n);
  const Kernel kernel = kernel_;
  PairParams pp;
  pp.psph = psph();
  pp.alpha_conduction = set_.alpha_conduction;
#pragma omp parallel for schedule(dynamic, 256) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i)
    force_on(i, pos, w, w.lists.nb.data() + w.lists.off[i], w.lists.nb.data() + w.lists.off[i + 1], kernel, pp);
}

// One entry of particle i's symmetric list as i sees it: Fi = m_i dv_i/dt and ei = m_i du_i/dt from the
// pair, ej the partner's m_j du_j/dt. Each pair is evaluated with the lower index as A, so i's share
// is exactly minus its partner's. Returns skip (outside both supports), own (a wall ghost or a
// periodic image of i itself, evaluated from this side only) or pair.
template <int Dim>
typename Sph<Dim>::PairSeen Sph<Dim>::pair_seen_from(std::size_t i, NeighbourEntry entry, const std::vector<Vec3>& pos,
                                                     const Workspace& w, const Kernel& kernel, const PairParams& pp,
                                                     PairShare& out) const {
  const std::uint32_t j = neighbour_index(entry);
  const std::uint8_t code = neighbour_image(entry);
  const Vec3 d = dom_.displacement(pos[i], pos[j], code);
  const double r2 = dot(d, d), Hm = std::max(w.pk[i].H, w.pk[j].H);
  if (!(r2 < Hm * Hm)) return PairSeen::skip;
  if (xf_[code].mirror || j == i) {
    Part bp = w.pk[j];
    image_part(bp, code);
    const PairResult<Dim> r = pair_interaction<Dim>(w.pk[i], bp, d, kernel, pp);
    out.F = r.F;
    out.ei = r.eA;
    out.ej = 0;
    out.vsig = r.vsig;
    return PairSeen::own;
  }
  if (i < j) {
    const PairResult<Dim> r = pair_interaction<Dim>(w.pk[i], w.pk[j], d, kernel, pp);
    out.F = r.F;
    out.ei = r.eA;
    out.ej = r.eB;
    out.vsig = r.vsig;
  } else {
    const Vec3 dj = dom_.displacement(pos[j], pos[i], ParticleDomain::inverse(code));
    const PairResult<Dim> r = pair_interaction<Dim>(w.pk[j], w.pk[i], dj, kernel, pp);
    for (int a = 0; a < Dim; ++a) out.F[a] = -r.F[a];
    out.ei = r.eB;
    out.ej = r.eA;
    out.vsig = r.vsig;
  }
  if (diffusion_in_pairs_) pair_diffusion_clock_.time([&] { add_diffusion(i, j, d, code, pos, w, out); });
  return PairSeen::pair;
}

// The force, du/dt (or dA/dt) and signal speed of particle i from its symmetric list [b, e).
// on_pair(j, seen, share) sees every pair within the supports (the exchange of individual steps,
// sph_exchange.hpp, weights and passes on each one).
template <int Dim>
template <class OnPair>
void Sph<Dim>::force_on(std::size_t i, const std::vector<Vec3>& pos, const Workspace& w, const NeighbourEntry* b,
                        const NeighbourEntry* e_end, const Kernel& kernel, const PairParams& pp, OnPair&& on_pair) {
  const double gm1 = gamma_ - 1;
  std::array<double, Dim> F{};
  double e = 0, vs = 2 * w.pk[i].c;
  for (const NeighbourEntry* it = b; it != e_end; ++it) {
    PairShare sh;
    const PairSeen seen = pair_seen_from(i, *it, pos, w, kernel, pp, sh);
    if (seen == PairSeen::skip) continue;
    for (int a = 0; a < Dim; ++a) F[a] += sh.F[a];
    e += sh.ei;
    vs = std::max(vs, sh.vsig);
    on_pair(neighbour_index(*it), seen, sh);
  }
  const double im = 1 / m_[i];
  Vec3 ai{0, 0, 0};
  for (int a = 0; a < Dim; ++a) ai[a] = F[a] * im;
  acc_[i] = ai;
  const double du = e * im;
  // tsph: dA/dt = (gamma-1) / rho^(gamma-1) du/dt (Springel & Hernquist 2002 eq. 9)
  ds_[i] = psph() ? du : gm1 * du / std::pow(w.pk[i].rho, gm1);
  vsig_[i] = vs;
}

}  // namespace
}  // namespace hb::sph
