// The step with individual time steps (timestep=individual) on the integer timeline of
// solvers/common/time_bins.hpp: AREPO's local time stepping (Springel 2010, MNRAS 401, 791, §7: each
// face's flux integrated over the smaller of its two cells' steps, conservatively) with the two-pass
// Runge-Kutta step of Pakmor et al. (2016, MNRAS 455, 1134, §2.2) split over the ticks.
//
// Every generator drifts with the velocity w its cell took at the start of its step; at each tick (a
// time some cell's step ends) the mesh of the drifted generators is built, and only the faces with an
// active side (a cell whose step ends and starts at this tick) and the active cells' volumes and
// centroids are read from it. A face (a, b) is integrated in segments [t_s, t_e]: t_s a tick where a or
// b starts a step, t_e the earlier of the two steps' ends. The segment's flux is the Runge-Kutta mean
//   dt_seg / 2 (A F)(t_s) + dt_seg / 2 (A F)(t_e),
// each half on the mesh of its own tick: the first with the states at t_s (an active cell's own, an
// inactive neighbour's predicted), the second with both states predicted from the starts of their steps
// to t_e (Heun's W' = W^n + dt dW/dt, moving_mesh_step.hpp), extrapolated in space from the centroids
// with the gradients of the steps' starts. A tick therefore evaluates each face with an active side
// twice on one mesh: the half that ends a segment, then the half that opens the next, as the global
// step reuses M^{n+1} for its second pass and the next step's first. Each half enters both cells'
// accumulators with opposite signs (one sign on a wall's mirror image) and a cell takes its accumulator
// when its step ends: mass, momentum and energy are conserved to round-off whatever the bins. A cell
// woken by the limiter ends early; the first halves its pairs with inactive cells already integrated
// to the old end stay (a segment counted partly twice, as in the meshless solvers and SWIFT): still
// conservative, and confined to the cells ahead of a steepening front.
//
// An inactive cell is seen at the tick through its step's start: its primitives predicted to now, its
// centroid the start's offset from its drifted generator, its gradients and limiter bounds those of the
// start. Bins: the largest power-of-two step not above the cell's Courant limits (prepare_step's, per
// cell), no larger than 4 times any face neighbour's (Saitoh & Makino 2009); a neighbour whose step is
// more than 4 times an active cell's new one is woken (Durier & Dalla Vecchia 2012, time_bins.hpp).
// A run whose cells all share one bin takes the global scheme's step with dt = (t_end - t_begin) / 2^k.
//
// Deterministic: fluxes are pure functions of the face and are summed in face order by one thread, and
// everything a tick reads is in the checkpoint (the mesh is rebuilt from the generators), so a restart
// is bit-identical and the thread count does not change the result.
// Part of the one translation unit moving_mesh.cpp, which includes it once, in its order.
#pragma once
#include "solvers/voronoi/moving_mesh_class.hpp"

