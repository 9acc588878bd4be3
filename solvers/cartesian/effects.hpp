// The Cartesian solver's side of the effects (solvers/effects/effects.hpp): what needs the mesh.
//
//  - gravity.uniform: the source rho g, rho v.g is added in every stage of the integrator from that
//    stage's primitive state (unsplit, second order in time as Athena++ adds its source terms), and the
//    reflective walls along g get well-balanced ghost states: tangential velocity mirrored, normal
//    velocity negated, density and pressure continued by the local hydrostatic state of the wall
//    cells (hydrostatic_ghosts below: exact for isothermal and for uniform-density layers). With
//    mirrored pressure instead, the wall face sees no weight of the half cell next to it and a
//    stratified box at rest starts to move at once (Käppeli & Mishra 2016, A&A 587, A94, §4, discuss
//    boundaries of well-balanced schemes; Zingale et al. 2002, ApJS 143, 539, integrate hydrostatic
//    equilibrium into the ghost cells for FLASH).
//  - viscosity and conduction: explicit Navier-Stokes fluxes through every face, applied after the
//    hydro step (first-order operator splitting; the diffusion step limit of effects.hpp keeps the
//    explicit update stable). At a face normal to d the stress uses the compact difference across the
//    face for d-derivatives and the mean of the two cells' central differences for transverse ones:
//      tau_dj = rho nu (d_d v_j + d_j v_d - (2/3) delta_dj div v),  F_mom_j = -tau_dj,
//      F_E = -tau_dj v_j - rho chi d_d u  (viscous work and heat flux; Landau & Lifshitz §16, §49).
//    In flux form the update conserves momentum and energy to round-off.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

#include "problems/scene.hpp"
#include "solvers/common/boundaries.hpp"
#include "solvers/effects/effects.hpp"

