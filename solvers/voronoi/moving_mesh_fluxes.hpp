// Fluxes: states extrapolated to each face, the Riemann problem in the moving face frame (Springel 2010 §3.2), the face
// loop. Part of the one translation unit moving_mesh.cpp, which includes it once, in its order: the rooms of a solver
// are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/voronoi/moving_mesh_class.hpp"

namespace hb::voronoi {
namespace {

// The state extrapolated from cell c's centroid (origin_) to x with its limited gradients.
template <int Dim>
Prim Voronoi<Dim>::reconstruct(int c, const Vec3& x, const std::vector<double>& rho, const std::vector<Vec3>& vel,
                               const std::vector<double>& P, bool extrapolate, bool first_order,
                               std::int64_t& recon) const {
  // A first-order face of a repaired or retried step (advance): the states of t^n on both sides.
  // With individual time steps: the states of the starts of the two cells' steps.
  if (first_order) return individual() ? Prim{rhoS_[c], vS_[c], PS_[c]} : Prim{rho_[c], v_[c], P_[c]};
  Prim q{rho[c], vel[c], P[c]};
  if (!extrapolate) return q;
  const Vec3 d = x - origin_[c];
  Prim e = q;
  if (set_.limiter == Limiter::face) {
    double lo[NV], hi[NV];
    for (int q = 0; q < NV; ++q) {
      lo[q] = blo_[c][q];
      hi[q] = bhi_[c][q];
    }
    e.rho += std::clamp(dot(grho_[c], d), lo[0], hi[0]);
    e.P += std::clamp(dot(gP_[c], d), lo[NV - 1], hi[NV - 1]);
    for (int k = 0; k < Dim; ++k) e.v[k] += std::clamp(dot(gv_[k][c], d), lo[1 + k], hi[1 + k]);
  } else {
    e.rho += dot(grho_[c], d);
    e.P += dot(gP_[c], d);
    for (int k = 0; k < Dim; ++k) e.v[k] += dot(gv_[k][c], d);
  }
  if (e.rho > 0 && e.P > 0) return e;
  ++recon;
  return q;
}

// The Riemann problem of one face in the frame of the moving face (Springel 2010 §3.2), its fluxes
// rotated back to the lab frame, times the area.
template <int Dim>
typename Voronoi<Dim>::FaceFlux Voronoi<Dim>::face_flux(const Face& f, const std::vector<double>& rho0,
                                                        const std::vector<Vec3>& v0, const std::vector<double>& P0,
                                                        bool extrapolate, bool first_order, std::int64_t& hlle,
                                                        std::int64_t& recon) const {
  const Mesh& m = mesh_;
  const double gamma = gamma_;
  const riemann::Kind kind = set_.riemann;
  const bool fallback = set_.hlle_fallback;
  const Image im = image_of(m, f, 0);
  const Vec3 n = f.normal;
  const Vec3 c = f.centroid;
  const Prim L = reconstruct(f.a, c, rho0, v0, P0, extrapolate, first_order, recon);
  Prim R;
  const bool self_wall = f.a == f.b && im.reflect != 0 && im.flip == im.reflect && !im.inflow;
  if (self_wall) {
    R = L;
    R.v = L.v - (2 * dot(L.v, n)) * n;
  } else if (im.inflow) {
    R = {im.inflow->rho, im.inflow->v, im.inflow->P};
  } else {
    R = reconstruct(f.b, im.to_source(c), rho0, v0, P0, extrapolate, first_order, recon);
    R.v = im.flip_velocity(R.v);
  }
  // Face velocity (Springel 2010 eq. 33): the mean of the generators' velocities plus the part of
  // their relative motion that moves the face centroid, capped for very distorted cells as AREPO does.
  const Vec3 wl = w_[f.a], wr = im.rotate(w_[f.b]);
  Vec3 wf = 0.5 * (wl + wr);
  if (!self_wall) {
    const Vec3 rl = r_[f.a], rr = im.apply(r_[f.b]);
    const Vec3 mid = c - 0.5 * (rl + rr);
    const double dist = norm(rr - rl), cm = norm(mid);
    double facv = dot(mid, wl - wr) / dist;
    if (cm > 0.9 * dist) facv *= 0.9 * dist / cm;
    wf = wf + facv * n;
  } else {
    wf = wf - dot(wf, n) * n;
  }
  // Rotate into the face frame (normal, tangents).
  Vec3 t1{0, 0, 0}, t2{0, 0, 0};
  if constexpr (Dim == 2) t1 = {-n[1], n[0], 0};
  if constexpr (Dim == 3) {
    if (std::abs(n[0]) < 0.9)
      t1 = Vec3{0, -n[2], n[1]};
    else
      t1 = Vec3{n[2], 0, -n[0]};
    t1 = (1.0 / norm(t1)) * t1;
    t2 = cross(n, t1);
  }
  riemann::FaceStateT<NT> sl, sr;
  const Vec3 ul = L.v - wf, ur = R.v - wf;
  sl.rho = L.rho;
  sl.P = L.P;
  sl.vn = dot(ul, n);
  sr.rho = R.rho;
  sr.P = R.P;
  sr.vn = dot(ur, n);
  if constexpr (NT >= 1) {
    sl.vt[0] = dot(ul, t1);
    sr.vt[0] = dot(ur, t1);
  }
  if constexpr (NT >= 2) {
    sl.vt[1] = dot(ul, t2);
    sr.vt[1] = dot(ur, t2);
  }
  riemann::FluxT<NT> fx;
  switch (kind) {
    case riemann::Kind::hllc:
      fx = fallback ? riemann::hllc_flux_with_fallback(sl, sr, gamma, hlle) : riemann::hllc_flux(sl, sr, gamma);
      break;
    case riemann::Kind::hlle:
      fx = riemann::hlle_flux(sl, sr, gamma);
      break;
    case riemann::Kind::exact:
      fx = riemann::exact_flux(sl, sr, gamma);
      break;
  }
  Vec3 mom = fx.mom_n * n;
  if constexpr (NT >= 1) mom = mom + fx.mom_t[0] * t1;
  if constexpr (NT >= 2) mom = mom + fx.mom_t[1] * t2;
  // Back to the lab frame (Springel 2010 eq. 17).
  const double A = f.area;
  FaceFlux F;
  F.m = A * fx.mass;
  F.p = A * (mom + fx.mass * wf);
  F.e = A * (fx.energy + dot(wf, mom) + 0.5 * dot(wf, wf) * fx.mass);
  return F;
}

// Fluxes through every face, times the face area (from a to b along the normal), summed into the
// cells' dm_/dp_/de_ (and the tracer's ds_) with the pass's weight: -w A F for the face's a, +w A F
// for its b where the face is two-sided, so each face's flux enters its two cells with opposite signs
// (conservation to round-off). first: the sums start from zero. Every cell adds its faces in face
// order, whatever the thread count, so the sums do not depend on it:
//   - one thread: the faces in blocks, each block's fluxes into block-sized buffers, then added in
//     face order; no per-face flux array of the whole mesh is held (in 3D 40 bytes a face, ~300 bytes
//     a cell);
//   - several: every face's flux in parallel into arrays of the whole mesh, then every cell sums its
//     faces (mesh.cell_faces, in face order) in parallel: the same additions in the same order.
template <int Dim>
void Voronoi<Dim>::face_fluxes(const std::vector<double>& rho0, const std::vector<Vec3>& v0,
                               const std::vector<double>& P0, bool extrapolate, double weight, bool first) {
  const double t0 = cpu_seconds();
  double t_scalar = 0;
  std::int64_t hlle = 0, recon = 0;
  constexpr int kByCellMin = 8192;  // faces from which the sums go in parallel (below, waking a thread costs more)
  if (omp_get_max_threads() > 1 && int(mesh_.faces.size()) >= kByCellMin)
    face_fluxes_by_cell(rho0, v0, P0, extrapolate, weight, first, hlle, recon, t_scalar);
  else
    face_fluxes_by_block(rho0, v0, P0, extrapolate, weight, first, hlle, recon, t_scalar);
  hlle_fallbacks_ += hlle;
  recon_fallbacks_ += recon;
  sec_scalar_ += t_scalar;
  sec_flux_ += cpu_seconds() - t0 - t_scalar;
}

// The fluxes of faces [f0, f1) in parallel into fm_, fp_, fe_ from index 0 (first-order where a cell
// is marked so).
template <int Dim>
void Voronoi<Dim>::face_flux_range(int f0, int f1, const std::vector<double>& rho0, const std::vector<Vec3>& v0,
                                   const std::vector<double>& P0, bool extrapolate, std::int64_t& hlle,
                                   std::int64_t& recon) {
  const Mesh& m = mesh_;
  std::int64_t h = 0, r = 0;
#pragma omp parallel for schedule(static) reduction(+ : h, r)
  for (int fi = f0; fi < f1; ++fi) {
    const Face& f = m.faces[fi];
    const bool first_order = lo_order_ && (lo_cell_[f.a] || lo_cell_[f.b]);
    const FaceFlux F = face_flux(f, rho0, v0, P0, extrapolate, first_order, h, r);
    fm_[fi - f0] = F.m;
    fp_[fi - f0] = F.p;
    fe_[fi - f0] = F.e;
  }
  hlle += h;
  recon += r;
}

template <int Dim>
void Voronoi<Dim>::face_fluxes_by_block(const std::vector<double>& rho0, const std::vector<Vec3>& v0,
                                        const std::vector<double>& P0, bool extrapolate, double weight, bool first,
                                        std::int64_t& hlle, std::int64_t& recon, double& t_scalar) {
  const Mesh& m = mesh_;
  const int nf = int(m.faces.size());
  constexpr int kBlock = 4096;
  const int nb = std::min(nf, kBlock);
  fm_.resize(nb);
  fe_.resize(nb);
  fp_.resize(nb);
  if (first) {
    std::fill(dm_.begin(), dm_.end(), 0.0);
    std::fill(de_.begin(), de_.end(), 0.0);
    std::fill(dp_.begin(), dp_.end(), Vec3{0, 0, 0});
    if (scalar_) std::fill(ds_.begin(), ds_.end(), 0.0);
  }
  for (int f0 = 0; f0 < nf; f0 += kBlock) {
    const int f1 = std::min(nf, f0 + kBlock);
    face_flux_range(f0, f1, rho0, v0, P0, extrapolate, hlle, recon);
    for (int fi = f0; fi < f1; ++fi) {
      const Face& f = m.faces[fi];
      const double dm = weight * fm_[fi - f0], de = weight * fe_[fi - f0];
      const Vec3 dp = weight * fp_[fi - f0];
      dm_[f.a] -= dm;
      de_[f.a] -= de;
      dp_[f.a] = dp_[f.a] - dp;
      if (m.two_sided(f)) {
        dm_[f.b] += dm;
        de_[f.b] += de;
        dp_[f.b] = dp_[f.b] + dp;
      }
    }
    if (scalar_) {
      // The tracer mass q_c = m c moves with the face mass flux, upwind: F_c = F_m c of the cell the
      // mass leaves (c = q_c / m at t^n in both passes).
      const double ts = cpu_seconds();
      for (int fi = f0; fi < f1; ++fi) {
        const Face& f = m.faces[fi];
        const double fmass = fm_[fi - f0];
        const int up = fmass >= 0 ? f.a : f.b;
        const double fc = weight * fmass * (qs_[up] / qm_[up]);
        ds_[f.a] -= fc;
        if (m.two_sided(f)) ds_[f.b] += fc;
      }
      t_scalar += cpu_seconds() - ts;
    }
  }
}

template <int Dim>
void Voronoi<Dim>::face_fluxes_by_cell(const std::vector<double>& rho0, const std::vector<Vec3>& v0,
                                       const std::vector<double>& P0, bool extrapolate, double weight, bool first,
                                       std::int64_t& hlle, std::int64_t& recon, double& t_scalar) {
  const Mesh& m = mesh_;
  const int nf = int(m.faces.size());
  fm_.resize(std::size_t(nf));
  fe_.resize(std::size_t(nf));
  fp_.resize(std::size_t(nf));
  face_flux_range(0, nf, rho0, v0, P0, extrapolate, hlle, recon);
  // Each cell sums its faces in face order (mesh.cell_faces), the order a loop over the faces would
  // add them in: the same bits, in parallel.
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n_; ++i) {
    double dm = first ? 0.0 : dm_[i], de = first ? 0.0 : de_[i];
    Vec3 dp = first ? Vec3{0, 0, 0} : dp_[i];
    for (int k = m.cell_begin[i]; k < m.cell_begin[i + 1]; ++k) {
      const int fi = m.cell_faces[k] >> 1;
      const double wm = weight * fm_[fi], we = weight * fe_[fi];
      const Vec3 wp = weight * fp_[fi];
      if (m.cell_faces[k] & 1) {
        dm += wm;
        de += we;
        dp = dp + wp;
      } else {
        dm -= wm;
        de -= we;
        dp = dp - wp;
      }
    }
    dm_[i] = dm;
    de_[i] = de;
    dp_[i] = dp;
  }
  if (scalar_) {
    // The tracer mass q_c = m c moves with the face mass flux, upwind: F_c = F_m c of the cell the
    // mass leaves (c = q_c / m at t^n in both passes).
    const double ts = cpu_seconds();
    if (first) std::fill(ds_.begin(), ds_.end(), 0.0);
    for (int fi = 0; fi < nf; ++fi) {
      const Face& f = m.faces[fi];
      const double fmass = fm_[fi];
      const int up = fmass >= 0 ? f.a : f.b;
      const double fc = weight * fmass * (qs_[up] / qm_[up]);
      ds_[f.a] -= fc;
      if (m.two_sided(f)) ds_[f.b] += fc;
    }
    t_scalar += cpu_seconds() - ts;
  }
}

}  // namespace
}  // namespace hb::voronoi
