// The SPH solver in 1D/2D/3D for both formulations (settings.hpp). One step (sph_solver.cpp):
//
//  1. Kick-drift-kick leapfrog (Springel 2005 §3, eqs. 24-25, global steps): half kick of v and of the
//     thermal variable s (u for psph, the entropy A for tsph) with the rates of the last force
//     evaluation, drift x += dt v, prediction of v and s to the end of the step (GADGET-2's
//     "predicted" quantities), forces there, second half kick.
//  2. Density pass (gather, r < H_i): H_i from the effective neighbour number V_d H^d n_i = N by
//     Newton/bisection (solvers/common/smoothing_length), the sums n_i, rho_i, y_i and their
//     H-derivatives (grad-h terms, interactions.hpp), div v and curl v (Monaghan 1992 estimates),
//     the Dehnen & Aly (2012) eq. 18 self-contribution correction for Wendland kernels in 3D.
//  3. Viscosity switch per particle: Cullen & Dehnen (2010, MNRAS 408, 669) §3, the shock indicator
//     from the time derivative of div v, alpha_loc = alpha_max H^2 S / (H^2 S + v_sig^2), S =
//     max(0, -d(div v)/dt) where div v < 0; alpha jumps up to alpha_loc and otherwise decays to it on
//     tau = H / (2 l v_sig) (their eq. 13 with l = av_length); or Morris & Monaghan (1997, JCP 136,
//     41) eq. 12, d alpha/dt = -(alpha - alpha_min)/tau + max(0, -div v)(alpha_max - alpha), tau =
//     H/(2 l c), integrated implicitly; the Balsara (1995) factor |div v| / (|div v| + |curl v| +
//     1e-4 c/H) multiplies it.
//  4. Force pass over the symmetric lists (r < max(H_i, H_j)): interactions.hpp, each pair evaluated
//     with the lower index first from both sides (identical numbers, opposite signs).
//  5. Health check (NaN/Inf, u or A <= 0, rho <= 0) and the next step dt = C min_i H_i / v_sig,i with
//     v_sig,i = max_j (c_i + c_j - 3 min(0, w_ij)) (Springel 2005 eq. 16; thesis eqs. 3.17-3.18).
//
// Steps are global: every particle has the same dt, so the Saitoh & Makino (2009) limiter (neighbour
// steps within a factor 4) holds trivially and is not a separate stage.
#pragma once
#include <memory>

#include "solvers/solver.hpp"
#include "solvers/sph/settings.hpp"

namespace hb::sph {

std::unique_ptr<Solver> make_sph(int dim, const Settings& settings);

}  // namespace hb::sph
