// Effects on the mesh: the passive scalar (advected with the hydro mass fluxes), gravity sources, viscous and
// conductive fluxes. Part of the one translation unit godunov.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/cartesian/godunov_class.hpp"

namespace hb::cartesian {
namespace {

// c = (rho c) / rho on the interior, then its ghosts (periodic copies, mirrors, zero gradient).
template <int Dim>
void Godunov<Dim>::scalar_concentration(const std::vector<double>& sc, const Arrays& w, std::vector<double>& c) {
  for (int k = 0; k < blk_.n[2]; ++k)
    for (int j = 0; j < blk_.n[1]; ++j) {
      const std::ptrdiff_t c0 = cell_index(0, j, k);
      for (int i = 0; i < blk_.n[0]; ++i) c[c0 + i] = sc[c0 + i] / w[0][c0 + i];
    }
  for (int d = 0; d < Dim; ++d) fill_gradient_ghosts<Dim>(c.data(), blk_, d, bc_[d], -1, -1);
}

// MUSCL-Hancock predictor of the concentration: c^{n+1/2} = c - dt/2 sum_d v_d dc_d/dx_d (the
// advection equation's primitive form, as the hydro predictor; Toro 2009 §14.4).
template <int Dim>
void Godunov<Dim>::scalar_predict(double dt) {
  for (int k = 0; k < blk_.n[2]; ++k)
    for (int j = 0; j < blk_.n[1]; ++j)
      for (int i = 0; i < blk_.n[0]; ++i) {
        const std::ptrdiff_t c = cell_index(i, j, k);
        double p = c_[c];
        for (int d = 0; d < Dim; ++d) {
          const std::ptrdiff_t st = blk_.stride[d];
          p -= 0.5 * dt / dx_[d] * w_[1 + d][c] * limited_slope(set_.limiter, c_[c] - c_[c - st], c_[c + st] - c_[c]);
        }
        cp_[c] = p;
      }
  for (int d = 0; d < Dim; ++d) fill_gradient_ghosts<Dim>(cp_.data(), blk_, d, bc_[d], -1, -1);
}

// The scalar flux of a face is the hydro mass flux of that face (the same reconstruction and Riemann
// solver, recomputed here so the hydro loops stay untouched) times the upwind reconstructed
// concentration: F_c = F_m c_L if F_m >= 0, else F_m c_R. A uniform c therefore stays uniform to
// round-off in any flow (consistency with the mass flux; Larrouturou 1991, J. Comput. Phys. 95, 59,
// for why it must be the same flux).
template <int Dim>
template <Limiter Lim, Flux F>
void Godunov<Dim>::scalar_sweep(int d, const Arrays& wc_a, const Arrays& ws_a, const std::vector<double>& cc,
                                const std::vector<double>& cs, const std::vector<double>& sin,
                                std::vector<double>& sout, double a) {
  const auto role = roles(d);
  std::array<const double*, NV> wc, ws;
  for (int v = 0; v < NV; ++v) {
    wc[v] = wc_a[role[v]].data();
    ws[v] = ws_a[role[v]].data();
  }
  const std::ptrdiff_t s = blk_.stride[d];
  const int nx = blk_.n[0], rows = blk_.n[1] * blk_.n[2];
  const int nf = d == 0 ? nx + 1 : nx;
#pragma omp parallel if (ntot_ > 8192) num_threads(threads_)
  {
    std::vector<double> buf(2 * NV * std::size_t(nx + 1));
    std::vector<double> fc(2 * std::size_t(nx + 1));
    double* f[2][NV];
    for (int h = 0; h < 2; ++h)
      for (int v = 0; v < NV; ++v) f[h][v] = buf.data() + (h * NV + v) * std::size_t(nx + 1);
    std::int64_t unused = 0;
    // Wall faces carry no mass flux (as the hydro sweep's wall_flux): the whole row (d > 0) or its ends.
    auto face_fluxes = [&](std::ptrdiff_t c0, int h, bool wall_row, bool wall_first, bool wall_last) {
      face_row<Dim, Lim, F>(wc.data(), ws.data(), c0, s, nf, gamma_, f[h], unused);
      if (wall_row)
        for (int i = 0; i < nf; ++i) f[h][0][i] = 0;
      if (wall_first) f[h][0][0] = 0;
      if (wall_last) f[h][0][nf - 1] = 0;
      double* out = fc.data() + h * std::size_t(nx + 1);
      for (int i = 0; i < nf; ++i) {
        const std::ptrdiff_t c = c0 + i;
        double cl, cr;
        if constexpr (Lim == Limiter::none) {
          cl = cc[c - s];
          cr = cc[c];
        } else {
          cl = cc[c - s] + 0.5 * limited_slope<Lim>(cs[c - s] - cs[c - 2 * s], cs[c] - cs[c - s]);
          cr = cc[c] - 0.5 * limited_slope<Lim>(cs[c] - cs[c - s], cs[c + s] - cs[c]);
        }
        const double m = f[h][0][i];
        out[i] = m >= 0 ? m * cl : m * cr;
      }
      return out;
    };
    if (d == 0) {
#pragma omp for schedule(dynamic, 4)
      for (int row = 0; row < rows; ++row) {
        const std::ptrdiff_t c0 = cell_index(0, row % blk_.n[1], row / blk_.n[1]);
        const double* fl = face_fluxes(c0, 0, false, wall_[0][0], wall_[0][1]);
        for (int i = 0; i < nx; ++i) sout[c0 + i] = sin[c0 + i] - a * (fl[i + 1] - fl[i]);
      }
    } else {
      // Marching along d as the hydro sweep does: each face row computed once, its flux the high
      // face of one cell row and the low face of the next (chunks along d when the outer rows are few).
      const int other = Dim == 3 ? 3 - d : -1;
      const int nouter = other >= 0 ? blk_.n[other] : 1;
      const int chunks = (nouter >= 2 * threads_) ? 1 : std::max(1, std::min(threads_, blk_.n[d] / 4));
      const int items = nouter * chunks;
#pragma omp for schedule(dynamic, 1)
      for (int it = 0; it < items; ++it) {
        const int o = it / chunks, ch = it % chunks;
        const int q0 = int(std::int64_t(blk_.n[d]) * ch / chunks),
                  q1 = int(std::int64_t(blk_.n[d]) * (ch + 1) / chunks);
        auto base = [&](int q) {
          int ijk[3] = {0, 0, 0};
          ijk[d] = q;
          if (other >= 0) ijk[other] = o;
          return cell_index(0, ijk[1], ijk[2]);
        };
        int h = 0;
        const double* lo = face_fluxes(base(q0), h, wall_[d][0] && q0 == 0, false, false);
        for (int q = q0; q < q1; ++q) {
          const std::ptrdiff_t c0 = base(q);
          h = 1 - h;
          const double* hi = face_fluxes(c0 + s, h, wall_[d][1] && q == blk_.n[d] - 1, false, false);
          for (int i = 0; i < nx; ++i) sout[c0 + i] = sin[c0 + i] - a * (hi[i] - lo[i]);
          lo = hi;
        }
      }
    }
  }
}

template <int Dim>
template <Limiter Lim>
void Godunov<Dim>::scalar_sweep_flux(int d, const Arrays& wc, const Arrays& ws, const std::vector<double>& cc,
                                     const std::vector<double>& cs, const std::vector<double>& sin,
                                     std::vector<double>& sout, double a) {
  switch (set_.riemann) {
    case riemann::Kind::hllc:
      if (set_.hlle_fallback)
        scalar_sweep<Lim, Flux::hllc_fallback>(d, wc, ws, cc, cs, sin, sout, a);
      else
        scalar_sweep<Lim, Flux::hllc>(d, wc, ws, cc, cs, sin, sout, a);
      break;
    case riemann::Kind::hlle:
      scalar_sweep<Lim, Flux::hlle>(d, wc, ws, cc, cs, sin, sout, a);
      break;
    case riemann::Kind::exact:
      scalar_sweep<Lim, Flux::exact>(d, wc, ws, cc, cs, sin, sout, a);
      break;
  }
}

// sout = sin - dt sum_d (F_c,hi - F_c,lo)/dx_d, axis by axis as the hydro sweeps (sout may be sin).
template <int Dim>
void Godunov<Dim>::scalar_sweeps(const Arrays& wc, const Arrays& ws, const std::vector<double>& cc,
                                 const std::vector<double>& cs, Limiter lim, const std::vector<double>& sin,
                                 std::vector<double>& sout, double dt) {
  const double t0 = effect_cpu_seconds();
  for (int d = 0; d < Dim; ++d) {
    const std::vector<double>& in = d == 0 ? sin : sout;
    const double a = dt / dx_[d];
    switch (lim) {
      case Limiter::none:
        scalar_sweep_flux<Limiter::none>(d, wc, ws, cc, cs, in, sout, a);
        break;
      case Limiter::minmod:
        scalar_sweep_flux<Limiter::minmod>(d, wc, ws, cc, cs, in, sout, a);
        break;
      case Limiter::van_leer:
        scalar_sweep_flux<Limiter::van_leer>(d, wc, ws, cc, cs, in, sout, a);
        break;
      case Limiter::mc:
        scalar_sweep_flux<Limiter::mc>(d, wc, ws, cc, cs, in, sout, a);
        break;
    }
  }
  sec_scalar_ += effect_cpu_seconds() - t0;
}

template <int Dim>
void Godunov<Dim>::add_gravity(const Arrays& w, Arrays& u, double dt) {
  const double t0 = effect_cpu_seconds();
  gravity_source<Dim>(cptrs(w).data(), ptrs(u).data(), blk_, gravity_->g, dt);
  sec_gravity_ += effect_cpu_seconds() - t0;
}

// Viscous and conductive fluxes of the state after the hydro step (operator split, effects.hpp).
template <int Dim>
void Godunov<Dim>::diffuse(double dt) {
  const double t0 = effect_cpu_seconds();
  primitives(u_, &w_, false);
  fill_ghosts(w_);
  diffusion_update<Dim>(cptrs(w_).data(), ptrs(u_).data(), blk_, bc_, dx_, gamma_, nu_, chi_, grad_, dt);
  sec_viscosity_ += effect_cpu_seconds() - t0;
}

}  // namespace
}  // namespace hb::cartesian
