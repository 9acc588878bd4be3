// Positivity and repair: cells a step leaves unhealthy, first-order retries and second-pass repairs; one step with its
// retries. Part of the one translation unit moving_mesh.cpp, which includes it once, in its order: the rooms of a
// solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/voronoi/moving_mesh_class.hpp"

namespace hb::voronoi {
namespace {

// Cells of the current (failed) update with rho <= 0 or P <= 0 that are not yet taken at first order.
template <int Dim>
std::vector<int> Voronoi<Dim>::failing_cells() const {
  std::vector<int> out;
  const double gm1 = gamma_ - 1;
  for (int i = 0; i < n_; ++i) {
    const double V = mesh_.volume[i];
    const double P = gm1 * (qe_[i] - 0.5 * dot(qp_[i], qp_[i]) / qm_[i]) / V;
    const bool ok = qm_[i] > 0 && P > 0 && std::isfinite(P) && std::isfinite(qm_[i] / V);
    if (!ok && !(lo_order_ && lo_cell_[i])) out.push_back(i);
  }
  return out;
}

// positivity=cells, first stage: the update of t^{n+1} failed (rho <= 0 or P <= 0) in some cells. The
// faces of those cells are taken at first order in the second pass only, on the mesh of t^{n+1} the
// step already built (repair_second_pass), up to kMaxRepairs rounds as further cells fail. The first
// pass, on the mesh of t^n, stays second order: neither mesh is rebuilt or kept, so a repair costs a
// few face fluxes where the full retry costs two tessellations (3D Sedov 32^3: 608 retried steps of
// 810, two thirds of the run). Returns false if the update still fails; advance() then retries the
// whole step with those cells first order in both passes, whose update is positive.
template <int Dim>
bool Voronoi<Dim>::repair_failed_update(const NumericalFailure& e) {
  if (set_.positivity != Positivity::cells || int(mesh_.volume.size()) != n_) return false;
  constexpr int kMaxRepairs = 3;
  std::string q = e.info().quantity;
  for (int round = 0; round < kMaxRepairs; ++round) {
    if (!(q == "density" || q == "pressure" || q == "nan" || q == "velocity")) return false;
    const std::vector<int> fresh = failing_cells();
    if (fresh.empty()) return false;
    if (!lo_order_) {
      lo_cell_.assign(n_, 0);
      lo_order_ = true;
    }
    first_order_cells_ += std::int64_t(fresh.size());
    ++pass2_repairs_;
    bool repaired = false;
    try {
      repair_second_pass(fresh);
      repaired = true;
    } catch (const NumericalFailure& again) {
      q = again.info().quantity;
    }
    if (repaired) {
      if (diffusion_) diffuse(dt_);  // as take_step does after its check
      return true;
    }
  }
  return false;
}

// Replaces, in the sums of both passes (dm_, dp_, de_, ds_), the second-pass flux of every face of the
// cells `fresh` (unless already first order) by its first-order flux (the states of t^n on both
// sides), applies the update again from the kept state of t^n to the cells these faces bound, and
// checks it. The second-pass flux removed is recomputed from the same inputs (the predicted states,
// the gradients, the mesh and face velocities of this step), so it is the one that was added; each
// face's change enters its two cells with opposite signs (conservation to round-off).
template <int Dim>
void Voronoi<Dim>::repair_second_pass(const std::vector<int>& fresh) {
  const Mesh& m = mesh_;
  for (int i : fresh) lo_cell_[i] = 2;  // 2: found failing now; 1: first order already
  std::vector<int> faces;
  for (int i : fresh)
    for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) faces.push_back(m.cell_faces[e] >> 1);
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  std::vector<int> touched;
  std::int64_t hlle = 0, recon = 0, hlle_old = 0, recon_old = 0;
  constexpr double w = 0.5;  // the second pass's weight
  for (int fi : faces) {
    const Face& f = m.faces[fi];
    if (lo_cell_[f.a] == 1 || lo_cell_[f.b] == 1) continue;  // first order in this pass already
    const FaceFlux was = face_flux(f, rho1_, v1_, P1_, true, false, hlle_old, recon_old);
    const FaceFlux now = face_flux(f, rho1_, v1_, P1_, true, true, hlle, recon);
    const double dm = w * (now.m - was.m), de = w * (now.e - was.e);
    const Vec3 dp = w * (now.p - was.p);
    dm_[f.a] -= dm;
    de_[f.a] -= de;
    dp_[f.a] = dp_[f.a] - dp;
    touched.push_back(f.a);
    const bool two = m.two_sided(f);
    if (two) {
      dm_[f.b] += dm;
      de_[f.b] += de;
      dp_[f.b] = dp_[f.b] + dp;
      touched.push_back(f.b);
    }
    if (scalar_) {
      // Upwind tracer flux with the concentrations of t^n, as face_fluxes.
      auto tracer = [&](double fmass) {
        const int up = fmass >= 0 ? f.a : f.b;
        return w * fmass * (keep_qs_[up] / keep_qm_[up]);
      };
      const double dc = tracer(now.m) - tracer(was.m);
      ds_[f.a] -= dc;
      if (two) ds_[f.b] += dc;
    }
  }
  for (int i : fresh) lo_cell_[i] = 1;
  hlle_fallbacks_ += hlle;
  recon_fallbacks_ += recon;
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  const double dt = dt_;
  for (int i : touched) {
    qm_[i] = keep_qm_[i] + dt * dm_[i];
    qp_[i] = keep_qp_[i] + dt * dp_[i];
    qe_[i] = keep_qe_[i] + dt * de_[i];
    if (scalar_) qs_[i] = keep_qs_[i] + dt * ds_[i];
  }
  primitives_and_check();
}

template <int Dim>
void Voronoi<Dim>::take_step(double t_stop, int order) {
  prepare_step(t_stop, order);
  const double dt = dt_;
  if (!(dt >= dt_floor_) && !dt_last_) fail(dt_limiting_cell(), "dt", dt);
  const bool second = order == 2;
  const bool moving = !set_.static_mesh;
  // Pass 1 on the mesh of t^n.
  for (int i = 0; i < n_; ++i) origin_[i] = mesh_.centroid[i];
  face_fluxes(rho_, v_, P_, second, second ? 0.5 : 1.0, true);
  if (gravity_) gravity_source(second ? 0.5 : 1.0, qm_, v_, true);
  if (moving) {
    const double t0 = cpu_seconds();
    for (int i = 0; i < n_; ++i) {
      origin_[i] = mesh_.centroid[i] - r_[i];  // the centroid's offset from the generator at t^n
      r_[i] = r_[i] + dt * w_[i];
      wrap(r_[i]);
    }
    sec_other_ += cpu_seconds() - t0;
    if constexpr (Dim <= 2) {
      // The t^n mesh goes to keep_mesh_ for a retry (advance); the build overwrites every field.
      if (!mesh_kept_) {
        std::swap(keep_mesh_, mesh_);
        mesh_kept_ = true;
      }
    }
    rebuild_mesh();
  }
  if (second) {
    // Pass 2 on the mesh of t^{n+1}: the states predicted at the new centroids (following the cells,
    // whose centroid velocity origin_ carries into predict()), extrapolated in space from there.
    // The centroid's velocity w_c is the generator's plus the change of the centroid's offset from
    // it: both offsets are within the cell, so no periodic image is involved (a bulk flow may carry
    // the generators more than half the box in one step: the Lagrangian time step only sees the
    // relative motion; square at 16^2 moves 0.74 of the box per step, and the nearest image of the
    // centroid's displacement emptied cells at the square's corners to 1% of their density).
    const double idt = 1.0 / dt;
    for (int i = 0; i < n_; ++i)
      origin_[i] = moving ? w_[i] + idt * ((mesh_.centroid[i] - r_[i]) - origin_[i]) : Vec3{0, 0, 0};
    if (set_.predict_frame == PredictFrame::cell) {
      predict(true);  // includes gravity's kick g dt
      for (int i = 0; i < n_; ++i) origin_[i] = mesh_.centroid[i];
    } else {
      // Lab frame: the t^n state extrapolated from where the centroid was, s^{n+1} - w_c dt.
      for (int i = 0; i < n_; ++i) origin_[i] = mesh_.centroid[i] - dt * origin_[i];
      predict(false);
    }
    face_fluxes(rho1_, v1_, P1_, true, 0.5, false);
    if (gravity_) {
      std::vector<double> m1(n_);
      for (int i = 0; i < n_; ++i) m1[i] = qm_[i] + dt * dm_[i];
      gravity_source(0.5, m1, v1_, false);
    }
  }
  for (int i = 0; i < n_; ++i) {
    qm_[i] += dt * dm_[i];
    qp_[i] = qp_[i] + dt * dp_[i];
    qe_[i] += dt * de_[i];
  }
  if (scalar_)
    for (int i = 0; i < n_; ++i) qs_[i] += dt * ds_[i];
  t_ = dt_last_ ? t_stop : t_ + dt;
  ++steps_;
  updates_ += n_;
  final_check_ = second;
  primitives_and_check();
  final_check_ = false;
  if (diffusion_) diffuse(dt);
}

}  // namespace
}  // namespace hb::voronoi
