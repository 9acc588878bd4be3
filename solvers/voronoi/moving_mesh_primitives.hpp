// Geometry and primitives: mesh rebuild and periodic wrapping, W = W(Q/V) with the health check, wall density scales.
// Part of the one translation unit moving_mesh.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/voronoi/moving_mesh_class.hpp"

namespace hb::voronoi {
namespace {

template <int Dim>
void Voronoi<Dim>::rebuild_mesh() {
  const double t0 = cpu_seconds();
  tess_->build(r_, mesh_);
  sec_tess_ += cpu_seconds() - t0;
}

template <int Dim>
void Voronoi<Dim>::wrap(Vec3& x) const {
  for (int k = 0; k < Dim; ++k)
    if (scene_.boundary[k].periodic()) {
      const double lo = scene_.box.lo[k], L = scene_.box.length(k);
      if (x[k] >= lo + L) x[k] -= L;
      if (x[k] < lo) x[k] += L;
      if (x[k] >= lo + L) x[k] = lo;  // -tiny + L rounded up to L
    }
}

template <int Dim>
void Voronoi<Dim>::fail(int i, const std::string& q, double val) const {
  FailureInfo f;
  f.step = steps_;
  f.time = t_;
  f.element = i;
  if (i >= 0) f.position = r_[i];
  f.quantity = q;
  f.value = val;
  throw NumericalFailure(f);
}

// W = W(Q / V), sound speeds, and the health check of Solver::advance.
template <int Dim>
void Voronoi<Dim>::primitives_and_check() {
  // Checked before anything is stored: a failed update leaves the primitives of t^n in place, which the
  // repair of its second pass (advance) reads.
  const double t0 = cpu_seconds();
  const double gm1 = gamma_ - 1;
  auto primitive = [&](int i, double& rho, Vec3& v, double& P) {
    const double V = mesh_.volume[i];
    rho = qm_[i] / V;
    v = (1.0 / qm_[i]) * qp_[i];
    P = gm1 * (qe_[i] - 0.5 * dot(qp_[i], v)) / V;
  };
  int bad = -1;
#pragma omp parallel for schedule(static) reduction(max : bad)
  for (int i = 0; i < n_; ++i) {
    double rho, P;
    Vec3 v;
    primitive(i, rho, v, P);
    const double inf = std::numeric_limits<double>::infinity();
    const bool ok = rho > 0 && P > 0 && rho < inf && P < inf && std::isfinite(v[0] + v[1] + v[2]);
    if (!ok) bad = std::max(bad, i);
  }
  if (bad >= 0) {
    sec_other_ += cpu_seconds() - t0;
    for (int i = 0; i < n_; ++i) {
      double rho, P;
      Vec3 v;
      primitive(i, rho, v, P);
      if (!std::isfinite(qm_[i] + qe_[i] + qp_[i][0] + qp_[i][1] + qp_[i][2])) fail(i, "nan", qm_[i]);
      if (!(rho > 0) || !std::isfinite(rho)) fail(i, "density", rho);
      if (!(P > 0) || !std::isfinite(P)) fail(i, "pressure", P);
      if (!std::isfinite(v[0] + v[1] + v[2])) fail(i, "velocity", v[0]);
    }
    fail(-1, "nan", 0);
  }
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n_; ++i) {
    primitive(i, rho_[i], v_[i], P_[i]);
    cs_[i] = std::sqrt(gamma_ * P_[i] / rho_[i]);
  }
  sec_other_ += cpu_seconds() - t0;
}

// Least-squares gradients (Pakmor et al. 2016 eqs. 17-19): minimise
//   sum_j (A_ij / |d_ij|^2) (q_j - q_i - grad q . d_ij)^2,  d_ij = s_j - s_i (centroids),
// then the limiter of Springel 2010 eq. 30: grad q *= min(1, min_faces psi_ij), where psi_ij keeps the
// value extrapolated to the face centroid within [min_j q_j, max_j q_j] (the cell and its neighbours).
// wall_dlnrho_[i] (gravity runs only): grad ln rho of each cell with a reflective image, by least
// squares over its real neighbours (the same weights A_ij/|d_ij|^2 as gradients()), for the
// hydrostatic continuation of its images. |grad ln rho . d| is capped at ln 2 over a separation d (a
// factor 2), so a wall cell of a strongly mixed flow cannot extrapolate extreme images; a hydrostatic
// state has |d|/H << 1. Cells without image faces, or whose real neighbours do not span the space,
// keep 0 (mirrored density, linear pressure). With `cells` (individual steps: the active cells, whose
// gradients are taken) only theirs are computed, from the centroids the gradients read; the others
// keep the scales of the starts of their steps, which their images carry until then (checkpointed).
template <int Dim>
void Voronoi<Dim>::wall_density_scales(const std::vector<std::uint32_t>* cells, const std::vector<Vec3>& centroid) {
  const Mesh& m = mesh_;
  if (!cells || wall_dlnrho_.size() != std::size_t(n_)) wall_dlnrho_.assign(std::size_t(n_), Vec3{0, 0, 0});
  const int count = cells ? int(cells->size()) : n_;
#pragma omp parallel for schedule(static)
  for (int c = 0; c < count; ++c) {
    const int i = cells ? int((*cells)[c]) : c;
    if (cells) wall_dlnrho_[std::size_t(i)] = Vec3{0, 0, 0};
    bool wall = false;
    double M[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, b[3] = {0, 0, 0}, dmax2 = 0;
    const Vec3 si = centroid[i];
    const double li = std::log(rho_[i]);
    for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) {
      const int code = m.cell_faces[e];
      const Face& f = m.faces[code >> 1];
      const int side = code & 1;
      const Image im = image_of(m, f, side);
      if (im.inflow) continue;
      if (im.reflect != 0) {
        wall = wall || im.flip == im.reflect;
        continue;
      }
      const int j = side ? f.a : f.b;
      const Vec3 d = im.apply(centroid[j]) - si;
      double d2 = 0;
      for (int k = 0; k < Dim; ++k) d2 += d[k] * d[k];
      dmax2 = std::max(dmax2, d2);
      const double wgt = f.area / d2, dq = std::log(rho_[j]) - li;
      for (int k = 0; k < Dim; ++k) {
        b[k] += wgt * d[k] * dq;
        for (int l = 0; l < Dim; ++l) M[k][l] += wgt * d[k] * d[l];
      }
    }
    if (!wall) continue;
    Vec3 lam{0, 0, 0};
    if constexpr (Dim == 1) {
      if (M[0][0] > 0) lam[0] = b[0] / M[0][0];
    } else if constexpr (Dim == 2) {
      const double det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
      if (det > 1e-12 * (M[0][0] * M[1][1])) {
        lam[0] = (M[1][1] * b[0] - M[0][1] * b[1]) / det;
        lam[1] = (M[0][0] * b[1] - M[1][0] * b[0]) / det;
      }
    } else {
      const double c00 = M[1][1] * M[2][2] - M[1][2] * M[2][1];
      const double c01 = M[1][2] * M[2][0] - M[1][0] * M[2][2];
      const double c02 = M[1][0] * M[2][1] - M[1][1] * M[2][0];
      const double det = M[0][0] * c00 + M[0][1] * c01 + M[0][2] * c02;
      if (det > 1e-12 * (M[0][0] * M[1][1] * M[2][2])) {
        const double id = 1 / det;
        const double inv[3][3] = {
            {c00 * id, (M[0][2] * M[2][1] - M[0][1] * M[2][2]) * id, (M[0][1] * M[1][2] - M[0][2] * M[1][1]) * id},
            {c01 * id, (M[0][0] * M[2][2] - M[0][2] * M[2][0]) * id, (M[0][2] * M[1][0] - M[0][0] * M[1][2]) * id},
            {c02 * id, (M[0][1] * M[2][0] - M[0][0] * M[2][1]) * id, (M[0][0] * M[1][1] - M[0][1] * M[1][0]) * id}};
        for (int k = 0; k < 3; ++k) lam[k] = inv[k][0] * b[0] + inv[k][1] * b[1] + inv[k][2] * b[2];
      }
    }
    // The cap: an image lies within about 2 |d_max| of the cell.
    const double cap = std::log(2.0) / (2 * std::sqrt(dmax2) + 1e-300);
    const double l = std::sqrt(dot(lam, lam));
    if (l > cap) lam = (cap / l) * lam;
    wall_dlnrho_[std::size_t(i)] = lam;
  }
}

}  // namespace
}  // namespace hb::voronoi
