// The meshless Godunov solver of Hopkins (2015, MNRAS 450, 53; "H15") in 1D/2D/3D, for both face
// motions (MFM and MFV). The method, in the order of one step (meshless.cpp):
//
//  1. Predictor drift to the half step, x* = x^n + (dt/2) v^n, where the geometry is evaluated, so the
//     face areas and the volume partition are time-centred (a midpoint rule for the moving particles;
//     GIZMO reaches second order in time with a kick-drift-kick leapfrog instead).
//  2. Geometry at x* (solvers/common/neighbours, smoothing_length): candidates from a cell grid,
//     support radii H_i from the effective neighbour number V_d H^d omega_i = N (Newton/bisection);
//     the kernel number density omega_i = sum_j W(x_ij, H_i) (H15 eq. 7), volume V_i = 1/omega_i
//     (H15 eq. 8; with the Dehnen & Aly self-correction for Wendland kernels); the second-order
//     least-squares matrix E_i = sum_j (x_j - x_i)(x_j - x_i)^T psi_j(x_i), psi_j(x_i) =
//     W(x_ij, H_i)/omega_i, and B_i = E_i^-1 (H15 eqs. 11-12). Condition-number safeguard (H15 §2.3,
//     GIZMO): where cond(E) = |E|_F |E^-1|_F / d exceeds 1000 the neighbour number is raised (x1.5,
//     then x2); if still ill-conditioned E is regularised with a multiple of the identity and that
//     particle's faces use the SPH-like area (below). Symmetric pair lists (r < max(H_i, H_j)) from
//     the gather lists and their transpose.
//  3. Primitives at the half step: rho_i = m_i / V_i (geometric, hence already time-centred),
//     v_i = p_i / m_i, u_i = E_i/m_i - v_i^2/2, P_i = (gamma-1) rho_i u_i.
//  4. Least-squares gradients (grad q)_i = sum_j (q_j - q_i) B_i (x_j - x_i) psi_j(x_i) (H15 eq. 12)
//     of rho, v, P, limited per particle (interactions.hpp; strict at shocks and contacts, relaxed
//     where rho and P vary by less than 50% over the kernel), and the MUSCL-Hancock half-step
//     prediction in the particle frame: v <- v - (dt/2) grad P / rho, u <- u exp(-(gamma-1)(dt/2) div v).
//  5. Fluxes for every pair with r_ij < max(H_i, H_j) through the effective face
//        A_ij = V_i psi~_j(x_i) - V_j psi~_i(x_j),  psi~_j(x_i) = B_i (x_j - x_i) psi_j(x_i)  (H15 eq. 18)
//     (SPH-like A_ij = -(V_i^2 dW_i/dr + V_j^2 dW_j/dr) x_ij/r for ill-conditioned particles or faces
//     pointing backwards, as GIZMO does), at the face point (midpoint, or H15's h-weighted point),
//     from linearly reconstructed, pairwise-limited states (H15 appendix B), boosted to the frame of
//     the face (velocity interpolated between the particles) and rotated to the face normal; HLLC
//     (exact solver as fallback; first-order states where the reconstruction implies a star pressure
//     above 1.1 max(P + rho v_approach^2), GIZMO's safeguard). MFM takes the solution in the frame of the contact wave
//     (H15 §2.4: zero mass flux, momentum p* A, energy p* (S* + v_face . n) |A|); MFV the full HLLC flux, de-boosted to
//     the lab frame (Pakmor et al. 2011).
//  6. Update Q^{n+1} = Q^n - dt sum_j F_ij . A_ij (mass, momentum, energy: each pair's flux enters both
//     particles with opposite signs, computed once from the pair taken in a fixed order, so the sums
//     are conserved to round-off and do not depend on the thread count); the energy-entropy switch
//     (where the thermal energy from E - KE is below 0.5% of the kinetic energy relative to the
//     neighbours and the kernel is not compressed supersonically, the adiabatic u^n exp(-(gamma-1) dt
//     div v) replaces it; counted); drift x^{n+1} = x^n + dt (v^n + v^{n+1})/2.
//  7. Health check (NaN/Inf, u <= 0, m <= 0) and the next step from the signal velocity
//     dt = C min_i H_i / v_sig,i (thesis eqs. 3.17-3.18). Global steps.
#pragma once
#include <memory>

#include "solvers/mfm/settings.hpp"
#include "solvers/solver.hpp"

namespace hb::mfm {

std::unique_ptr<Solver> make_meshless(int dim, const Settings& settings);

}  // namespace hb::mfm
