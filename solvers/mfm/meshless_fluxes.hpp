// Fluxes: the pair Riemann problem on the effective face (HLLC / exact), in the face frame, for MFM (Lagrangian face)
// and MFV (face at rest). Part of the one translation unit meshless.cpp, which includes it once, in its order: the
// rooms of a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

// ------------------------------------------------------------------------------------------------ fluxes

// The state of an image of a particle: gradients and B mirrored with the positions, velocity
// reflected at reflective walls, the fixed state with zero gradients at inflow walls.
template <int Dim>
void Meshless<Dim>::transform_image(Pack& p, std::uint8_t code) const {
  const ImageTransform& t = xf_[code];
  if (!t.mirror) return;
  for (int k = 0; k < Dim; ++k)
    for (int l = 0; l < Dim; ++l) p.B[k * Dim + l] *= t.sx[k] * t.sx[l];
  if (t.inflow) {
    p.w[0] = t.inflow_state.rho;
    for (int a = 0; a < Dim; ++a) p.w[1 + a] = t.inflow_state.v[a];
    p.w[NQ - 1] = t.inflow_state.P;
    p.g = Grad{};
    p.c = sound(p.w);
    return;
  }
  for (int a = 0; a < Dim; ++a) p.w[1 + a] *= t.sv[a];
  for (int q = 0; q < NQ; ++q) {
    const double sq = q >= 1 && q <= Dim ? t.sv[q - 1] : 1.0;
    for (int l = 0; l < Dim; ++l) p.g[q * Dim + l] *= t.sx[l] * sq;
  }
}

