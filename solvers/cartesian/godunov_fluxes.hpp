// Fluxes: the face-flux kernels of the Cartesian solver (a row of faces: PLM reconstruction, limiter, Riemann solver),
// the phase clocks and the health count of updated cells. Part of the one translation unit godunov.cpp, which includes
// it once, in its order: the rooms of a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one
// unit.
#pragma once
#include <algorithm>
#include <iterator>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <optional>
#include <string>

#include "problems/ic_builders.hpp"
#include "solvers/cartesian/effects.hpp"
#include "solvers/cartesian/godunov.hpp"
#include "solvers/common/boundaries.hpp"
#include "problems/vocabulary/errors.hpp"
#include "solvers/cpu_clock.hpp"
#include "solvers/step_clock.hpp"

namespace hb::cartesian {
namespace {

// Phase timer: the monotonic clock (solvers/cpu_clock.hpp: the CPU clock would cost 15% of a 1D
// step of 1024 cells); on one thread the figures are CPU seconds, on several the phases' wall time.
double phase_seconds() { return monotonic_seconds(); }

// The effects' phases (scalar, gravity, viscosity: once or twice a step) are timed with the process
// CPU clock instead: the harness subtracts them from the run's CPU seconds to give hydro's share,
// and on a loaded machine a phase's wall time can exceed the whole run's CPU time.
double effect_cpu_seconds() { return process_cpu_seconds(); }

// Which flux a sweep uses: the Riemann kind plus the HLLE fallback switch, fixed at compile time.
enum class Flux { hllc, hllc_fallback, hlle, exact };

template <int NT, Flux F>
inline riemann::FluxT<NT> face_flux(const riemann::FaceStateT<NT>& L, const riemann::FaceStateT<NT>& R, double gamma,
                                    std::int64_t& fallbacks) {
  if constexpr (F == Flux::hllc)
    return riemann::hllc_flux(L, R, gamma);
  else if constexpr (F == Flux::hllc_fallback)
    return riemann::hllc_flux_with_fallback(L, R, gamma, fallbacks);
  else if constexpr (F == Flux::hlle)
    return riemann::hlle_flux(L, R, gamma);
  else
    return riemann::exact_flux(L, R, gamma);
}

// Cells among c0 .. c0 + m - 1 of the conserved arrays u (rho, momenta, E in any order of the
// momenta) whose rho or P is not positive and finite: the health of freshly updated cells, computed
// exactly as primitives() does, while they are in cache.
template <int Dim>
std::int64_t count_unhealthy(const double* const* u, std::ptrdiff_t c0, int m, double gm1) {
  constexpr int NV = Dim + 2;
  std::int64_t b = 0;
#pragma omp simd reduction(+ : b)
  for (int i = 0; i < m; ++i) {
    const std::ptrdiff_t c = c0 + i;
    const double rho = u[0][c], inv = 1.0 / rho;
    double mv = 0;
    for (int e = 0; e < Dim; ++e) mv += u[1 + e][c] * (u[1 + e][c] * inv);
    const double P = gm1 * (u[NV - 1][c] - 0.5 * mv);
    const bool ok = rho > 0 && P > 0 && rho < std::numeric_limits<double>::infinity() &&
                    P < std::numeric_limits<double>::infinity();
    b += ok ? 0 : 1;
  }
  return b;
}

// Fluxes through n faces; face i lies at the low side (along stride s) of cell c0 + i. Arrays are
// given in face-frame role order: rho, normal velocity, tangential velocities, P (primitives) and
// mass, normal momentum, tangential momenta, energy (fluxes). `wc` holds the states the faces are
// extrapolated from, `ws` the states the slopes are taken from (the same array except for
// MUSCL-Hancock, whose face values are predicted centre states plus half the slope of W^n).
template <int Dim, Limiter Lim, Flux F>
void face_row(const double* const* wc_in, const double* const* ws_in, std::ptrdiff_t c0, std::ptrdiff_t s, int n,
              double gamma, double* const* f_in, std::int64_t& fallbacks) {
  constexpr int NT = Dim - 1, NV = Dim + 2;
  // Local restrict copies of the pointers let the compiler keep them in registers and vectorise.
  const double* __restrict wc[NV];
  const double* __restrict ws[NV];
  double* __restrict f[NV];
  for (int v = 0; v < NV; ++v) {
    wc[v] = wc_in[v] + c0;
    ws[v] = ws_in[v] + c0;
    f[v] = f_in[v];
  }
  std::int64_t fb = 0;
#pragma omp simd reduction(+ : fb)
  for (int i = 0; i < n; ++i) {
    const std::ptrdiff_t c = i;
    double l[NV], r[NV];
    for (int v = 0; v < NV; ++v) {
      if constexpr (Lim == Limiter::none) {
        l[v] = wc[v][c - s];
        r[v] = wc[v][c];
      } else {
        const double qm2 = ws[v][c - 2 * s], qm1 = ws[v][c - s], q0 = ws[v][c], qp1 = ws[v][c + s];
        l[v] = wc[v][c - s] + 0.5 * limited_slope<Lim>(qm1 - qm2, q0 - qm1);
        r[v] = wc[v][c] - 0.5 * limited_slope<Lim>(q0 - qm1, qp1 - q0);
      }
    }
    riemann::FaceStateT<NT> L, R;
    L.rho = l[0];
    R.rho = r[0];
    L.vn = l[1];
    R.vn = r[1];
    for (int k = 0; k < NT; ++k) {
      L.vt[k] = l[2 + k];
      R.vt[k] = r[2 + k];
    }
    L.P = l[NV - 1];
    R.P = r[NV - 1];
    const riemann::FluxT<NT> fx = face_flux<NT, F>(L, R, gamma, fb);
    f[0][i] = fx.mass;
    f[1][i] = fx.mom_n;
    for (int k = 0; k < NT; ++k) f[2 + k][i] = fx.mom_t[k];
    f[NV - 1][i] = fx.energy;
  }
  fallbacks += fb;
}

}  // namespace
}  // namespace hb::cartesian
