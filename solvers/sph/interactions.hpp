// The SPH pair interaction: one function gives the hydrodynamic force, the artificial viscosity and
// the artificial conductivity between a particle A and a neighbour (or neighbour image) B. The
// solver evaluates it with the pair in a fixed order from both sides, so the force on B is exactly
// minus the force on A (momentum conserved to round-off) and each energy term enters both particles
// as the same number.
//
// General SPH of Hopkins (2013, MNRAS 428, 2840; "H13"), §2 eqs. 7-10: with particle weights x_i and
// the smoothed y_i = sum_j x_j W(r_ij, H_i), the equation of motion is
//     m_i dv_i/dt = - sum_j x_i x_j [ P_i f_ij / y_i^2 grad_i W(H_i) + P_j f_ji / y_j^2 grad_i W(H_j) ],
// and with the smoothing length fixed by the number density n_i = sum_j W(r_ij, H_i) (N = V_d H^d n)
// the grad-h factor is (H13 eq. 9 with x~ = 1)
//     f_ij = 1 - corr_i / x_j,  corr_i = [H_i/(d n_i) dy_i/dH_i] / [1 + H_i/(d n_i) dn_i/dH_i].
//  - psph (H13 §2.2, "pressure-energy"; H15 appendix F2): x_i = (gamma-1) m_i u_i, y_i = P_i (the
//    smoothed pressure), and du_i/dt = sum_j x_i x_j P_i f_ij / (m_i y_i^2) (v_i - v_j) . grad_i W(H_i)
//    (H13 eq. 18); total energy is conserved by construction for any f_ij.
//  - tsph (Springel & Hernquist 2002 eqs. 7-8 / Springel 2005 eq. 7): x_i = m_i, y_i = rho_i,
//    P_i = A_i rho_i^gamma; the entropy A changes only by dissipation. With equal masses f_ij is
//    GADGET-2's f_i = [1 + H_i/(d rho_i) d rho_i/dH_i]^-1.
// f_ij is clamped to [1/2, 2] (it diverges where a cold particle neighbours a hot one in psph); the
// clamp changes neither conservation law, both depend only on the pair symmetry.
//
// Artificial viscosity: Monaghan (1997, JCP 136, 298) signal-velocity form as in GADGET-2 (Springel
// 2005 eqs. 13-14): for approaching pairs (w_ij = v_ij . x_ij / r_ij < 0)
//     Pi_ij = -(alpha_ij / 2) v_sig,ij w_ij / rho_ij,  v_sig,ij = c_i + c_j - 3 w_ij,
//     dv_i/dt = -sum_j m_j Pi_ij grad_i W_ij,  du_i/dt = (1/2) sum_j m_j Pi_ij v_ij . grad_i W_ij,
// with W_ij the mean of the two kernels' gradients, rho_ij the mean density, alpha_ij the mean of the
// particles' alpha_i B_i (switched alpha times the Balsara 1995 shear factor, Part::alpha).
// Artificial conductivity (psph): Price (2008, JCP 227, 10040) eq. 28 with his v_sig^u =
// sqrt(|P_i - P_j| / rho_ij) (eq. 29): du_i/dt = sum_j m_j alpha_u v_sig^u (u_i - u_j) / rho_ij
// (x^_ij . grad_i W_ij).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

#include "solvers/common/kernels.hpp"
#include "problems/vocabulary/vec.hpp"