// Flux through the face from a to the image `code` of b (b's record already transformed).
template <int Dim>
PairFlux<Dim> Meshless<Dim>::pair_flux(const Pack& pa, const Pack& pb, std::uint8_t code, Counters& cnt) const {
  PairFlux<Dim> out;
  std::array<double, Dim> d;
  double r2 = 0;
  if (code == 0) {
    for (int k = 0; k < Dim; ++k) {
      d[k] = pb.x[k] - pa.x[k];
      r2 += d[k] * d[k];
    }
  } else {
    const Vec3 d3 = dom_.displacement(pa.x, pb.x, code);
    for (int k = 0; k < Dim; ++k) {
      d[k] = d3[k];
      r2 += d[k] * d[k];
    }
  }
  const double r = std::sqrt(r2), inv_r = 1 / r;
  // --- the effective face (H15 eq. 18, meshless_geometry.hpp)
  const EffectiveFace face = effective_face(pa, pb, d, r, inv_r);
  const std::array<double, Dim>& A = face.A;
  if (face.sph) ++cnt.sph_faces;
  double A2 = 0;
  for (int k = 0; k < Dim; ++k) A2 += A[k] * A[k];
  const double area = std::sqrt(A2);
  // --- signal speed (thesis eq. 3.18)
  const Prim& wa_c = pa.w;
  const Prim& wb_c = pb.w;
  double vd = 0;
  for (int k = 0; k < Dim; ++k) vd += (wb_c[1 + k] - wa_c[1 + k]) * d[k];
  const double vapp = std::min(0.0, vd * inv_r);
  out.vsig = pa.c + pb.c - vapp;
  if (!(area > 0)) return out;
  const double inv_area = 1 / area;
  std::array<double, Dim> nrm;
  for (int k = 0; k < Dim; ++k) nrm[k] = A[k] * inv_area;
  const double frac = set_.quadrature == Quadrature::midpoint ? 0.5 : pa.H / (pa.H + pb.H);
  Prim fa = wa_c, fb = wb_c;
  if (set_.order >= 2) {
    const bool smooth = pa.smooth && pb.smooth;
    const double psi1 = smooth ? kPsi1Smooth : kPsi1, psi2 = smooth ? kPsi2Smooth : kPsi2;
    for (int q = 0; q < NQ; ++q) {
      double da = 0, db = 0;
      for (int l = 0; l < Dim; ++l) {
        da += pa.g[q * Dim + l] * d[l];
        db += pb.g[q * Dim + l] * d[l];
      }
      fa[q] = wa_c[q] + frac * da;
      fb[q] = wb_c[q] + (frac - 1) * db;
      if (set_.limiter == SlopeLimiter::pairwise)
        pairwise_limit(wa_c[q], wb_c[q], fa[q], fb[q], frac, psi1, psi2, q == 0 || q == NQ - 1);
    }
    if (!(fa[0] > 0 && fb[0] > 0 && fa[NQ - 1] > 0 && fb[NQ - 1] > 0)) {
      fa = wa_c;
      fb = wb_c;
      ++cnt.face_fallbacks;
    }
  }
  // face frame: velocity interpolated to the face point
  std::array<double, Dim> vf;
  double vfn = 0;
  for (int k = 0; k < Dim; ++k) {
    vf[k] = wa_c[1 + k] + frac * (wb_c[1 + k] - wa_c[1 + k]);
    vfn += vf[k] * nrm[k];
  }
  riemann::FaceStateT<0> L, R;
  double vnl = 0, vnr = 0;
  auto face_states = [&]() {
    L.rho = fa[0];
    R.rho = fb[0];
    L.P = fa[NQ - 1];
    R.P = fb[NQ - 1];
    double sl = 0, sr = 0;
    for (int k = 0; k < Dim; ++k) {
      sl += fa[1 + k] * nrm[k];
      sr += fb[1 + k] * nrm[k];
    }
    vnl = sl - vfn;
    vnr = sr - vfn;
    L.vn = vnl;
    R.vn = vnr;
  };
  riemann::WaveSpeeds speeds{};  // of the last L, R given to HLLC (MFV's flux reuses them)
  auto solve_star = [&]() {
    if (set_.riemann == riemann::Kind::exact) return exact_star_state(L, R, gamma_);
    speeds = riemann::pvrs_speeds(L, R, gamma_);
    StarState st = star_state(L, R, speeds);
    if (!st.ok) {
      st = exact_star_state(L, R, gamma_);
      ++cnt.exact_fallbacks;
    }
    return st;
  };
  face_states();
  StarState st = solve_star();
  if (set_.order >= 2) {
    // GIZMO's safeguard: the star pressure may not exceed 1.1 max_k (P_k + rho_k v_approach^2) of the
    // two centre states (twice that for MFV); a reconstruction that implies more is replaced by the
    // first-order states.
    const double v2 = vapp * vapp;
    double plim = 1.1 * std::max(wa_c[NQ - 1] + wa_c[0] * v2, wb_c[NQ - 1] + wb_c[0] * v2);
    if (set_.motion == FaceMotion::mfv) plim *= 2;
    if (!(st.p <= plim)) {
      fa = wa_c;
      fb = wb_c;
      face_states();
      st = solve_star();
      ++cnt.face_fallbacks;
    }
  }
  if (set_.motion == FaceMotion::mfm) {
    const double pa_ = st.p * area;
    for (int k = 0; k < Dim; ++k) out.mom[k] = pa_ * nrm[k];
    out.energy = pa_ * (st.u + vfn);
    return out;
  }
  // MFV: the full Godunov flux in the face frame (normal part from HLLC or the exact solver; the
  // tangential velocity is carried by the mass flux from its upwind side), de-boosted to the lab.
  riemann::FluxT<0> f;
  if (set_.riemann == riemann::Kind::exact) {
    f = riemann::exact_flux(L, R, gamma_);
  } else {
    bool ok;
    f = riemann::hllc_flux(L, R, gamma_, speeds, ok);
    if (!ok) {
      f = riemann::exact_flux(L, R, gamma_);
      ++cnt.exact_fallbacks;
    }
  }
  std::array<double, Dim> vt;
  double vt2 = 0;
  {
    const Prim& up = f.mass >= 0 ? fa : fb;
    const double vn = f.mass >= 0 ? vnl : vnr;
    for (int k = 0; k < Dim; ++k) {
      vt[k] = (up[1 + k] - vf[k]) - vn * nrm[k];
      vt2 += vt[k] * vt[k];
    }
  }
  std::array<double, Dim> mom;
  double vf2 = 0, vfm = 0;
  for (int k = 0; k < Dim; ++k) {
    mom[k] = f.mom_n * nrm[k] + f.mass * vt[k];
    vf2 += vf[k] * vf[k];
    vfm += vf[k] * mom[k];
  }
  const double e_face = f.energy + 0.5 * vt2 * f.mass;
  out.mass = area * f.mass;
  for (int k = 0; k < Dim; ++k) out.mom[k] = area * (mom[k] + vf[k] * f.mass);
  out.energy = area * (e_face + vfm + 0.5 * vf2 * f.mass);
  return out;
}

