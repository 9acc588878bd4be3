// The flux-divergence update: sweeps along each axis (and the fused 3D pass), U <- U - dt/dx (F_hi - F_lo).
// Part of the one translation unit godunov.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/cartesian/godunov_class.hpp"

namespace hb::cartesian {
namespace {

template <int Dim>
template <Limiter Lim, Flux F>
void Godunov<Dim>::sweep(int d, const Arrays& wc_a, const Arrays& ws_a, const Arrays& uin_a, Arrays& uout_a, double a,
                         bool count, std::int64_t& bad_total) {
  const auto role = roles(d);
  std::array<const double*, NV> wc, ws, uin;
  std::array<double*, NV> uout;
  for (int v = 0; v < NV; ++v) {
    wc[v] = wc_a[role[v]].data();
    ws[v] = ws_a[role[v]].data();
    uin[v] = uin_a[role[v]].data();
    uout[v] = uout_a[role[v]].data();
  }
  const std::array<int, 3> n = blk_.n;
  const std::ptrdiff_t s = blk_.stride[d];
  const double gamma = gamma_;
  std::int64_t fallbacks = 0, bad = 0;
  const std::size_t L = row_len_;
  const double gm1 = gamma_ - 1;
  auto count_bad = [&](std::ptrdiff_t c0, int m) { return count_unhealthy<Dim>(uout.data(), c0, m, gm1); };

  if (d == 0) {
    const int rows = n[1] * n[2];
    // Split long rows when there are too few rows to share (1D).
    const int chunks = (rows >= 2 * threads_ || n[0] < 512) ? 1 : threads_;
    const int items = rows * chunks;
#pragma omp parallel reduction(+ : fallbacks, bad) if (ntot_ > 8192) num_threads(threads_)
    {
      double* buf = scratch_[omp_get_thread_num()].data();
      double* f[NV];
      for (int v = 0; v < NV; ++v) f[v] = buf + v * L;
#pragma omp for schedule(dynamic, 4)
      for (int it = 0; it < items; ++it) {
        const int row = it / chunks, ch = it % chunks;
        const int i0 = int(std::int64_t(n[0]) * ch / chunks), i1 = int(std::int64_t(n[0]) * (ch + 1) / chunks);
        const std::ptrdiff_t c0 = cell_index(i0, row % n[1], row / n[1]);
        const int m = i1 - i0;
        face_row<Dim, Lim, F>(wc.data(), ws.data(), c0, 1, m + 1, gamma, f, fallbacks);
        if (wall_[0][0] && i0 == 0) wall_flux(f, 0);
        if (wall_[0][1] && i1 == n[0]) wall_flux(f, m);
        for (int v = 0; v < NV; ++v) {
          const double* in = uin[v] + c0;
          double* out = uout[v] + c0;
          const double* fv = f[v];
#pragma omp simd
          for (int i = 0; i < m; ++i) out[i] = in[i] - a * (fv[i + 1] - fv[i]);
        }
        if (count) bad += count_bad(c0, m);
      }
    }
  } else {
    // Faces normal to d, row by row along x; `other` is the remaining transverse axis (3D only).
    const int other = Dim == 3 ? 3 - d : -1;
    const int nouter = other >= 0 ? n[other] : 1;
    const int chunks = (nouter >= 2 * threads_) ? 1 : std::max(1, std::min(threads_, n[d] / 4));
    const int items = nouter * chunks;
    const int nx = n[0];
#pragma omp parallel reduction(+ : fallbacks, bad) if (ntot_ > 8192) num_threads(threads_)
    {
      double* buf = scratch_[omp_get_thread_num()].data();
      double* fa[NV];
      double* fb[NV];
      for (int v = 0; v < NV; ++v) {
        fa[v] = buf + v * L;
        fb[v] = buf + (NV + v) * L;
      }
#pragma omp for schedule(dynamic, 1)
      for (int it = 0; it < items; ++it) {
        const int o = it / chunks, ch = it % chunks;
        const int q0 = int(std::int64_t(n[d]) * ch / chunks), q1 = int(std::int64_t(n[d]) * (ch + 1) / chunks);
        auto base = [&](int q) {
          int ijk[3] = {0, 0, 0};
          ijk[d] = q;
          if (other >= 0) ijk[other] = o;
          return cell_index(0, ijk[1], ijk[2]);
        };
        double** lo = fa;
        double** hi = fb;
        face_row<Dim, Lim, F>(wc.data(), ws.data(), base(q0), s, nx, gamma, lo, fallbacks);
        if (wall_[d][0] && q0 == 0)
          for (int i = 0; i < nx; ++i) wall_flux(lo, i);
        for (int q = q0; q < q1; ++q) {
          const std::ptrdiff_t c0 = base(q);
          face_row<Dim, Lim, F>(wc.data(), ws.data(), c0 + s, s, nx, gamma, hi, fallbacks);
          if (wall_[d][1] && q + 1 == n[d])
            for (int i = 0; i < nx; ++i) wall_flux(hi, i);
          for (int v = 0; v < NV; ++v) {
            const double* in = uin[v] + c0;
            double* out = uout[v] + c0;
            const double* fl = lo[v];
            const double* fh = hi[v];
#pragma omp simd
            for (int i = 0; i < nx; ++i) out[i] = in[i] - a * (fh[i] - fl[i]);
          }
          if (count) bad += count_bad(c0, nx);
          std::swap(lo, hi);
        }
      }
    }
  }
  fallbacks_ += fallbacks;
  bad_total += bad;
}

// The 3D update in one pass. Three separate sweeps each stream every array through memory (a 64^3
// mesh's state is ~60 MB, far beyond the caches), which bounds the 3D speed and its thread scaling by
// memory bandwidth. Here a work item is a block of kFusedRows rows along y, marched along z: each row
// of cells gets its x faces, the y faces above it and the z faces above it while its neighbourhood
// is in cache; the lower y face row is carried from the row below, the lower z face rows from the
// plane below. The arithmetic per cell is that of the three sweeps in order x, y, z,
//   U <- ((U - a_x dF_x) - a_y dF_y) - a_z dF_z,
// so the result is bit-identical to them and independent of the blocking. Face rows a block
// recomputes at its lower edges (computed by the neighbouring block too) do not count fallbacks, so
// the counters do not depend on the blocking either.
template <int Dim>
template <Limiter Lim, Flux F>
void Godunov<Dim>::sweep_fused3(const Arrays& wc_a, const Arrays& ws_a, const Arrays& uin_a, Arrays& uout_a, double dt,
                                bool count, std::int64_t& bad_total) {
  static_assert(Dim == 3);
  std::array<std::array<const double*, NV>, 3> wc, ws;
  std::array<std::array<int, NV>, 3> slot;  // slot[d][q]: role index of variable q in axis d's fluxes
  for (int d = 0; d < 3; ++d) {
    const auto role = roles(d);
    for (int v = 0; v < NV; ++v) {
      wc[d][v] = wc_a[role[v]].data();
      ws[d][v] = ws_a[role[v]].data();
      slot[d][role[v]] = v;
    }
  }
  const auto uin = cptrs(uin_a);
  const auto uout = ptrs(uout_a);
  const std::array<int, 3> n = blk_.n;
  const int nx = n[0], ny = n[1], nz = n[2];
  const std::ptrdiff_t sy = blk_.stride[1], sz = blk_.stride[2];
  const double ax = dt / dx_[0], ay = dt / dx_[1], az = dt / dx_[2];
  const double gamma = gamma_, gm1 = gamma_ - 1;
  const std::size_t L = row_len_;
  const int J = std::min(kFusedRows, ny);
  const int jblocks = (ny + J - 1) / J;
  // Enough items for dynamic sharing; each extra z chunk recomputes one plane of z faces per block.
  const int kchunks = std::max(1, std::min((4 * threads_ + jblocks - 1) / jblocks, nz / 4));
  const int items = jblocks * kchunks;
  std::int64_t fallbacks = 0, bad = 0;
#pragma omp parallel reduction(+ : fallbacks, bad) if (ntot_ > 8192) num_threads(threads_)
  {
    double* buf = scratch_[omp_get_thread_num()].data();
    double* fx[NV];
    double* fy[2][NV];
    for (int v = 0; v < NV; ++v) {
      fx[v] = buf + v * L;
      fy[0][v] = buf + (NV + v) * L;
      fy[1][v] = buf + (2 * NV + v) * L;
    }
    double* zbuf = buf + 3 * NV * L;  // [plane 0|1][row r][v]: the z face rows of the block
    auto zrow = [&](int plane, int r, int v) { return zbuf + ((std::size_t(plane) * J + r) * NV + v) * L; };
#pragma omp for schedule(dynamic, 1)
    for (int it = 0; it < items; ++it) {
      const int jb = it / kchunks, kc = it % kchunks;
      const int j0 = jb * J, j1 = std::min(ny, j0 + J);
      const int k0 = int(std::int64_t(nz) * kc / kchunks), k1 = int(std::int64_t(nz) * (kc + 1) / kchunks);
      std::int64_t dup = 0;  // fallbacks of face rows that another item computes too
      int zl = 0;
      double* f[NV];
      for (int j = j0; j < j1; ++j) {
        for (int v = 0; v < NV; ++v) f[v] = zrow(zl, j - j0, v);
        face_row<3, Lim, F>(wc[2].data(), ws[2].data(), cell_index(0, j, k0), sz, nx, gamma, f,
                            k0 == 0 ? fallbacks : dup);
        if (wall_[2][0] && k0 == 0)
          for (int i = 0; i < nx; ++i) wall_flux(f, i);
      }
      for (int k = k0; k < k1; ++k) {
        int yl = 0;
        face_row<3, Lim, F>(wc[1].data(), ws[1].data(), cell_index(0, j0, k), sy, nx, gamma, fy[yl],
                            j0 == 0 ? fallbacks : dup);
        if (wall_[1][0] && j0 == 0)
          for (int i = 0; i < nx; ++i) wall_flux(fy[yl], i);
        for (int j = j0; j < j1; ++j) {
          const std::ptrdiff_t c0 = cell_index(0, j, k);
          face_row<3, Lim, F>(wc[0].data(), ws[0].data(), c0, 1, nx + 1, gamma, fx, fallbacks);
          if (wall_[0][0]) wall_flux(fx, 0);
          if (wall_[0][1]) wall_flux(fx, nx);
          face_row<3, Lim, F>(wc[1].data(), ws[1].data(), c0 + sy, sy, nx, gamma, fy[1 - yl], fallbacks);
          if (wall_[1][1] && j + 1 == ny)
            for (int i = 0; i < nx; ++i) wall_flux(fy[1 - yl], i);
          double* zhi[NV];
          for (int v = 0; v < NV; ++v) zhi[v] = zrow(1 - zl, j - j0, v);
          face_row<3, Lim, F>(wc[2].data(), ws[2].data(), c0 + sz, sz, nx, gamma, zhi, fallbacks);
          if (wall_[2][1] && k + 1 == nz)
            for (int i = 0; i < nx; ++i) wall_flux(zhi, i);
          for (int q = 0; q < NV; ++q) {
            const double* in = uin[q] + c0;
            double* out = uout[q] + c0;
            const double* xf = fx[slot[0][q]];
            const double* ylo = fy[yl][slot[1][q]];
            const double* yhi = fy[1 - yl][slot[1][q]];
            const double* zlo = zrow(zl, j - j0, slot[2][q]);
            const double* zh = zhi[slot[2][q]];
#pragma omp simd
            for (int i = 0; i < nx; ++i)
              out[i] = ((in[i] - ax * (xf[i + 1] - xf[i])) - ay * (yhi[i] - ylo[i])) - az * (zh[i] - zlo[i]);
          }
          if (count) bad += count_unhealthy<3>(uout.data(), c0, nx, gm1);
          yl = 1 - yl;
        }
        zl = 1 - zl;
      }
    }
  }
  fallbacks_ += fallbacks;
  bad_total += bad;
}

template <int Dim>
template <Limiter Lim>
void Godunov<Dim>::sweep_fused3_flux(const Arrays& wc, const Arrays& ws, const Arrays& uin, Arrays& uout, double dt,
                                     bool count, std::int64_t& bad) {
  if constexpr (Dim == 3) {
    switch (set_.riemann) {
      case riemann::Kind::hllc:
        if (set_.hlle_fallback)
          sweep_fused3<Lim, Flux::hllc_fallback>(wc, ws, uin, uout, dt, count, bad);
        else
          sweep_fused3<Lim, Flux::hllc>(wc, ws, uin, uout, dt, count, bad);
        break;
      case riemann::Kind::hlle:
        sweep_fused3<Lim, Flux::hlle>(wc, ws, uin, uout, dt, count, bad);
        break;
      case riemann::Kind::exact:
        sweep_fused3<Lim, Flux::exact>(wc, ws, uin, uout, dt, count, bad);
        break;
    }
  }
}

template <int Dim>
template <Limiter Lim>
void Godunov<Dim>::sweep_flux(int d, const Arrays& wc, const Arrays& ws, const Arrays& uin, Arrays& uout, double a,
                              bool count, std::int64_t& bad) {
  switch (set_.riemann) {
    case riemann::Kind::hllc:
      if (set_.hlle_fallback)
        sweep<Lim, Flux::hllc_fallback>(d, wc, ws, uin, uout, a, count, bad);
      else
        sweep<Lim, Flux::hllc>(d, wc, ws, uin, uout, a, count, bad);
      break;
    case riemann::Kind::hlle:
      sweep<Lim, Flux::hlle>(d, wc, ws, uin, uout, a, count, bad);
      break;
    case riemann::Kind::exact:
      sweep<Lim, Flux::exact>(d, wc, ws, uin, uout, a, count, bad);
      break;
  }
}

// uout = uin - dt sum_d (F_d,hi - F_d,lo)/dx_d, sweeps in the fixed order x, y, z (uout may be uin).
template <int Dim>
std::int64_t Godunov<Dim>::sweeps(const Arrays& wc, const Arrays& ws, Limiter lim, const Arrays& uin, Arrays& uout,
                                  double dt) {
  std::int64_t bad = 0;
  const double t0 = phase_seconds();
  if constexpr (Dim == 3) {
    switch (lim) {
      case Limiter::none:
        sweep_fused3_flux<Limiter::none>(wc, ws, uin, uout, dt, true, bad);
        break;
      case Limiter::minmod:
        sweep_fused3_flux<Limiter::minmod>(wc, ws, uin, uout, dt, true, bad);
        break;
      case Limiter::van_leer:
        sweep_fused3_flux<Limiter::van_leer>(wc, ws, uin, uout, dt, true, bad);
        break;
      case Limiter::mc:
        sweep_fused3_flux<Limiter::mc>(wc, ws, uin, uout, dt, true, bad);
        break;
    }
    sec_fluxes_ += phase_seconds() - t0;
    return bad;
  }
  for (int d = 0; d < Dim; ++d) {
    const Arrays& in = d == 0 ? uin : uout;
    const double a = dt / dx_[d];
    switch (lim) {
      case Limiter::none:
        sweep_flux<Limiter::none>(d, wc, ws, in, uout, a, d == Dim - 1, bad);
        break;
      case Limiter::minmod:
        sweep_flux<Limiter::minmod>(d, wc, ws, in, uout, a, d == Dim - 1, bad);
        break;
      case Limiter::van_leer:
        sweep_flux<Limiter::van_leer>(d, wc, ws, in, uout, a, d == Dim - 1, bad);
        break;
      case Limiter::mc:
        sweep_flux<Limiter::mc>(d, wc, ws, in, uout, a, d == Dim - 1, bad);
        break;
    }
  }
  sec_fluxes_ += phase_seconds() - t0;
  return bad;
}

}  // namespace
}  // namespace hb::cartesian
