// Reconstruction: least-squares gradients over the Voronoi faces (Springel 2010 eq. 21, AREPO's improved estimate of
// Pakmor et al. 2016) with slope limiting. Part of the one translation unit moving_mesh.cpp, which includes it once, in
// its order: the rooms of a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/voronoi/moving_mesh_class.hpp"

namespace hb::voronoi {
namespace {

template <int Dim>
void Voronoi<Dim>::gradients(const std::vector<std::uint32_t>* cells, const std::vector<Vec3>& centroid) {
  const double t0 = cpu_seconds();
  const Mesh& m = mesh_;
  const Limiter limiter = set_.limiter;
  const bool hydrostatic_images = gravity_.has_value();  // loop-invariant: unswitched by the compiler
  const Vec3 g = gravity_ ? gravity_->g : Vec3{0, 0, 0};
  if (hydrostatic_images) wall_density_scales(cells, centroid);
  const int count = cells ? int(cells->size()) : n_;
#pragma omp parallel for schedule(static)
  for (int c = 0; c < count; ++c) {
    const int i = cells ? int((*cells)[c]) : c;
    double M[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    double b[NV][3] = {};
    double qi[NV], qmin[NV], qmax[NV];
    qi[0] = rho_[i];
    for (int k = 0; k < Dim; ++k) qi[1 + k] = v_[i][k];
    qi[NV - 1] = P_[i];
    for (int q = 0; q < NV; ++q) qmin[q] = qmax[q] = qi[q];
    const Vec3 si = centroid[i];
    for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) {
      const int code = m.cell_faces[e];
      const Face& f = m.faces[code >> 1];
      const int side = code & 1;
      const int j = side ? f.a : f.b;
      const Image im = image_of(m, f, side);
      const Vec3 sj = im.apply(centroid[j]);
      double qj[NV];
      if (im.inflow) {
        qj[0] = im.inflow->rho;
        for (int k = 0; k < Dim; ++k) qj[1 + k] = im.inflow->v[k];
        qj[NV - 1] = im.inflow->P;
      } else {
        const Vec3 vj = im.flip_velocity(v_[j]);
        qj[0] = rho_[j];
        for (int k = 0; k < Dim; ++k) qj[1 + k] = vj[k];
        qj[NV - 1] = P_[j];
        if (hydrostatic_images && im.reflect != 0 && im.flip == im.reflect) {
          const Vec3 dj = sj - centroid[j];
          const double xi = dot(wall_dlnrho_[j], dj);
          const double phi = std::abs(xi) > 1e-8 ? std::expm1(xi) / xi : 1 + 0.5 * xi;  // (e^xi - 1)/xi
          qj[0] = rho_[j] * std::exp(xi);
          qj[NV - 1] += rho_[j] * dot(g, dj) * phi;
        }
      }
      const Vec3 d = sj - si;
      double d2 = 0;
      for (int k = 0; k < Dim; ++k) d2 += d[k] * d[k];
      const double wgt = f.area / d2;
      for (int k = 0; k < Dim; ++k)
        for (int l = 0; l < Dim; ++l) M[k][l] += wgt * d[k] * d[l];
      for (int q = 0; q < NV; ++q) {
        const double dq = qj[q] - qi[q];
        for (int k = 0; k < Dim; ++k) b[q][k] += wgt * d[k] * dq;
        qmin[q] = std::min(qmin[q], qj[q]);
        qmax[q] = std::max(qmax[q], qj[q]);
      }
    }
    // Solve M g = b for each variable (M symmetric positive definite).
    double inv[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    bool ok = true;
    if constexpr (Dim == 1) {
      ok = M[0][0] > 0;
      if (ok) inv[0][0] = 1 / M[0][0];
    } else if constexpr (Dim == 2) {
      const double det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
      ok = det > 1e-12 * (M[0][0] * M[1][1]);
      if (ok) {
        inv[0][0] = M[1][1] / det;
        inv[1][1] = M[0][0] / det;
        inv[0][1] = inv[1][0] = -M[0][1] / det;
      }
    } else {
      const double c00 = M[1][1] * M[2][2] - M[1][2] * M[2][1];
      const double c01 = M[1][2] * M[2][0] - M[1][0] * M[2][2];
      const double c02 = M[1][0] * M[2][1] - M[1][1] * M[2][0];
      const double det = M[0][0] * c00 + M[0][1] * c01 + M[0][2] * c02;
      ok = det > 1e-12 * (M[0][0] * M[1][1] * M[2][2]);
      if (ok) {
        const double id = 1 / det;
        inv[0][0] = c00 * id;
        inv[0][1] = (M[0][2] * M[2][1] - M[0][1] * M[2][2]) * id;
        inv[0][2] = (M[0][1] * M[1][2] - M[0][2] * M[1][1]) * id;
        inv[1][0] = c01 * id;
        inv[1][1] = (M[0][0] * M[2][2] - M[0][2] * M[2][0]) * id;
        inv[1][2] = (M[0][2] * M[1][0] - M[0][0] * M[1][2]) * id;
        inv[2][0] = c02 * id;
        inv[2][1] = (M[0][1] * M[2][0] - M[0][0] * M[2][1]) * id;
        inv[2][2] = (M[0][0] * M[1][1] - M[0][1] * M[1][0]) * id;
      }
    }
    double g[NV][3] = {};
    if (ok)
      for (int q = 0; q < NV; ++q)
        for (int k = 0; k < Dim; ++k) {
          double s = 0;
          for (int l = 0; l < Dim; ++l) s += inv[k][l] * b[q][l];
          g[q][k] = s;
        }
    {
      // The range of the cell and its neighbours: face values are clipped to it (limiter=face), and so
      // are the time-extrapolated states of the second pass (all limiters).
      std::array<float, 5> lo{}, hi{};
      for (int q = 0; q < NV; ++q) {
        lo[q] = bound_float(qmin[q] - qi[q]);
        hi[q] = bound_float(qmax[q] - qi[q]);
      }
      blo_[i] = lo;
      bhi_[i] = hi;
    }
    if (limiter != Limiter::none && limiter != Limiter::face && ok) {
      double psi[NV], eps2[NV] = {};  // eps2 is read only by the smooth limiter, which sets it
      for (int q = 0; q < NV; ++q) psi[q] = 1;
      if (limiter == Limiter::smooth) {
        // Venkatakrishnan's threshold eps^2 = (K h)^3 q_s^2, with the scale q_s of each variable (rho, c
        // for the velocities, P) so that it is dimensionally consistent.
        const double kh = set_.smooth_k * std::pow(m.volume[i], 1.0 / Dim);
        const double kh3 = kh * kh * kh;
        const double c = std::sqrt(gamma_ * P_[i] / rho_[i]);
        eps2[0] = kh3 * qi[0] * qi[0];
        for (int k = 0; k < Dim; ++k) eps2[1 + k] = kh3 * c * c;
        eps2[NV - 1] = kh3 * qi[NV - 1] * qi[NV - 1];
      }
      for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) {
        const Face& f = m.faces[m.cell_faces[e] >> 1];
        const Vec3 dc = f.centroid - si;
        for (int q = 0; q < NV; ++q) {
          double delta = 0;
          for (int k = 0; k < Dim; ++k) delta += g[q][k] * dc[k];
          if (delta == 0) continue;
          const double dmax = delta > 0 ? qmax[q] - qi[q] : qmin[q] - qi[q];
          double p;
          if (limiter == Limiter::minmax) {
            p = dmax / delta;
          } else {
            // Venkatakrishnan (1995, J. Comput. Phys. 118, 120) eq. 8: a smooth version of min(1, dmax/delta).
            const double d2 = delta * delta, m2 = dmax * dmax;
            p = ((m2 + eps2[q]) * delta + 2 * d2 * dmax) / ((m2 + 2 * d2 + dmax * delta + eps2[q]) * delta);
          }
          psi[q] = std::min(psi[q], p);
        }
      }
      for (int q = 0; q < NV; ++q)
        for (int k = 0; k < Dim; ++k) g[q][k] *= psi[q];
    }
    if (lo_order_ && lo_cell_[i])  // first order in this retried step (advance): constant in the cell
      for (int q = 0; q < NV; ++q)
        for (int k = 0; k < Dim; ++k) g[q][k] = 0;
    Vec3 gr{0, 0, 0}, gp{0, 0, 0};
    for (int k = 0; k < Dim; ++k) {
      gr[k] = g[0][k];
      gp[k] = g[NV - 1][k];
    }
    grho_[i] = gr;
    gP_[i] = gp;
    for (int c = 0; c < Dim; ++c) {
      Vec3 gvc{0, 0, 0};
      for (int k = 0; k < Dim; ++k) gvc[k] = g[1 + c][k];
      gv_[c][i] = gvc;
    }
  }
  sec_grad_ += cpu_seconds() - t0;
}

}  // namespace
}  // namespace hb::voronoi
