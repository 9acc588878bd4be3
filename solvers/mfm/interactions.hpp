// The pairwise pieces of the meshless Godunov methods of Hopkins (2015, MNRAS 450, 53; "H15"), as
// small pure functions so each can be tested alone:
//  - pairwise_limit: the pair-wise slope limiter of H15 appendix B (eq. B2): a face value
//    reconstructed from particle i may overshoot the pair's extrema by psi1 |q_i - q_j| and the
//    linear interpolant at the face by psi2 |q_i - q_j|, never more; a bound that would change the
//    sign of a positive quantity (rho, P) is taken as a logarithmic one instead, keeping them positive.
//    psi1 = 1/2 as H15; psi2 = 3/8, the value of GIZMO's public reconstruct_face_states (H15 quotes
//    1/4; GIZMO's comment calls 1/4 and 3/8 both good and 1/2 unstable); relaxed in smooth flow (below).
//  - gradient_limiter: the per-particle limiter applied to the least-squares gradients before the
//    pairwise one (H15 §2.4 and appendix B; GIZMO's local_slopelimiter in form): the gradient is
//    scaled so that its change over a_lim H stays within the smaller of the neighbours' largest rise
//    and drop, with a tolerance of stol times the larger one.
//  - star_state: contact speed S* and pressure p* of the HLLC approximate Riemann solver (Toro 2009
//    eq. 10.37; Batten et al. 1997 eq. 36) with the pressure-based wave speeds of
//    solvers/common/riemann.hpp (Toro §10.6); exact_star_state: the same from the exact solver
//    (Toro ch. 4), the fallback where HLLC's star state is not physical. MFM needs only these two
//    numbers: in the frame of the contact the mass flux vanishes (H15 §2.4: the face moves with the
//    contact wave), the momentum flux is p* n and the energy flux p* S* (plus the face motion).
#pragma once
#include <algorithm>
#include <cmath>

#include "reference/riemann_exact.hpp"
#include "solvers/common/kernels.hpp"  // bit_select
#include "solvers/common/riemann.hpp"

namespace hb::mfm {

// Limiter constants. Across shocks and contacts (non-smooth pairs, below) H15 appendix B's psi1 = 1/2
// and GIZMO's psi2 = 3/8, and no overshoot in the gradient limiter. Where density and pressure vary
// by less than kSmoothRatio over both kernels the limiters are relaxed (psi1 = 1, no midpoint bound,
// 10% overshoot of the gradient limiter as GIZMO allows for pure hydro): smooth extrema such as the
// Gresho vortex's peak are not clipped (its retention at 64^2, t = 1: 0.899 strict, 0.965 relaxed),
// while the strict limits keep cold gas ahead of a Sedov shock from being fed extrapolated hot states
// (which drove its internal energy negative).
inline constexpr double kPsi1 = 0.5;
inline constexpr double kPsi2 = 0.375;
inline constexpr double kPsi1Smooth = 1.0;
inline constexpr double kPsi2Smooth = 1e300;
inline constexpr double kStol = 0.1;
inline constexpr double kSmoothRatio = 1.5;

// Limits the face values of one quantity of a pair. qi, qj: the two centre values; fi, fj: the face
// values reconstructed from i and from j (modified in place); frac: |x_face - x_i| / |x_j - x_i|.
inline void pairwise_limit(double qi, double qj, double& fi, double& fj, double frac, double psi1, double psi2,
                           bool positive) {
  if (qi == qj) {
    fi = fj = qi;
    return;
  }
  const double dq = std::abs(qi - qj);
  const double d1 = psi1 * dq, d2 = psi2 * dq;
  const double qmin = std::min(qi, qj), qmax = std::max(qi, qj);
  // allowed extrema: min - d1, max + d1, unless that crosses zero (then the logarithmic version)
  double lo = qmin - d1, hi = qmax + d1;
  if (positive && lo < 0) lo = qmin / (1 + d1 / qmin);
  const double mid = qi + frac * (qj - qi);  // linear interpolant at the face
  // if qi < qj: i's face value lies in [lo, mid + d2], j's in [mid - d2, hi]; otherwise the mirror
  // case. Both cases are clamped and one is selected rather than branched on: the sign of qj - qi is
  // random from pair to pair, so the branch would be mispredicted about half the time.
  double ai = fi < lo ? lo : fi, aj = fj > hi ? hi : fj;  // qi < qj
  ai = ai > mid + d2 ? mid + d2 : ai;
  aj = aj < mid - d2 ? mid - d2 : aj;
  double bi = fi > hi ? hi : fi, bj = fj < lo ? lo : fj;  // qi > qj
  bi = bi < mid - d2 ? mid - d2 : bi;
  bj = bj > mid + d2 ? mid + d2 : bj;
  const bool rising = qi < qj;
  fi = bit_select(rising, ai, bi);
  fj = bit_select(rising, aj, bj);
}

// Scale factor (<= 1) for a gradient of magnitude |grad| at a particle whose neighbours rise by at
// most `rise` >= 0 and drop by at most `drop` >= 0 from its own value; reach = a_lim H.
inline double gradient_limiter(double grad_norm, double rise, double drop, double reach, double stol) {
  if (!(grad_norm > 0)) return 1.0;
  const double small = rise < drop ? rise : drop, large = rise < drop ? drop : rise;
  double allowed = small + stol * large;
  if (allowed > large) allowed = large;
  const double a = allowed / (reach * grad_norm);
  return a < 1 ? a : 1.0;
}

struct StarState {
  double p = 0, u = 0;  // star pressure and contact speed in the face frame
  bool ok = false;      // both star states physical (contact between the outer waves, p* > 0)
};

// HLLC star state (Toro 2009 eq. 10.37 for S*, Batten et al. 1997 eq. 36 for p*), written with the
// mass fluxes through the outer waves ml = rho_L (u_L - S_L) > 0, mr = rho_R (S_R - u_R) > 0:
//   S* = (P_L - P_R + ml u_L + mr u_R) / (ml + mr),  p* = (mr P_L + ml P_R + ml mr (u_L - u_R)) / (ml + mr).
// s: the wave speeds of L and R (riemann::pvrs_speeds), which MFV's HLLC flux then reuses.
inline StarState star_state(const riemann::FaceStateT<0>& L, const riemann::FaceStateT<0>& R,
                            const riemann::WaveSpeeds& s) {
  const double ml = L.rho * (L.vn - s.left), mr = R.rho * (s.right - R.vn);
  const double inv = 1.0 / (ml + mr);
  StarState st;
  st.u = ((L.P - R.P) + (ml * L.vn + mr * R.vn)) * inv;
  st.p = ((mr * L.P + ml * R.P) + (ml * mr) * (L.vn - R.vn)) * inv;
  st.ok = ml > 0 && mr > 0 && st.p > 0 && st.u > s.left && st.u < s.right && std::isfinite(st.p);
  return st;
}

inline StarState star_state(const riemann::FaceStateT<0>& L, const riemann::FaceStateT<0>& R, double gamma) {
  return star_state(L, R, riemann::pvrs_speeds(L, R, gamma));
}

inline StarState exact_star_state(const riemann::FaceStateT<0>& L, const riemann::FaceStateT<0>& R, double gamma) {
  const ref::RiemannExact rs(gamma, {L.rho, L.vn, L.P}, {R.rho, R.vn, R.P});
  StarState st;
  st.p = rs.p_star();
  st.u = rs.u_star();
  st.ok = true;
  return st;
}

}  // namespace hb::mfm
