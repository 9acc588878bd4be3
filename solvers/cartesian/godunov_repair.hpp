// Positivity and repair: cells an update leaves unhealthy, the first-order HLLE flux correction, the failure report.
// Part of the one translation unit godunov.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/cartesian/godunov_class.hpp"

namespace hb::cartesian {
namespace {

template <int Dim>
std::vector<std::ptrdiff_t> Godunov<Dim>::bad_cells(const Arrays& u) const {
  std::vector<std::ptrdiff_t> out;
  for (int k = 0; k < blk_.n[2]; ++k)
    for (int j = 0; j < blk_.n[1]; ++j)
      for (int i = 0; i < blk_.n[0]; ++i) {
        const std::ptrdiff_t c = cell_index(i, j, k);
        const double rho = u[0][c];
        double m2 = 0;
        for (int d = 0; d < Dim; ++d) m2 += u[1 + d][c] * (u[1 + d][c] / rho);
        const double P = (gamma_ - 1) * (u[NV - 1][c] - 0.5 * m2);
        if (!(rho > 0 && P > 0 && std::isfinite(rho) && std::isfinite(P))) out.push_back(c);
      }
  return out;
}

// First-order flux correction (in the spirit of AthenaK's FOFC): on every face of a cell the update
// left with rho or P not positive, the flux used (limiter Lim, flux F, from wc/ws) is replaced by the
// donor-cell HLLE flux of W^n (`wlow`; Einfeldt's positively conservative scheme), in both cells that
// share the face, so the correction conserves. A cell all of whose faces are corrected has had the
// first-order HLLE update from U^n. Repeated while corrections create new bad cells; each face is
// corrected once; faces are visited in index order (deterministic).
template <int Dim>
template <Limiter Lim, Flux F>
void Godunov<Dim>::correct_faces(const Arrays& wc_a, const Arrays& ws_a, const Arrays& wlow_a, Arrays& u, double dt) {
  auto coords = [&](std::ptrdiff_t c) {
    std::array<int, 3> ijk{0, 0, 0};
    std::ptrdiff_t r = c;
    for (int d = Dim - 1; d >= 0; --d) {
      ijk[d] = int(r / blk_.stride[d]) - NG;
      r %= blk_.stride[d];
    }
    return ijk;
  };
  // A face is named by the storage index of the cell on its high side and its axis; a periodic
  // boundary face by its low-boundary copy.
  std::vector<std::pair<std::ptrdiff_t, int>> done;
  std::int64_t unused = 0;
  for (int pass = 0; pass < 8; ++pass) {
    const std::vector<std::ptrdiff_t> cells = bad_cells(u);
    std::vector<std::pair<std::ptrdiff_t, int>> faces;
    for (const std::ptrdiff_t c : cells) {
      const auto ijk = coords(c);
      for (int d = 0; d < Dim; ++d) {
        faces.push_back({c, d});
        if (ijk[d] == blk_.n[d] - 1 && bc_[d].periodic())
          faces.push_back({c - std::ptrdiff_t(blk_.n[d] - 1) * blk_.stride[d], d});
        else
          faces.push_back({c + blk_.stride[d], d});
      }
    }
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    std::vector<std::pair<std::ptrdiff_t, int>> fresh;
    std::set_difference(faces.begin(), faces.end(), done.begin(), done.end(), std::back_inserter(fresh));
    if (fresh.empty()) return;  // nothing left to correct: the health check reports what remains
    for (const auto& [c, d] : fresh) {
      const auto role = roles(d);
      std::array<const double*, NV> wc, ws, wl;
      for (int v = 0; v < NV; ++v) {
        wc[v] = wc_a[role[v]].data();
        ws[v] = ws_a[role[v]].data();
        wl[v] = wlow_a[role[v]].data();
      }
      double fh[NV], fl[NV];
      double* ph[NV];
      double* pl[NV];
      for (int v = 0; v < NV; ++v) {
        ph[v] = fh + v;
        pl[v] = fl + v;
      }
      const std::ptrdiff_t s = blk_.stride[d];
      face_row<Dim, Lim, F>(wc.data(), ws.data(), c, s, 1, gamma_, ph, unused);
      face_row<Dim, Limiter::none, Flux::hlle>(wl.data(), wl.data(), c, s, 1, gamma_, pl, unused);
      const double a = dt / dx_[d];
      const int id = coords(c)[d];
      // The cell below the face: interior, or the periodic image of the ghost.
      std::ptrdiff_t lo = -1;
      if (id > 0)
        lo = c - s;
      else if (bc_[d].periodic())
        lo = c + std::ptrdiff_t(blk_.n[d] - 1) * s;
      const std::ptrdiff_t hi = id < blk_.n[d] ? c : -1;
      for (int v = 0; v < NV; ++v) {
        const double delta = a * (fh[v] - fl[v]);
        if (lo >= 0) u[role[v]][lo] += delta;
        if (hi >= 0) u[role[v]][hi] -= delta;
      }
    }
    first_order_fixes_ += std::int64_t(fresh.size());
    std::vector<std::pair<std::ptrdiff_t, int>> merged;
    std::merge(done.begin(), done.end(), fresh.begin(), fresh.end(), std::back_inserter(merged));
    done.swap(merged);
  }
}

template <int Dim>
void Godunov<Dim>::first_order_fix(Limiter lim, bool hllc_high, const Arrays& wc, const Arrays& ws, const Arrays& wlow,
                                   Arrays& u, double dt) {
  const double t0 = phase_seconds();
  auto run = [&]<Limiter L>() {
    if (!hllc_high) {
      correct_faces<L, Flux::hlle>(wc, ws, wlow, u, dt);
      return;
    }
    switch (set_.riemann) {
      case riemann::Kind::hllc:
        if (set_.hlle_fallback)
          correct_faces<L, Flux::hllc_fallback>(wc, ws, wlow, u, dt);
        else
          correct_faces<L, Flux::hllc>(wc, ws, wlow, u, dt);
        break;
      case riemann::Kind::hlle:
        correct_faces<L, Flux::hlle>(wc, ws, wlow, u, dt);
        break;
      case riemann::Kind::exact:
        correct_faces<L, Flux::exact>(wc, ws, wlow, u, dt);
        break;
    }
  };
  switch (lim) {
    case Limiter::none:
      run.template operator()<Limiter::none>();
      break;
    case Limiter::minmod:
      run.template operator()<Limiter::minmod>();
      break;
    case Limiter::van_leer:
      run.template operator()<Limiter::van_leer>();
      break;
    case Limiter::mc:
      run.template operator()<Limiter::mc>();
      break;
  }
  sec_fixes_ += phase_seconds() - t0;
}

template <int Dim>
void Godunov<Dim>::report_failure(const Arrays& u, const Arrays& w) const {
  FailureInfo f;
  f.step = steps_;
  f.time = t_;
  for (int k = 0; k < blk_.n[2]; ++k)
    for (int j = 0; j < blk_.n[1]; ++j)
      for (int i = 0; i < blk_.n[0]; ++i) {
        const std::ptrdiff_t c = cell_index(i, j, k);
        const double rho = w[0][c], P = w[NV - 1][c];
        std::string q;
        double val = 0;
        for (int v = 0; v < NV && q.empty(); ++v)
          if (!std::isfinite(u[v][c])) {
            q = "nan";
            val = u[v][c];
          }
        if (q.empty() && !(rho > 0)) {
          q = "density";
          val = rho;
        }
        if (q.empty() && !(P > 0)) {
          q = "pressure";
          val = P;
        }
        if (q.empty() && !std::isfinite(P)) {
          q = "pressure";
          val = P;
        }
        if (!q.empty()) {
          f.element = interior_id(i, j, k);
          f.position = centre(i, j, k);
          f.quantity = q;
          f.value = val;
          throw NumericalFailure(f);
        }
      }
  f.quantity = "signal_speed";
  f.value = std::numeric_limits<double>::infinity();
  throw NumericalFailure(f);
}

}  // namespace
}  // namespace hb::cartesian
