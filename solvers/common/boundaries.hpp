// Physical boundary conditions for structure-of-arrays cell data with ghost layers, kept apart from
// the solvers' loops (as AthenaK's bvals/physics/hydro_bcs.cpp is from its buffer exchange).
//
// The data are primitive variables in the order (rho, v_0 .. v_{Dim-1}, P), one contiguous array per
// variable, on a block of n[a] interior cells plus `ng` ghost layers on each side of every active
// axis; index(i, j, k) = (i + ng) + sx (j + ng) + sx sy (k + ng) with unused axes of extent 1.
//   periodic  : ghost = the interior cell one period away
//   reflective: ghost = mirror image of the interior (i -> -1 - i), normal velocity negated
//   outflow   : ghost = the nearest interior cell (zero gradient)
//   inflow    : ghost = the scene's fixed state
// Only the face ghosts of the interior are filled (no edges or corners): a dimensionally unsplit
// scheme without transverse corrections never reads them.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

#include "problems/scene.hpp"

namespace hb {

template <int Dim>
struct GhostBlock {
  std::array<int, 3> n{1, 1, 1};  // interior cells per axis (1 for unused axes)
  int ng = 2;
  std::array<std::ptrdiff_t, 3> stride{1, 0, 0};
  std::ptrdiff_t index(int i, int j, int k) const {
    return (i + ng) + stride[1] * (Dim > 1 ? j + ng : 0) + stride[2] * (Dim > 2 ? k + ng : 0);
  }
};

// Fills the ghost layers of `axis` for the NV = Dim + 2 primitive arrays w[0..NV).
template <int Dim>
void fill_ghosts(double* const* w, const GhostBlock<Dim>& b, int axis, const AxisBoundary& bc) {
  constexpr int NV = Dim + 2;
  const int n = b.n[axis], ng = b.ng;
  const std::ptrdiff_t s = b.stride[axis];
  // Transverse interior extents.
  const int t1 = (axis + 1) % 3, t2 = (axis + 2) % 3;
  const int n1 = b.n[t1], n2 = b.n[t2];
  auto base_of = [&](int a1, int a2) {
    std::array<int, 3> ijk{0, 0, 0};
    ijk[t1] = a1;
    ijk[t2] = a2;
    ijk[axis] = 0;
    return b.index(ijk[0], ijk[1], ijk[2]);
  };
  for (int side = 0; side < 2; ++side) {
    const BoundarySide& bs = side == 0 ? bc.lo : bc.hi;
    std::array<double, NV> fixed{};
    if (bs.kind == BoundaryKind::inflow) {
      fixed[0] = bs.inflow.rho;
      for (int d = 0; d < Dim; ++d) fixed[1 + d] = bs.inflow.v[d];
      fixed[NV - 1] = bs.inflow.P;
    }
    auto fill_rows = [&](int a2) {
      for (int a1 = 0; a1 < n1; ++a1) {
        const std::ptrdiff_t c0 = base_of(a1, a2);  // interior cell 0 along the axis
        for (int g = 0; g < ng; ++g) {
          // Ghost g counts outwards: cell -1-g on the low side, n+g on the high side.
          const std::ptrdiff_t ghost = side == 0 ? c0 - (g + 1) * s : c0 + (n + g) * s;
          std::ptrdiff_t src = 0;
          switch (bs.kind) {
            case BoundaryKind::periodic: {
              const int p = side == 0 ? -1 - g : n + g;
              src = c0 + (((p % n) + n) % n) * s;
              break;
            }
            case BoundaryKind::reflective:
              src = side == 0 ? c0 + g * s : c0 + (n - 1 - g) * s;
              break;
            case BoundaryKind::outflow:
              src = side == 0 ? c0 : c0 + (n - 1) * s;
              break;
            case BoundaryKind::inflow:
              break;
          }
          if (bs.kind == BoundaryKind::inflow) {
            for (int v = 0; v < NV; ++v) w[v][ghost] = fixed[v];
          } else {
            for (int v = 0; v < NV; ++v) w[v][ghost] = w[v][src];
            if (bs.kind == BoundaryKind::reflective) w[1 + axis][ghost] = -w[1 + axis][src];
          }
        }
      }
    };
    // Each row's ghosts are its own: rows are shared among threads where there are many (a serial
    // fill was 3% of a 3D step, the largest serial share of the cartesian solver). Small faces stay
    // serial without entering a parallel region at all: an `if(false)` region still costs a runtime
    // call, 5% of a 1D step of 1024 cells.
    if (std::int64_t(n1) * n2 >= 4096) {
#pragma omp parallel for schedule(static)
      for (int a2 = 0; a2 < n2; ++a2) fill_rows(a2);
    } else {
      for (int a2 = 0; a2 < n2; ++a2) fill_rows(a2);
    }
  }
}

}  // namespace hb