namespace hb::voronoi {
namespace {

// The cells a tick reads (the active ones and their face neighbours, in index order) and the faces
// with an active side (for a wall's mirror image, the cell that owns the face).
template <int Dim>
void Voronoi<Dim>::mark_involved() {
  const Mesh& m = mesh_;
  is_involved_.assign(std::size_t(n_), 0);
  for (const std::uint32_t i : active_) {
    is_involved_[i] = 1;
    for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) {
      const Face& f = m.faces[m.cell_faces[e] >> 1];
      is_involved_[(m.cell_faces[e] & 1) ? f.a : f.b] = 1;
    }
  }
  involved_.clear();
  for (int i = 0; i < n_; ++i)
    if (is_involved_[i]) involved_.push_back(std::uint32_t(i));
  tick_faces_.clear();
  const int nf = int(m.faces.size());
  for (int fi = 0; fi < nf; ++fi) {
    const Face& f = m.faces[fi];
    if (is_active_[f.a] || (m.two_sided(f) && is_active_[f.b])) tick_faces_.push_back(fi);
  }
  // The centroids the tick reads: an active cell's from the mesh, an inactive one's carried with its
  // generator from the start of its step.
  for (const std::uint32_t i : involved_) origin_[i] = is_active_[i] ? mesh_.centroid[i] : r_[i] + offS_[i];
}

// The involved cells' states predicted from the starts of their steps to now (rho1_, v1_, P1_), in the
// frame of the centroid's motion: the generator's velocity plus, for a cell whose step ends now, the
// change of the centroid's offset over the step (as the global step's pass 2).
template <int Dim>
void Voronoi<Dim>::predict_involved(Tick now) {
  std::int64_t fixes = 0;
  const int ni = int(involved_.size());
#pragma omp parallel for schedule(static) reduction(+ : fixes)
  for (int k = 0; k < ni; ++k) {
    const int i = int(involved_[k]);
    const double dt = tl_.span(bins_.begin(i), now);
    Vec3 wc = w_[i];
    if (is_active_[i] && dt > 0) wc = wc + (1.0 / dt) * ((mesh_.centroid[i] - r_[i]) - offS_[i]);
    if (!predict_cell(i, dt, rhoS_[i], vS_[i], PS_[i], vS_[i] - wc, rho1_[i], v1_[i], P1_[i])) ++fixes;
  }
  predictor_fallbacks_ += fixes;
}

// The segment of face f that ends now (closing) or starts now: from the later of the two cells' step
// starts, to the earlier of their ends; a wall's mirror face follows its own cell's step.
template <int Dim>
Tick Voronoi<Dim>::segment_start(const Face& f, bool two) const {
  return two ? std::max(bins_.begin(f.a), bins_.begin(f.b)) : bins_.begin(f.a);
}
template <int Dim>
Tick Voronoi<Dim>::segment_end(const Face& f, bool two) const {
  return two ? std::min(bins_.end(f.a), bins_.end(f.b)) : bins_.end(f.a);
}

// A face's integrated flux (from a to b) into both cells' accumulators, with opposite signs; a wall's
// mirror face into its own cell only.
template <int Dim>
void Voronoi<Dim>::accumulate(const Face& f, bool two, double dm, const Vec3& dp, double de) {
  am_[f.a] -= dm;
  ae_[f.a] -= de;
  ap_[f.a] = ap_[f.a] - dp;
  if (two) {
    am_[f.b] += dm;
    ae_[f.b] += de;
    ap_[f.b] = ap_[f.b] + dp;
  }
}

// The scalar (effects.hpp) with individual steps: the tracer mass moves with the face's integrated mass,
// upwind as the global step's (moving_mesh_fluxes.hpp): c = q_c / m of the cell the mass leaves, which
// stays that of the start of its step until the step closes (both change only then), so both halves of
// a segment read the concentration of the start of the donor's step.
template <int Dim>
double Voronoi<Dim>::tracer_flux(const Face& f, double dm) const {
  const int up = dm >= 0 ? f.a : f.b;
  return dm * (qs_[up] / qm_[up]);
}

// One Runge-Kutta half of every face with an active side, into the accumulators. closing: the halves
// that end the segments ending now (states predicted to now); else the halves that open the segments
// starting now (the active cells' states of now, after open_steps has placed their new steps).
template <int Dim>
void Voronoi<Dim>::half_fluxes(Tick now, bool closing) {
  const double t0 = cpu_seconds();
  const Mesh& m = mesh_;
  const std::vector<double>& rho = closing ? rho1_ : rho_;
  const std::vector<Vec3>& vel = closing ? v1_ : v_;
  const std::vector<double>& P = closing ? P1_ : P_;
  const double half = set_.order == 2 ? 0.5 : 1.0;
  const int nf = int(tick_faces_.size());
  constexpr int kBlock = 4096;
  fm_.resize(std::min(nf, kBlock));
  fe_.resize(fm_.size());
  fp_.resize(fm_.size());
  if (diffusion_) {
    fdp_.resize(fm_.size());
    fde_.resize(fm_.size());
  }
  std::int64_t hlle = 0, recon = 0;
  double t_diff = 0;
  for (int f0 = 0; f0 < nf; f0 += kBlock) {
    const int f1 = std::min(nf, f0 + kBlock);
#pragma omp parallel for schedule(static) reduction(+ : hlle, recon)
    for (int k = f0; k < f1; ++k) {
      const FaceFlux F = face_flux(m.faces[tick_faces_[k]], rho, vel, P, set_.order == 2, false, hlle, recon);
      fm_[k - f0] = F.m;
      fp_[k - f0] = F.p;
      fe_[k - f0] = F.e;
    }
    if (diffusion_) {
      // viscosity and conduction: the face's Navier-Stokes flux (moving_mesh_effects.hpp) with the same
      // states, the centroids of the tick and the gradients of the steps' starts, in the same halves
      const double td = cpu_seconds();
#pragma omp parallel for schedule(static)
      for (int k = f0; k < f1; ++k)
        diffusive_flux(m.faces[tick_faces_[k]], rho, vel, P, origin_, fdp_[k - f0], fde_[k - f0]);
      t_diff += cpu_seconds() - td;
    }
    for (int k = f0; k < f1; ++k) {
      const Face& f = m.faces[tick_faces_[k]];
      const bool two = m.two_sided(f);
      const double w = half * (closing ? tl_.span(segment_start(f, two), now) : tl_.span(now, segment_end(f, two)));
      accumulate(f, two, w * fm_[k - f0], w * fp_[k - f0], w * fe_[k - f0]);
      if (scalar_) {
        const double dc = tracer_flux(f, w * fm_[k - f0]);
        as_[f.a] -= dc;
        if (two) as_[f.b] += dc;
      }
      // the diffusive flux enters a (accumulate takes the flux from a to b)
      if (diffusion_) accumulate(f, two, 0.0, -w * fdp_[k - f0], -w * fde_[k - f0]);
    }
  }
  sec_diffusion_ += t_diff;
  sec_flux_ -= t_diff;  // counted apart (the phase's clock below includes it)
  hlle_fallbacks_ += hlle;
  recon_fallbacks_ += recon;
  sec_flux_ += cpu_seconds() - t0;
}

// The step the motion of the generators across face entry e of cell i allows cell c (i or the
// neighbour): cfl R_c over the speed at which the two generators close in on or move away from each
// other.
template <int Dim>
double Voronoi<Dim>::sweep_dt(int i, int e, int c) const {
  const Mesh& m = mesh_;
  const auto [j, im, nrm] = across(m, e);
  // closing in or moving apart: either changes the faces between them within the step (a gap opening
  // into vacuum, as at the periodic seams of noh_2d, otherwise leaves a cell integrating its step's
  // fluxes over faces that no longer exist)
  const double relative = std::abs(dot(im.rotate(w_[j]) - w_[i], nrm));
  // An inactive cell's volume is that of the start of its step (a local mesh has no other).
  const double V = is_active_[c] ? m.volume[c] : volS_[c];
  return relative > 0 ? set_.cfl * cell_radius<Dim>(V) / relative : std::numeric_limits<double>::infinity();
}

// The starts of the active cells' steps: gradients, Courant limits and mesh velocities, bins with the
// limiter and the wake-up, the half-step kick over each cell's own step, the start states, and the
// first halves of the new segments.
template <int Dim>
void Voronoi<Dim>::open_steps(Tick now, bool interval_start) {
  const int order = set_.order;
  if (order == 2) gradients(&active_, origin_);
  const double t0 = cpu_seconds();
  const Mesh& m = mesh_;
  OpenFrame fr;
  fr.open = !set_.static_mesh && open_wall_frame(fr.u_lo, fr.u_du);
  const int na = int(active_.size());
  std::vector<int>& bin = newbin_;
  bin.resize(std::size_t(n_));
  std::int64_t reg = 0;
  int bad = -1;
  std::vector<double>& dtl = dt_limit_;
  dtl.resize(std::size_t(n_));
#pragma omp parallel for schedule(static) reduction(+ : reg)
  for (int k = 0; k < na; ++k) {
    const int i = int(active_[k]);
    const double dt0 = signal_dt(i);
    dtl[i] = std::min(dt0, mesh_velocity(i, order, dt0, fr, w_[i], reg));
  }
  regularised_ += reg;
  // The mesh's own Courant condition: within a step no neighbour's generator closes in on (or moves
  // away from) a cell's by more than cfl times its radius (a hot cell's regularisation drift crosses a cold neighbour
  // whose state is held at the start of a long step; sedov 16^3 failed with a negative pressure without it).
#pragma omp parallel for schedule(static) reduction(max : bad)
  for (int k = 0; k < na; ++k) {
    const int i = int(active_[k]);
    for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) dtl[i] = std::min(dtl[i], sweep_dt(i, e, i));
    // explicit diffusion: the global step's C dx^2 / D (prepare_step) at the cell's own diameter
    if (diffusion_) dtl[i] = std::min(dtl[i], diffusion_dt(fx_, 2 * cell_radius<Dim>(m.volume[i]), Dim));
    if (set_.mixed_bins > 0) {  // test device: the k-th of mixed_bins + 1 slabs along x divides its limit by 2^k
      const double f = (set_.mixed_bins + 1) * (r_[i][0] - scene_.box.lo[0]) / scene_.box.length(0);
      dtl[i] = std::ldexp(dtl[i], -std::clamp(int(std::floor(f)), 0, set_.mixed_bins));
    }
    const int b = dtl[i] >= dt_floor_ ? tl_.bin_for(dtl[i]) : -1;
    if (b < 0) bad = std::max(bad, i);
    bin[i] = b < 0 ? 0 : TimeLine::aligned_bin(now, b);
  }
  if (bad >= 0) fail(bad, "dt", dtl[bad]);
  auto other = [&](int i, int e) {
    const Face& f = m.faces[m.cell_faces[e] >> 1];
    return (m.cell_faces[e] & 1) ? f.a : f.b;
  };
  // The limiter over the faces until no bin changes (an active neighbour's new bin, an inactive one's
  // current bin).
  for (bool changed = set_.timestep_limiter; changed;) {
    changed = false;
    for (const std::uint32_t i : active_)
      for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) {
        const int j = other(int(i), e);
        const int bj = is_active_[j] ? bin[j] : bins_.bin(j);
        if (bin[i] < bj - TimeLine::kLimiterBins) {
          bin[i] = TimeLine::aligned_bin(now, bj - TimeLine::kLimiterBins);
          changed = true;
        }
      }
  }
  for (const std::uint32_t i : active_) bins_.start_step(i, now, bin[i]);
  if (!interval_start) {
    std::vector<std::pair<int, int>> need;
    for (const std::uint32_t i : active_) {
      const int bi = set_.timestep_limiter ? bins_.bin(i) - TimeLine::kLimiterBins : 0;
      for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) {
        const int j = other(int(i), e);
        if (is_active_[j]) continue;
        int bj = bi;  // the limiter's bin, or finer where i's generator sweeps j's cell (sweep_dt)
        const double dtj = sweep_dt(int(i), e, j);
        if (dtj < tl_.span(now, bins_.end(j))) {
          const int b = tl_.bin_for(dtj);
          if (b < 0) fail(j, "dt", dtj);
          bj = std::max(bj, b);
        }
        if (bins_.bin(j) < bj) need.push_back({j, bj});
      }
    }
    std::sort(need.begin(), need.end());
    for (std::size_t q = 0; q < need.size(); ++q) {
      if (q + 1 < need.size() && need[q + 1].first == need[q].first) continue;  // the largest bin j needs
      if (bins_.wake(std::size_t(need[q].first), now, need[q].second)) ++woken_;
    }
  }
  const bool moving = !set_.static_mesh;
  for (const std::uint32_t i : active_) {
    if (moving) w_[i] = kicked(int(i), order, tl_.span(now, bins_.end(i)), w_[i]);
    rhoS_[i] = rho_[i];
    vS_[i] = v_[i];
    PS_[i] = P_[i];
    offS_[i] = m.centroid[i] - r_[i];
    volS_[i] = m.volume[i];
  }
  sec_other_ += cpu_seconds() - t0;
  half_fluxes(now, false);
}

