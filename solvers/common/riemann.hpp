// Approximate Riemann solvers for the Euler equations of an ideal gas, on one face, in the face frame:
// a state is (rho, normal velocity, NT tangential velocities, P) and a flux is (mass, normal momentum,
// NT tangential momenta, energy) per unit area along the face normal. NT = 2 is the general 3D face;
// the Cartesian solver instantiates NT = Dim - 1 so 1D and 2D carry no dead components.
//
//  - einfeldt_speeds: signal-speed estimates of Einfeldt (1988, SIAM J. Numer. Anal. 25, 294) as used
//    by Batten et al. (1997, SIAM J. Sci. Comput. 18, 1553) eq. 48:
//        S_L = min(u_L - c_L, u~ - c~),  S_R = max(u_R + c_R, u~ + c~)  with Roe averages (~).
//  - pvrs_speeds: Toro's pressure-based estimates (Toro 2009 §10.6) from the PVRS star pressure.
//  - hlle_flux: Harten, Lax & van Leer (1983) with Einfeldt's speeds; Toro (2009) eq. 10.21.
//  - hllc_flux: Toro, Spruce & Speares (1994); Toro (2009) §10.4, contact speed eq. 10.37, star
//    pressure of Batten et al. eq. 36, with the pressure-based speeds (as Athena++'s hllc.cpp; on Sod
//    they follow the shock, 1.74 against the exact 1.75, where the Roe-averaged estimate gives 1.15),
//    written as Athena++ does (fluxes in the frames of the outer waves, weighted by where the contact
//    lies), which makes the mass flux exactly zero when the contact is at rest.
//
//  - exact_flux: the Godunov flux of the exact solution (Toro ch. 4, reference/riemann_exact.hpp)
//    sampled at x/t = 0; tangential velocities are upwinded by the sign of the contact speed u*.
//
// Every approximate solver is pure and exactly antisymmetric in floating point:
//     flux(L, R) == mirror(flux(mirror(R), mirror(L)))   (mirror: vn -> -vn; mass, tangential momentum
//     and energy fluxes change sign, the normal-momentum flux does not),
// because every sum or product is formed symmetrically (a + b == b + a, (-a) - (-b) == b - a). The
// Cartesian solver relies on it for bit-exact mirror symmetry (tests/common/riemann_test.cpp).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "reference/riemann_exact.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb::riemann {

template <int NT = 2>
struct FaceStateT {
  double rho = 1, vn = 0;
  std::array<double, NT> vt{};
  double P = 1;
};

template <int NT = 2>
struct FluxT {
  double mass = 0, mom_n = 0;
  std::array<double, NT> mom_t{};
  double energy = 0;
};

using FaceState = FaceStateT<2>;
using Flux = FluxT<2>;

enum class Kind { hllc, hlle, exact };

inline Kind kind_from_name(std::string_view s) {
  if (s == "hllc") return Kind::hllc;
  if (s == "hlle") return Kind::hlle;
  if (s == "exact") return Kind::exact;
  throw ConfigError("command line", "opt.riemann", "expected one of hllc|hlle|exact");
}

// min/max as plain selects (std::fmin/fmax are library calls unless -ffinite-math-only). Both are
// exactly mirror-consistent: min(-a, -b) == -max(a, b).
inline double min_of(double a, double b) { return b < a ? b : a; }
inline double max_of(double a, double b) { return a < b ? b : a; }

struct WaveSpeeds {
  double left, right;
};

template <int NT>
inline double kinetic_energy_density(const FaceStateT<NT>& w) {
  double v2 = w.vn * w.vn;
  for (int k = 0; k < NT; ++k) v2 += w.vt[k] * w.vt[k];
  return 0.5 * w.rho * v2;
}

template <int NT>
inline double total_energy_density(const FaceStateT<NT>& w, double gamma) {
  return w.P / (gamma - 1) + kinetic_energy_density(w);
}

// The physical flux F(U) along the normal (Toro eq. 3.64, rotated).
template <int NT>
inline FluxT<NT> physical_flux(const FaceStateT<NT>& w, double gamma) {
  FluxT<NT> f;
  const double m = w.rho * w.vn;
  f.mass = m;
  f.mom_n = m * w.vn + w.P;
  for (int k = 0; k < NT; ++k) f.mom_t[k] = m * w.vt[k];
  f.energy = (total_energy_density(w, gamma) + w.P) * w.vn;
  return f;
}

