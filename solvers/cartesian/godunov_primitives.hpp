// Geometry and primitives: ghost cells (periodic, reflective, outflow, inflow), W = W(U) with the health check and the
// CFL rate. Part of the one translation unit godunov.cpp, which includes it once, in its order: the rooms of a solver
// are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/cartesian/godunov_class.hpp"

namespace hb::cartesian {
namespace {

template <int Dim>
void Godunov<Dim>::fill_ghosts(Arrays& w) {
  const double t0 = phase_seconds();
  auto p = ptrs(w);
  for (int d = 0; d < Dim; ++d) hb::fill_ghosts<Dim>(p.data(), blk_, d, bc_[d]);
  if (gravity_axis_ >= 0)
    hydrostatic_ghosts<Dim>(p.data(), blk_, gravity_axis_, bc_[gravity_axis_], gravity_->g[gravity_axis_],
                            dx_[gravity_axis_]);
  sec_boundaries_ += phase_seconds() - t0;
}

// W = W(U) on the interior. With `check`: the health check of Solver::advance and the CFL rate
//   rate = max over cells of max( max_d (|v_d| + c)/dx_d , (1/2) sum_d (|v_d| + c)/dx_d ),  dt = cfl/rate.
// The first term is Athena++'s rule (cfl is the Courant number per axis); the second caps the summed
// Courant number at 2 cfl. It binds only in 3D (in 1D and 2D the sum is at most twice the maximum):
// the unsplit VL2 and MUSCL-Hancock updates are stable only for a summed Courant number up to about
// 1 (a sound wave along the 3D diagonal grows at 0.36 per axis with Athena++'s rule alone).
template <int Dim>
typename Godunov<Dim>::PrimitiveScan Godunov<Dim>::primitives(const Arrays& u, Arrays* w_out, bool check) {
  const double t0 = phase_seconds();
  const double gm1 = gamma_ - 1;
  const int nx = blk_.n[0], ny = blk_.n[1], nz = blk_.n[2];
  const int rows = ny * nz;
  std::array<double, 3> idx{};
  for (int d = 0; d < Dim; ++d) idx[d] = 1.0 / dx_[d];
  double rate = 0;
  std::int64_t bad = 0;
  const auto U = cptrs(u);
  std::array<double*, NV> W{};
  if (w_out) W = ptrs(*w_out);
  const bool store = w_out != nullptr;
#pragma omp parallel for schedule(dynamic, 8) reduction(max : rate) reduction(+ : bad) if (ntot_ > 8192)
  for (int row = 0; row < rows; ++row) {
    const std::ptrdiff_t c0 = cell_index(0, row % ny, row / ny);
    double rrow = 0;
    std::int64_t brow = 0;
#pragma omp simd reduction(max : rrow) reduction(+ : brow)
    for (int i = 0; i < nx; ++i) {
      const std::ptrdiff_t c = c0 + i;
      const double rho = U[0][c];
      const double inv = 1.0 / rho;
      double mv = 0;
      double vel[Dim];
      for (int d = 0; d < Dim; ++d) {
        vel[d] = U[1 + d][c] * inv;
        mv += U[1 + d][c] * vel[d];
      }
      const double P = gm1 * (U[NV - 1][c] - 0.5 * mv);
      if (store) {
        W[0][c] = rho;
        for (int d = 0; d < Dim; ++d) W[1 + d][c] = vel[d];
        W[NV - 1][c] = P;
      }
      // NaN fails both comparisons; an infinite density or pressure fails the upper bound.
      const bool ok = rho > 0 && P > 0 && rho < std::numeric_limits<double>::infinity() &&
                      P < std::numeric_limits<double>::infinity();
      brow += ok ? 0 : 1;
      if (check) {
        const double cs = std::sqrt(gamma_ * P * inv);
        double rd[Dim];
        double rmax = 0;
        for (int d = 0; d < Dim; ++d) {
          rd[d] = (std::fabs(vel[d]) + cs) * idx[d];
          rmax = rmax < rd[d] ? rd[d] : rmax;
        }
        double r = rmax;
        if constexpr (Dim == 3) {
          // Summed in sorted order, so that the step does not depend on which axis is which.
          const double lo01 = rd[0] < rd[1] ? rd[0] : rd[1], hi01 = rd[0] < rd[1] ? rd[1] : rd[0];
          const double rmin = lo01 < rd[2] ? lo01 : rd[2];
          const double rmid = lo01 < rd[2] ? (hi01 < rd[2] ? hi01 : rd[2]) : lo01;
          const double half_sum = 0.5 * ((rmin + rmid) + rmax);
          r = rmax < half_sum ? half_sum : rmax;
        }
        rrow = rrow < r ? r : rrow;
      }
    }
    rate = rate < rrow ? rrow : rate;
    bad += brow;
  }
  sec_primitives_ += phase_seconds() - t0;
  return {rate, bad};
}

}  // namespace
}  // namespace hb::cartesian