namespace hb::sph {

// What a pair needs from one particle (positions enter only through the displacement).
struct Part {
  Vec3 v{0, 0, 0};  // velocity (predicted to the force time)
  double m = 1;
  double H = 1;      // kernel support radius
  double xw = 1;     // weight x_i (H13): (gamma-1) m u (psph) or m (tsph)
  double y = 1;      // y_i = sum_j x_j W(H_i): P (psph) or rho (tsph)
  double P = 1;      // pressure
  double corr = 0;   // grad-h correction corr_i (file comment)
  double rho = 1;    // mass density sum_j m_j W(H_i)
  double c = 1;      // sound speed
  double u = 1;      // specific internal energy (conductivity)
  double alpha = 0;  // artificial viscosity coefficient times the Balsara factor
};

template <int Dim>
struct PairResult {
  std::array<double, Dim> F{};  // m_A dv_A/dt from this pair (B receives -F)
  double eA = 0, eB = 0;        // m_A du_A/dt, m_B du_B/dt
  double vsig = 0;              // c_A + c_B - 3 min(w, 0)
};

struct PairParams {
  bool psph = true;
  double alpha_conduction = 0;
};

inline double gradh_factor(double corr, double x_other) {
  const double f = 1 - corr / x_other;
  return std::clamp(f, 0.5, 2.0);
}

// d = x_B - x_A (B as the image A sees). Kernel gradients: grad_A W(r, H) = -d W'(r, H) / r.
template <int Dim>
PairResult<Dim> pair_interaction(const Part& A, const Part& B, const Vec3& d, const Kernel& K, const PairParams& pp) {
  PairResult<Dim> out;
  double r2 = 0, vd = 0;
  for (int a = 0; a < Dim; ++a) {
    r2 += d[a] * d[a];
    vd += (A.v[a] - B.v[a]) * d[a];
  }
  out.vsig = A.c + B.c;
  if (!(r2 > 0)) return out;
  const double r = std::sqrt(r2), ir = 1 / r;
  const double qa = r / A.H, qb = r / B.H;
  const double WpA = qa < 1 ? K.norm(A.H) / A.H * K.df(qa) : 0.0;  // dW/dr (<= 0)
  const double WpB = qb < 1 ? K.norm(B.H) / B.H * K.df(qb) : 0.0;
  const double fAB = gradh_factor(A.corr, B.xw), fBA = gradh_factor(B.corr, A.xw);
  const double xx = A.xw * B.xw;
  const double tA = xx * A.P * fAB / (A.y * A.y), tB = xx * B.P * fBA / (B.y * B.y);
  // hydrodynamic force (H13 eq. 7): grad_A W = -d W'/r
  double s = (tA * WpA + tB * WpB) * ir;
  if (pp.psph) {
    // H13 eq. 18: m_A du_A = tA (v_A - v_B) . grad_A W(H_A), and the same for B with W(H_B)
    out.eA = -tA * vd * WpA * ir;
    out.eB = -tB * vd * WpB * ir;
  }
  const double Wbar = 0.5 * (WpA + WpB);
  const double rhobar = 0.5 * (A.rho + B.rho);
  const double w = -vd * ir;  // v_AB . x_AB / r with x_AB = -d
  if (w < 0) {
    const double vsig = A.c + B.c - 3 * w;
    out.vsig = vsig;
    const double alpha = 0.5 * (A.alpha + B.alpha);
    const double Pi = -0.5 * alpha * vsig * w / rhobar;  // >= 0
    const double mm = A.m * B.m;
    s += mm * Pi * Wbar * ir;                            // -m_A m_B Pi grad_A Wbar
    const double e = 0.5 * mm * Pi * (-vd) * Wbar * ir;  // (1/2) m_A m_B Pi v_AB . grad_A Wbar
    out.eA += e;
    out.eB += e;
  }
  for (int a = 0; a < Dim; ++a) out.F[a] = s * d[a];
  if (pp.psph && pp.alpha_conduction > 0) {
    // x^_AB . grad_A Wbar = Wbar (the unit vector from B to A is -d/r)
    const double vu = std::sqrt(std::abs(A.P - B.P) / rhobar);
    const double e = A.m * B.m * pp.alpha_conduction * vu * (A.u - B.u) / rhobar * Wbar;
    out.eA += e;
    out.eB -= e;
  }
  return out;
}

// ------------------------------------------------------------------------------------------------
// Explicit physical diffusion (effects "viscosity" and "conduction", solvers/effects/effects.hpp),
// evaluated in a pass of its own after the hydro force pass, only when the scene lists them.
//
// With F_AB = -(1/2)(W'(r, H_A) + W'(r, H_B)) / r >= 0 (the mean of the two kernels, symmetric in the
// pair) the SPH second derivative of Brookshaw (1985, Proc. ASA 6, 207) is
//     lap q(x_A) = 2 sum_B V_B (q_B - q_A) F_AB,
// exact for quadratic q in the continuum limit (int F r_a r_b dV = delta_ab for a normalised kernel).
//  - Shear viscosity, stress rho nu (grad v + grad v^T - 2/3 div v I): for uniform rho nu its force is
//    rho nu [lap v + (1/3) grad div v]. The Laplacian part is the pairwise term of Morris, Fox & Zhu
//    (1997, JCP 136, 214), with eta = rho nu and the pair viscosity (eta_A + eta_B)/2,
//        dv_A/dt = sum_B m_B (eta_A + eta_B) / (rho_A rho_B) F_AB (v_B - v_A);
//    the compressional part (1/3) grad(eta div v) / rho is written as a pressure q = -(eta/3) div v in
//    the symmetric SPH gradient (Monaghan 1992, ARA&A 30, 543, eq. 3.3): m_A dv_A/dt = sum_B m_A m_B
//    (q_A / rho_A^2 + q_B / rho_B^2) d Wbar'/r, with its pdV work m_A du_A = -m_A m_B q_A/rho_A^2
//    (v_A - v_B).d Wbar'/r. Both are antisymmetric in the pair: momentum is conserved to round-off;
//    the Laplacian term's kinetic-energy loss F.(v_B - v_A) >= 0 is split half and half as heat.
//    Why not Espanol & Revenga (2003, PRE 67, 026705), whose second-derivative tensor
//    sum_B V_B F_AB [(d+2) e e - 1] (q_B - q_A) gives both parts in one term: on a square lattice with
//    the cubic kernel's 20 neighbours its fourth moments are off by ~8%, and the shear wave then decays
//    2.3% too slowly at 128 particles per wavelength; the split form measures +0.4% (docs/sph.md).
//  - Conduction, heat flux -rho chi grad u: Cleary & Monaghan (1999, JCP 148, 227), Brookshaw's
//    Laplacian with the harmonic mean of kappa = rho chi over the pair (continuous heat flux across
//    a jump in kappa):
//        du_A/dt = sum_B m_B / (rho_A rho_B) (2 kappa_A kappa_B / (kappa_A + kappa_B)) 2 F_AB (u_B - u_A),
//    i.e. 4 chi m_B / (rho_A + rho_B) F_AB (u_B - u_A) for uniform chi; m_A du_A = -m_B du_B exactly.
struct DiffusionPart {
  Vec3 v{0, 0, 0};
  double m = 1, H = 1, rho = 1, u = 1;
  double divv = 0;  // SPH div v of the density pass (the compressional viscous part)
};

template <int Dim>
struct DiffusionResult {
  std::array<double, Dim> F{};  // m_A dv_A/dt (B receives -F)
  double eA = 0, eB = 0;        // m_A du_A/dt, m_B du_B/dt
};

// d = x_B - x_A; nu, chi the kinematic viscosity and the thermal diffusivity (either may be 0).
template <int Dim>
DiffusionResult<Dim> diffusion_pair(const DiffusionPart& A, const DiffusionPart& B, const Vec3& d, const Kernel& K,
                                    double nu, double chi) {
  DiffusionResult<Dim> out;
  double r2 = 0;
  for (int a = 0; a < Dim; ++a) r2 += d[a] * d[a];
  if (!(r2 > 0)) return out;
  const double r = std::sqrt(r2), ir = 1 / r;
  const double qa = r / A.H, qb = r / B.H;
  const double WpA = qa < 1 ? K.norm(A.H) / A.H * K.df(qa) : 0.0;  // dW/dr (<= 0)
  const double WpB = qb < 1 ? K.norm(B.H) / B.H * K.df(qb) : 0.0;
  const double Wbar = 0.5 * (WpA + WpB);
  const double Fab = -Wbar * ir;  // >= 0
  const double mm = A.m * B.m;
  if (nu > 0) {
    // Laplacian part: m_A dv_A = m_A m_B nu (rho_A + rho_B) / (rho_A rho_B) F (v_B - v_A)
    const double k = mm * nu * (A.rho + B.rho) / (A.rho * B.rho) * Fab;
    double work = 0, vd = 0;
    for (int a = 0; a < Dim; ++a) {
      const double dv = B.v[a] - A.v[a];
      out.F[a] = k * dv;
      work += k * dv * dv;  // = F . (v_B - v_A) >= 0: the kinetic energy the pair loses
      vd += (A.v[a] - B.v[a]) * d[a];
    }
    out.eA = out.eB = 0.5 * work;
    // compressional part: q = -(rho nu / 3) div v as a pressure in the symmetric gradient
    const double tA = -mm * (nu / 3) * A.divv / A.rho, tB = -mm * (nu / 3) * B.divv / B.rho;  // m m q / rho^2
    const double s = (tA + tB) * Wbar * ir;
    for (int a = 0; a < Dim; ++a) out.F[a] += s * d[a];
    out.eA -= tA * vd * Wbar * ir;
    out.eB -= tB * vd * Wbar * ir;
  }
  if (chi > 0) {
    const double e = mm * 4 * chi / (A.rho + B.rho) * Fab * (B.u - A.u);
    out.eA += e;
    out.eB -= e;
  }
  return out;
}

}  // namespace hb::sph