// Einfeldt / Batten et al. eq. 48. The Roe-averaged sound speed is formed as
//   c~^2 = (sL cL^2 + sR cR^2)/(sL + sR) + (gamma-1)/2 sL sR |vR - vL|^2/(sL + sR)^2,  s = sqrt(rho),
// which equals (gamma - 1)(H~ - |v~|^2/2) but is manifestly positive.
template <int NT>
inline WaveSpeeds einfeldt_speeds(const FaceStateT<NT>& L, const FaceStateT<NT>& R, double gamma) {
  const double cl2 = gamma * L.P / L.rho, cr2 = gamma * R.P / R.rho;
  const double sl = std::sqrt(L.rho), sr = std::sqrt(R.rho);
  const double isum = 1.0 / (sl + sr);
  const double wl = sl * isum, wr = sr * isum;
  const double u = wl * L.vn + wr * R.vn;
  double dv2 = (R.vn - L.vn) * (R.vn - L.vn);
  for (int k = 0; k < NT; ++k) dv2 += (R.vt[k] - L.vt[k]) * (R.vt[k] - L.vt[k]);
  const double c2 = wl * cl2 + wr * cr2 + 0.5 * (gamma - 1) * (wl * wr) * dv2;
  const double c = std::sqrt(c2);
  return {min_of(L.vn - std::sqrt(cl2), u - c), max_of(R.vn + std::sqrt(cr2), u + c)};
}

// Pressure-based estimates (Toro 2009 §10.6, as Athena++'s hllc.cpp): the PVRS star pressure
//   p* = max(0, (pL + pR)/2 + (uL - uR) rho_a c_a / 2),  rho_a, c_a the arithmetic means,
// and S_L = u_L - c_L q_L, S_R = u_R + c_R q_R, q_K = sqrt(1 + (gamma+1)/(2 gamma) (p*/p_K - 1)) for
// p* > p_K (a shock), 1 otherwise. They follow shocks closely where Roe averages lag behind them.
template <int NT>
inline WaveSpeeds pvrs_speeds(const FaceStateT<NT>& L, const FaceStateT<NT>& R, double gamma) {
  const double cl = std::sqrt(gamma * L.P / L.rho), cr = std::sqrt(gamma * R.P / R.rho);
  const double rc = (0.5 * (L.rho + R.rho)) * (0.5 * (cl + cr));
  const double pm = max_of(0.0, 0.5 * ((L.P + R.P) + (L.vn - R.vn) * rc));
  const double k = (gamma + 1) / (2 * gamma);
  const double ql = pm > L.P ? std::sqrt(1 + k * (pm / L.P - 1)) : 1.0;
  const double qr = pm > R.P ? std::sqrt(1 + k * (pm / R.P - 1)) : 1.0;
  return {L.vn - cl * ql, R.vn + cr * qr};
}

// HLLE (Toro eq. 10.21) with bm = min(S_L, 0), bp = max(S_R, 0) so one formula covers the supersonic
// cases: F = (bp F_L - bm F_R + bp bm (U_R - U_L)) / (bp - bm).
template <int NT>
inline FluxT<NT> hlle_flux(const FaceStateT<NT>& L, const FaceStateT<NT>& R, double gamma, const WaveSpeeds& s) {
  const double bm = min_of(s.left, 0.0), bp = max_of(s.right, 0.0);
  const double bpm = bp * bm, inv = 1.0 / (bp - bm);
  const FluxT<NT> fl = physical_flux(L, gamma), fr = physical_flux(R, gamma);
  FluxT<NT> f;
  f.mass = ((bp * fl.mass - bm * fr.mass) + bpm * (R.rho - L.rho)) * inv;
  f.mom_n = ((bp * fl.mom_n - bm * fr.mom_n) + bpm * (R.rho * R.vn - L.rho * L.vn)) * inv;
  for (int k = 0; k < NT; ++k)
    f.mom_t[k] = ((bp * fl.mom_t[k] - bm * fr.mom_t[k]) + bpm * (R.rho * R.vt[k] - L.rho * L.vt[k])) * inv;
  f.energy =
      ((bp * fl.energy - bm * fr.energy) + bpm * (total_energy_density(R, gamma) - total_energy_density(L, gamma))) *
      inv;
  return f;
}

template <int NT>
inline FluxT<NT> hlle_flux(const FaceStateT<NT>& L, const FaceStateT<NT>& R, double gamma) {
  return hlle_flux(L, R, gamma, einfeldt_speeds(L, R, gamma));
}