template <int Dim>
double Voronoi<Dim>::advance_individual(double t_stop) {
  if (!tl_.started() || tl_.at_end()) {
    // A new interval: every cell starts a step at its tick 0, on the mesh of now; bounded by the
    // cells' signal steps (their Courant limits are at most those, time_bins.hpp interval_end).
    double dt_min = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n_; ++i) dt_min = std::min(dt_min, signal_dt(i));
    tl_.start(t_, TimeLine::interval_end(t_, t_stop, dt_min));
    const std::size_t n = std::size_t(n_);
    bins_.resize(n);
    for (auto* a : {&rhoS_, &PS_, &volS_, &am_, &ae_}) a->assign(n, 0.0);
    for (auto* a : {&vS_, &offS_, &ap_}) a->assign(n, Vec3{0, 0, 0});
    if (scalar_) as_.assign(n, 0.0);
    active_.resize(n);
    for (std::size_t i = 0; i < n; ++i) active_[i] = std::uint32_t(i);
    is_active_.assign(n, 1);
    mark_involved();
    open_steps(0, true);
    updates_ += n_;
    active_updates_ += n_;
  } else if (t_stop < tl_.t_end()) {  // a later stop is fine: the interval ends short of it
    throw std::logic_error("voronoi: the next output moved before the end of the time-bin interval");
  }
  const Tick now0 = tl_.now(), now = bins_.next_tick();
  const double span = tl_.span(now0, now);
  tl_.set_now(now);
  t_ = tl_.time(now);
  bins_.active_set(now, active_);
  is_active_.assign(std::size_t(n_), 0);
  for (const std::uint32_t i : active_) is_active_[i] = 1;
  if (!set_.static_mesh) {
    const double c0 = cpu_seconds();
    for (int i = 0; i < n_; ++i) {
      r_[i] = r_[i] + span * w_[i];
      wrap(r_[i]);
    }
    sec_other_ += cpu_seconds() - c0;
    // The mesh of the active cells only (its faces are the whole mesh's, bit for bit); with more than
    // half the cells active the whole mesh costs less.
    const double t1 = cpu_seconds();
    if (set_.local_mesh && 2 * active_.size() < std::size_t(n_))
      tess_->build_local(r_, is_active_, mesh_);
    else
      tess_->build(r_, mesh_);
    sec_tess_ += cpu_seconds() - t1;
  }
  mark_involved();
  predict_involved(now);
  if (set_.order == 2) {
    half_fluxes(now, true);
    repair_closing(now);
  }
  close_steps(now);
  const bool last = now == TimeLine::kTicks;
  if (!last) {
    open_steps(now, false);
    updates_ += std::int64_t(active_.size());
    active_updates_ += std::int64_t(active_.size());
  }
  ++steps_;
  if (last) ++sync_points_;
  dt_ = last ? span : tl_.span(now, bins_.next_tick());
  return t_;
}

}  // namespace
}  // namespace hb::voronoi