namespace hb::cartesian {

// Well-balanced ghosts along the gravity axis `a` of the primitive arrays w (after fill_ghosts): on
// reflective sides the ghosts continue the local hydrostatic state of the wall cells, in the spirit of
// the local equilibrium reconstruction of Käppeli & Mishra (2014, JCP 259, 199, §3): the density
// keeps the local scale of the two cells next to the wall, rho_{k+1} = rho_k e^mu with
// mu = ln(rho_wall/rho_next) per cell outward, and the pressure follows from dP/dy = g rho integrated
// exactly over that exponential,
//   P_{k+1} - P_k = g dy rho_k (e^mu - 1)/mu        (-> g dy rho_k for mu -> 0).
// Both layer forms of the stratified scenes are reproduced exactly, cell averages included (the average
// of an exponential over a cell is the same multiple of its centre value in every cell): isothermal
// layers (hydrostatic_box, mu = g dy/T, P = T rho) and uniform-density ones (rayleigh_taylor, mu = 0, P
// linear). Mirrored density with the trapezoidal P of the uniform case would leave the wall cell of an
// isothermal layer a kink in rho and a pressure slope off by O(dy/H) of its weight.
// |mu| is capped at ln 2 (a factor 2 per cell) so that a wall cell in a strongly mixed flow (late
// Rayleigh-Taylor) cannot extrapolate extreme ghosts; hydrostatic states have |mu| = dy/H << 1.
template <int Dim>
void hydrostatic_ghosts(double* const* w, const GhostBlock<Dim>& b, int a, const AxisBoundary& bc, double g,
                        double dx) {
  constexpr int NV = Dim + 2;
  const int n = b.n[a], ng = b.ng;
  const std::ptrdiff_t s = b.stride[a];
  const int t1 = (a + 1) % 3, t2 = (a + 2) % 3;
  const double mu_cap = std::log(2.0);
  for (int side = 0; side < 2; ++side) {
    const BoundarySide& bs = side == 0 ? bc.lo : bc.hi;
    if (bs.kind != BoundaryKind::reflective) continue;
    for (int a2 = 0; a2 < b.n[t2]; ++a2)
      for (int a1 = 0; a1 < b.n[t1]; ++a1) {
        std::array<int, 3> ijk{0, 0, 0};
        ijk[t1] = a1;
        ijk[t2] = a2;
        const std::ptrdiff_t c0 = b.index(ijk[0], ijk[1], ijk[2]);
        // The wall cell and its interior neighbour.
        const std::ptrdiff_t wall = side == 0 ? c0 : c0 + (n - 1) * s;
        const std::ptrdiff_t next = side == 0 ? wall + s : wall - s;
        const double mu = n > 1 ? std::clamp(std::log(w[0][wall] / w[0][next]), -mu_cap, mu_cap) : 0.0;
        const double growth = std::exp(mu);
        const double phi = std::abs(mu) > 1e-8 ? std::expm1(mu) / mu : 1 + 0.5 * mu;  // (e^mu - 1)/mu
        for (int k = 0; k < ng; ++k) {
          // Ghost k counts outwards; `in` is its neighbour towards the interior.
          const std::ptrdiff_t gh = side == 0 ? c0 - (k + 1) * s : c0 + (n + k) * s;
          const std::ptrdiff_t in = side == 0 ? gh + s : gh - s;
          const double step = g * dx * w[0][in] * phi;  // g times the mass column between the two centres
          w[0][gh] = w[0][in] * growth;
          w[NV - 1][gh] = side == 0 ? w[NV - 1][in] - step : w[NV - 1][in] + step;
        }
      }
  }
}

// u += dt (rho g, rho v.g) on the interior, from the stage's primitives w.
template <int Dim>
void gravity_source(const double* const* w, double* const* u, const GhostBlock<Dim>& b, const Vec3& g, double dt) {
  constexpr int NV = Dim + 2;
  const int nx = b.n[0], ny = b.n[1], nz = b.n[2];
#pragma omp parallel for schedule(static) if (std::size_t(nx) * ny * nz > 8192)
  for (int row = 0; row < ny * nz; ++row) {
    const std::ptrdiff_t c0 = b.index(0, row % ny, row / ny);
    for (int i = 0; i < nx; ++i) {
      const std::ptrdiff_t c = c0 + i;
      Vec3 mom{0, 0, 0};
      for (int d = 0; d < Dim; ++d) mom[d] = w[0][c] * w[1 + d][c];
      double m[Dim];
      for (int d = 0; d < Dim; ++d) m[d] = u[1 + d][c];
      uniform_gravity_kick(w[0][c], mom, g, Dim, dt, m, u[NV - 1][c]);
      for (int d = 0; d < Dim; ++d) u[1 + d][c] = m[d];
    }
  }
}

// Ghosts of a cell-centred tensor component G_pq (derivative along p of v_q) along `axis`: periodic
// copies, outflow/inflow zero-gradient copies, reflective mirrors with one sign flip per index equal
// to the wall normal.
template <int Dim>
void fill_gradient_ghosts(double* a, const GhostBlock<Dim>& b, int axis, const AxisBoundary& bc, int p, int q) {
  const int n = b.n[axis], ng = b.ng;
  const std::ptrdiff_t s = b.stride[axis];
  const int t1 = (axis + 1) % 3, t2 = (axis + 2) % 3;
  const double flip = ((p == axis) != (q == axis)) ? -1.0 : 1.0;
  for (int side = 0; side < 2; ++side) {
    const BoundarySide& bs = side == 0 ? bc.lo : bc.hi;
    for (int a2 = 0; a2 < b.n[t2]; ++a2)
      for (int a1 = 0; a1 < b.n[t1]; ++a1) {
        std::array<int, 3> ijk{0, 0, 0};
        ijk[t1] = a1;
        ijk[t2] = a2;
        const std::ptrdiff_t c0 = b.index(ijk[0], ijk[1], ijk[2]);
        for (int g = 0; g < ng; ++g) {
          const std::ptrdiff_t gh = side == 0 ? c0 - (g + 1) * s : c0 + (n + g) * s;
          std::ptrdiff_t src = 0;
          double f = 1;
          switch (bs.kind) {
            case BoundaryKind::periodic: {
              const int pp = side == 0 ? -1 - g : n + g;
              src = c0 + (((pp % n) + n) % n) * s;
              break;
            }
            case BoundaryKind::reflective:
              src = side == 0 ? c0 + g * s : c0 + (n - 1 - g) * s;
              f = flip;
              break;
            default:
              src = side == 0 ? c0 : c0 + (n - 1) * s;
              break;
          }
          a[gh] = f * a[src];
        }
      }
  }
}

// Explicit viscous and conductive fluxes (see the header comment). `w` holds primitives with filled
// ghosts; `u` the conserved state updated in place; grad is scratch (Dim*Dim arrays of w's size).
template <int Dim>
void diffusion_update(const double* const* w, double* const* u, const GhostBlock<Dim>& b,
                      const std::array<AxisBoundary, 3>& bc, const std::array<double, 3>& dx, double gamma, double nu,
                      double chi, std::vector<std::vector<double>>& grad, double dt) {
  constexpr int NV = Dim + 2;
  const int nx = b.n[0], ny = b.n[1], nz = b.n[2];
  const int rows = ny * nz;
  // Cell-centred velocity gradients G[p*Dim+q] = d v_q / d x_p (central differences).
  for (int p = 0; p < Dim; ++p)
    for (int q = 0; q < Dim; ++q) {
      double* G = grad[p * Dim + q].data();
      const std::ptrdiff_t s = b.stride[p];
      const double inv = 0.5 / dx[p];
#pragma omp parallel for schedule(static) if (std::size_t(nx) * ny * nz > 8192)
      for (int row = 0; row < rows; ++row) {
        const std::ptrdiff_t c0 = b.index(0, row % ny, row / ny);
        for (int i = 0; i < nx; ++i) G[c0 + i] = inv * (w[1 + q][c0 + i + s] - w[1 + q][c0 + i - s]);
      }
      for (int d = 0; d < Dim; ++d) fill_gradient_ghosts<Dim>(G, b, d, bc[d], p, q);
    }
  const double gm1 = gamma - 1;
  auto spec_u = [&](std::ptrdiff_t c) { return w[NV - 1][c] / (gm1 * w[0][c]); };
  // Face fluxes, face normal d at the low side of cell c; sweep by sweep as the hydro update.
  for (int d = 0; d < Dim; ++d) {
    const std::ptrdiff_t s = b.stride[d];
    const double a = dt / dx[d];
#pragma omp parallel for schedule(static) if (std::size_t(nx) * ny * nz > 8192)
    for (int row = 0; row < rows; ++row) {
      const int j = row % ny, k = row / ny;
      const std::ptrdiff_t c0 = b.index(0, j, k);
      // Per cell of the row: the flux through its low face and through its high face.
      for (int i = 0; i < nx; ++i) {
        const std::ptrdiff_t c = c0 + i;
        double F[2][NV] = {};
        for (int side = 0; side < 2; ++side) {
          const std::ptrdiff_t hi = side == 0 ? c : c + s, lo = hi - s;
          const double rho = 0.5 * (w[0][lo] + w[0][hi]);
          double gv[Dim][Dim];  // gv[p][q] = d v_q / d x_p at the face
          for (int p = 0; p < Dim; ++p)
            for (int q = 0; q < Dim; ++q)
              gv[p][q] = p == d ? (w[1 + q][hi] - w[1 + q][lo]) / dx[d]
                                : 0.5 * (grad[p * Dim + q][lo] + grad[p * Dim + q][hi]);
          double div = 0;
          for (int p = 0; p < Dim; ++p) div += gv[p][p];
          double work = 0;
          for (int q = 0; q < Dim; ++q) {
            const double tau = rho * nu * (gv[d][q] + gv[q][d] - (q == d ? 2.0 / 3.0 * div : 0.0));
            F[side][1 + q] = -tau;
            work += tau * 0.5 * (w[1 + q][lo] + w[1 + q][hi]);
          }
          const double heat = chi > 0 ? -rho * chi * (spec_u(hi) - spec_u(lo)) / dx[d] : 0.0;
          F[side][NV - 1] = -work + heat;
        }
        for (int v = 1; v < NV; ++v) u[v][c] -= a * (F[1][v] - F[0][v]);
      }
    }
  }
}

}  // namespace hb::cartesian