// HLLC. `star_positive` tells whether the two star states are physical: the contact lies strictly
// between the outer waves (so both star densities rho*_K = rho_K (S_K - u_K)/(S_K - S*) are positive)
// and the star pressure is positive. When it is not, the pressure is clipped at zero as in Athena++;
// hllc_flux_with_fallback below switches to HLLE instead.
template <int NT>
inline FluxT<NT> hllc_flux(const FaceStateT<NT>& L, const FaceStateT<NT>& R, double gamma, const WaveSpeeds& s,
                           bool& star_positive) {
  const double al = s.left, ar = s.right;
  const double bm = min_of(al, 0.0), bp = max_of(ar, 0.0);
  // Contact speed (Toro eq. 10.37) and star pressure (Batten et al. eq. 36) in the form
  //   S* = (tl - tr)/(ml + mr),  p* = (ml tr + mr tl)/(ml + mr),  ml = rho_L (u_L - S_L) > 0,
  //   mr = rho_R (S_R - u_R) > 0,  tK = p_K + rho_K u_K (u_K - S_K).
  const double vxl = L.vn - al, vxr = R.vn - ar;
  const double tl = L.P + (vxl * L.rho) * L.vn;
  const double tr = R.P + (vxr * R.rho) * R.vn;
  const double ml = L.rho * vxl;
  const double mr = -(R.rho * vxr);
  const double imlr = 1.0 / (ml + mr);
  const double am = (tl - tr) * imlr;
  double cp = (ml * tr + mr * tl) * imlr;
  star_positive = (am > al) && (am < ar) && (cp > 0);
  cp = max_of(cp, 0.0);
  // Fluxes of L and R in the frames moving with bm and bp: F_K - b_K U_K.
  const double ul = L.vn - bm, ur = R.vn - bp;
  const double el = total_energy_density(L, gamma), er = total_energy_density(R, gamma);
  // Weights: S* >= 0 selects F*_L = sl (F_L - bm U_L) + sm p* (0, 1, 0, S*); S* < 0 selects F*_R.
  double sl, sr, sm;
  if (am >= 0) {
    const double d = am - bm, id = 1.0 / d;
    sl = d > 0 ? am * id : 1.0;
    sm = d > 0 ? -bm * id : 0.0;
    sr = 0.0;
  } else {
    const double d = bp - am, id = 1.0 / d;
    sr = d > 0 ? -am * id : 1.0;
    sm = d > 0 ? bp * id : 0.0;
    sl = 0.0;
  }
  FluxT<NT> f;
  f.mass = sl * (L.rho * ul) + sr * (R.rho * ur);
  f.mom_n = sl * ((L.rho * L.vn) * ul + L.P) + sr * ((R.rho * R.vn) * ur + R.P) + sm * cp;
  for (int k = 0; k < NT; ++k) f.mom_t[k] = sl * ((L.rho * L.vt[k]) * ul) + sr * ((R.rho * R.vt[k]) * ur);
  f.energy = sl * (el * ul + L.P * L.vn) + sr * (er * ur + R.P * R.vn) + (sm * cp) * am;
  return f;
}

template <int NT>
inline FluxT<NT> hllc_flux(const FaceStateT<NT>& L, const FaceStateT<NT>& R, double gamma) {
  bool ok;
  return hllc_flux(L, R, gamma, pvrs_speeds(L, R, gamma), ok);
}

// HLLC where its star states are physical, HLLE with Einfeldt's speeds (positively conservative,
// Einfeldt et al. 1991, J. Comput. Phys. 92, 273) elsewhere; `fallbacks` counts the switches.
template <int NT>
inline FluxT<NT> hllc_flux_with_fallback(const FaceStateT<NT>& L, const FaceStateT<NT>& R, double gamma,
                                         std::int64_t& fallbacks) {
  bool ok;
  const FluxT<NT> f = hllc_flux(L, R, gamma, pvrs_speeds(L, R, gamma), ok);
  if (ok) [[likely]]
    return f;
  ++fallbacks;
  return hlle_flux(L, R, gamma, einfeldt_speeds(L, R, gamma));
}

// Mirror image of a state or flux through the face (vn -> -vn).
template <int NT>
inline FaceStateT<NT> mirror(const FaceStateT<NT>& w) {
  FaceStateT<NT> m = w;
  m.vn = -w.vn;
  return m;
}

template <int NT>
inline FluxT<NT> mirror(const FluxT<NT>& f) {
  FluxT<NT> m;
  m.mass = -f.mass;
  m.mom_n = f.mom_n;
  for (int k = 0; k < NT; ++k) m.mom_t[k] = -f.mom_t[k];
  m.energy = -f.energy;
  return m;
}

// Godunov flux of the exact Riemann solution (Toro §4.5 sampled at x/t = 0; eq. 6.18 for F).
template <int NT>
inline FluxT<NT> exact_flux(const FaceStateT<NT>& L, const FaceStateT<NT>& R, double gamma) {
  const ref::RiemannExact rs(gamma, {L.rho, L.vn, L.P}, {R.rho, R.vn, R.P});
  const ref::RiemannState w0 = rs.sample(0.0);
  FaceStateT<NT> g;
  g.rho = w0.rho;
  g.vn = w0.u;
  g.vt = rs.u_star() >= 0 ? L.vt : R.vt;
  g.P = w0.P;
  return physical_flux(g, gamma);
}

// Run-time dispatch for code that is not a hot loop (tests, tools).
template <int NT>
inline FluxT<NT> flux(Kind k, const FaceStateT<NT>& L, const FaceStateT<NT>& R, double gamma, bool hlle_fallback,
                      std::int64_t& fallbacks) {
  switch (k) {
    case Kind::hlle:
      return hlle_flux(L, R, gamma);
    case Kind::exact:
      return exact_flux(L, R, gamma);
    case Kind::hllc:
      if (hlle_fallback) return hllc_flux_with_fallback(L, R, gamma, fallbacks);
      return hllc_flux(L, R, gamma);
  }
  return {};
}

}  // namespace hb::riemann