template <int Dim>
void Meshless<Dim>::fluxes(const std::vector<Vec3>& pos, const std::vector<double>& H, Workspace& w,
                           Counters& cnt) const {
  const std::size_t n = pos.size();
  w.dm.resize(n);  // every entry is written below
  w.dE.resize(n);
  w.dp.resize(n);
  w.vsig.resize(n);
  auto owned = [](std::uint32_t i, std::uint32_t j, std::uint8_t code) {
    if (ParticleDomain::mirrored(code)) return true;
    return i < j || (i == j && code < ParticleDomain::inverse(code));
  };
  if (stored_) fit(w.pair, w.lists.nb.size());
  auto eval = [&](std::uint32_t a, std::uint32_t b, std::uint8_t code, Counters& c) {
    if (!xf_[code].mirror) return pair_flux(w.pk[a], w.pk[b], code, c);
    Pack pb = w.pk[b];
    transform_image(pb, code);
    return pair_flux(w.pk[a], pb, code, c);
  };
  std::int64_t ex = 0, ff = 0, sf = 0;
#pragma omp parallel reduction(+ : ex, ff, sf) if (n >= kParallelMin)
  {
    Counters c;
    if (stored_) {
#pragma omp for schedule(dynamic, 128)
      for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t k = w.lists.off[i]; k < w.lists.off[i + 1]; ++k) {
          const std::uint32_t j = neighbour_index(w.lists.nb[k]);
          const std::uint8_t code = neighbour_image(w.lists.nb[k]);
          if (owned(std::uint32_t(i), j, code)) w.pair[k] = eval(std::uint32_t(i), j, code, c);
        }
    }
#pragma omp for schedule(dynamic, 128)
    for (std::size_t i = 0; i < n; ++i) {
      double dm = 0, dE = 0, vs = 0;
      std::array<double, Dim> dp{};
      Counters dummy;
      for (std::uint32_t k = w.lists.off[i]; k < w.lists.off[i + 1]; ++k) {
        const std::uint32_t j = neighbour_index(w.lists.nb[k]);
        const std::uint8_t code = neighbour_image(w.lists.nb[k]);
        const bool own = owned(std::uint32_t(i), j, code);
        PairFlux<Dim> f;
        if (stored_) {
          f = own ? w.pair[k] : w.pair[w.partner[k]];
        } else if (own) {
          f = eval(std::uint32_t(i), j, code, c);
        } else {
          f = eval(j, std::uint32_t(i), ParticleDomain::inverse(code), dummy);
        }
        const double s = own ? -1.0 : 1.0;
        dm += s * f.mass;
        for (int a = 0; a < Dim; ++a) dp[a] += s * f.mom[a];
        dE += s * f.energy;
        vs = std::max(vs, f.vsig);
      }
      w.dm[i] = dm;
      w.dp[i] = dp;
      w.dE[i] = dE;
      w.vsig[i] = vs;
    }
    ex += c.exact_fallbacks;
    ff += c.face_fallbacks;
    sf += c.sph_faces;
  }
  cnt.exact_fallbacks += ex;
  cnt.face_fallbacks += ff;
  cnt.sph_faces += sf;
}

}  // namespace
}  // namespace hb::mfm
