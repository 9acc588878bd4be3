// The ends of the steps with individual time steps (moving_mesh_bins.hpp): the first-order repair of
// a failing cell's closing halves, and the close (accumulated fluxes taken, gravity's source over the
// cell's step, primitives of the new volumes).
// Part of the one translation unit moving_mesh.cpp, which includes it once, in its order.
#pragma once
#include "solvers/voronoi/moving_mesh_class.hpp"

namespace hb::voronoi {
namespace {

// positivity=cells with individual steps: an active cell whose step would end with rho <= 0 or P <= 0
// has the closing halves of its faces taken again at first order (the states of the starts of both
// cells' steps, unextrapolated), as the global step's first repair stage (moving_mesh_repair.hpp); the
// change enters both cells of each face with opposite signs. Up to 3 rounds as further cells fail;
// what still fails stops the run in close_steps (the opening halves, integrated on earlier meshes,
// are not taken again).
template <int Dim>
void Voronoi<Dim>::repair_closing(Tick now) {
  if (set_.positivity != Positivity::cells || set_.order != 2) return;
  const Mesh& m = mesh_;
  const double gm1 = gamma_ - 1;
  auto fails = [&](int i) {
    const double M = qm_[i] + am_[i], E = qe_[i] + ae_[i];
    const Vec3 p = qp_[i] + ap_[i];
    const double P = gm1 * (E - 0.5 * dot(p, p) / M) / m.volume[i];
    return !(M > 0 && P > 0 && std::isfinite(P));
  };
  lo_cell_.assign(std::size_t(n_), 0);
  for (int round = 0; round < 3; ++round) {
    std::vector<int> fresh;
    for (const std::uint32_t i : active_)
      if (!lo_cell_[i] && fails(int(i))) fresh.push_back(int(i));
    if (fresh.empty()) return;
    first_order_cells_ += std::int64_t(fresh.size());
    ++pass2_repairs_;
    std::vector<int> faces;
    for (int i : fresh)
      for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) faces.push_back(m.cell_faces[e] >> 1);
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    std::int64_t hlle = 0, recon = 0;
    for (const int fi : faces) {
      const Face& f = m.faces[fi];
      if (lo_cell_[f.a] || lo_cell_[f.b]) continue;  // first order already
      const bool two = m.two_sided(f);
      const double w = 0.5 * tl_.span(segment_start(f, two), now);
      const FaceFlux was = face_flux(f, rho1_, v1_, P1_, true, false, hlle, recon);
      const FaceFlux lo = face_flux(f, rho1_, v1_, P1_, true, true, hlle, recon);
      accumulate(f, two, w * (lo.m - was.m), w * (lo.p - was.p), w * (lo.e - was.e));
      if (scalar_) {
        const double dc = tracer_flux(f, w * lo.m) - tracer_flux(f, w * was.m);
        as_[f.a] -= dc;
        if (two) as_[f.b] += dc;
      }
    }
    for (int i : fresh) lo_cell_[i] = 1;
  }
}

// The ends of the active cells' steps: accumulated fluxes taken, primitives of the new volumes
// (checked: a cell left without positive density or pressure stops the run); the inactive involved
// cells take their predicted states.
template <int Dim>
void Voronoi<Dim>::close_steps(Tick now) {
  const double t0 = cpu_seconds();
  const double gm1 = gamma_ - 1;
  if (gravity_) {
    // Uniform gravity over the cell's own step, as the global step's two passes weigh it (take_step):
    // half with the start's mass and momentum, half with the end's mass and the velocity predicted to
    // the end (which carries g dt), so that a free fall is exact and the work is the step's mean g . p.
    const double tg = cpu_seconds();
    const Vec3 g = gravity_->g;
    for (const std::uint32_t i : active_) {
      const double h = (set_.order == 2 ? 0.5 : 1.0) * tl_.span(bins_.begin(i), now);
      double mom[Dim];
      for (int k = 0; k < Dim; ++k) mom[k] = ap_[i][k];
      uniform_gravity_kick(qm_[i], qp_[i], g, Dim, h, mom, ae_[i]);
      if (set_.order == 2) {
        const double m1 = qm_[i] + am_[i];
        uniform_gravity_kick(m1, m1 * v1_[i], g, Dim, h, mom, ae_[i]);
      }
      for (int k = 0; k < Dim; ++k) ap_[i][k] = mom[k];
    }
    sec_gravity_ += cpu_seconds() - tg;
  }
  for (const std::uint32_t i : active_) {
    qm_[i] += am_[i];
    qp_[i] = qp_[i] + ap_[i];
    qe_[i] += ae_[i];
    am_[i] = ae_[i] = 0;
    ap_[i] = Vec3{0, 0, 0};
    if (scalar_) {
      qs_[i] += as_[i];
      as_[i] = 0;
    }
  }
  for (const std::uint32_t i : involved_) {
    if (is_active_[i]) {
      const double V = mesh_.volume[i];
      const double rho = qm_[i] / V;
      const Vec3 v = (1.0 / qm_[i]) * qp_[i];
      double P = gm1 * (qe_[i] - 0.5 * dot(qp_[i], v)) / V;
      if (!(P > 0) && rho > 0 && PS_[i] > 0 && std::isfinite(qe_[i])) {
        // E - KE has cancelled (a cold or near-empty cell, after the first-order repair): the thermal
        // energy of the start's entropy at the new density, as AREPO's entropy for cold flows
        // (USE_ENTROPY_FOR_COLD_FLOWS) takes it; the cell's energy is then not conserved.
        P = PS_[i] * std::pow(rho / rhoS_[i], gamma_);
        qe_[i] = 0.5 * dot(qp_[i], v) + P * V / gm1;
        ++adiabatic_closes_;
      }
      if (!std::isfinite(qm_[i] + qe_[i] + qp_[i][0] + qp_[i][1] + qp_[i][2])) fail(int(i), "nan", qm_[i]);
      if (!(rho > 0) || !std::isfinite(rho)) fail(int(i), "density", rho);
      if (!(P > 0) || !std::isfinite(P)) fail(int(i), "pressure", P);
      rho_[i] = rho;
      v_[i] = v;
      P_[i] = P;
    } else {
      rho_[i] = rho1_[i];
      v_[i] = v1_[i];
      P_[i] = P1_[i];
    }
    cs_[i] = std::sqrt(gamma_ * P_[i] / rho_[i]);
  }
  sec_other_ += cpu_seconds() - t0;
}

}  // namespace
}  // namespace hb::voronoi
