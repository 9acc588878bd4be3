// Smoothing lengths from an effective neighbour number, shared by the particle methods.
//
// For a particle with kernel support H the kernel sum is n(H) = sum_j W(r_j, H) (itself included)
// and its effective neighbour number N(H) = V_d H^d n(H) (V_d the unit-ball volume; Springel &
// Hernquist 2002 eq. 6, as GADGET and GIZMO count neighbours; Hopkins 2015 §2.1 fixes h this way).
// N(H) = V_d sigma sum_j f(r_j / H) increases monotonically with H, so the root of N(H) = N_target
// is unique: Newton's method on it with the analytic derivative, falling back to bisection of the
// bracket whenever a Newton step would leave the bracket, stopped when the step is below `tol`
// relative to H (1e-4 by default, as the issue asks; SWIFT's default h tolerance is the same).
//
// The caller passes the distances r of every candidate within R_max (from a gather query of radius
// R_max; distances rather than their squares, so each square root is taken once and not at every
// iteration); if even H = R_max holds too few neighbours the result says so and the caller repeats
// with a larger radius.
#pragma once
#include <cstddef>

#include "solvers/common/kernels.hpp"

namespace hb {

struct SmoothingLengthResult {
  double H = 0;            // support radius
  double kernel_sum = 0;   // n(H) = sum_j W(r_j, H)
  double dkernel_sum = 0;  // dn/dH (SPH's grad-h terms)
  int iterations = 0;
  bool converged = false;
  bool beyond_radius = false;  // N(R_max) < N_target: query again with a larger radius
};

// With final_sum = false, kernel_sum and dkernel_sum are left at zero (the caller sums them itself,
// e.g. together with other moments of the same neighbours).
SmoothingLengthResult solve_smoothing_length(const Kernel& kernel, const double* r, std::size_t count, double n_target,
                                             double H_guess, double R_max, double tol = 1e-4, int max_iterations = 100,
                                             bool final_sum = true);

// n(H) and dn/dH of a candidate set at a fixed H.
void kernel_sum(const Kernel& kernel, const double* r, std::size_t count, double H, double& n, double& dn_dH);

}  // namespace hb
