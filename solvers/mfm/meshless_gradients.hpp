// Reconstruction: primitives, images of particles at walls, least-squares gradients (Hopkins 2015 eq. 27) with slope
// limiting, the half-step prediction. Part of the one translation unit meshless.cpp, which includes it once, in its
// order: the rooms of a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

// ------------------------------------------------------------------------------------------------ primitives

// Particle i's primitives (rho = m / V, v = p / m, P from E - KE) and sound speed into `pk`.
template <int Dim>
void Meshless<Dim>::primitive_of(std::size_t i, double vol, Pack& pk) const {
  Prim& q = pk.w;
  const double rho = m_[i] / vol;
  q[0] = rho;
  double v2 = 0;
  for (int a = 0; a < Dim; ++a) {
    q[1 + a] = p_[i][a] / m_[i];
    v2 += q[1 + a] * q[1 + a];
  }
  q[NQ - 1] = (gamma_ - 1) * rho * (E_[i] / m_[i] - 0.5 * v2);
  pk.c = std::sqrt(gamma_ * std::max(q[NQ - 1], 0.0) / rho);
}

template <int Dim>
void Meshless<Dim>::primitives(Workspace& w) const {
  const std::size_t n = x_.size();
  w.pk.resize(n);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) primitive_of(i, w.vol[i], w.pk[i]);
}

template <int Dim>
void Meshless<Dim>::image_state(std::uint32_t j, std::uint8_t code, const Workspace& w, Prim& q) const {
  q = w.pk[j].w;
  const ImageTransform& t = xf_[code];
  if (!t.mirror) return;
  if (t.inflow) {
    q[0] = t.inflow_state.rho;
    for (int a = 0; a < Dim; ++a) q[1 + a] = t.inflow_state.v[a];
    q[NQ - 1] = t.inflow_state.P;
    return;
  }
  for (int a = 0; a < Dim; ++a) q[1 + a] *= t.sv[a];
}

// Least-squares gradients (H15 eq. 12) and the per-particle limiter; divergence and the largest
// relative speed for the entropy switch.
template <int Dim>
void Meshless<Dim>::gradients(const std::vector<Vec3>& pos, const std::vector<double>& H, Workspace& w,
                              const std::vector<std::uint32_t>* subset, const std::uint32_t* sub_begin,
                              const std::uint32_t* sub_end, const NeighbourEntry* sub_nb) const {
  const std::size_t n = pos.size(), count = subset ? subset->size() : n;

  w.divv.resize(n);
  w.vrel2.resize(n);
  const bool limit = set_.limiter != SlopeLimiter::none;
  const Kernel kernel = kernel_;
#pragma omp parallel for schedule(dynamic, 256) if (count >= (subset ? kParallelMinActive : kParallelMin))
  for (std::size_t slot = 0; slot < count; ++slot) {
    const std::size_t i = subset ? (*subset)[slot] : slot;
    const std::uint32_t kb = subset ? sub_begin[slot] : w.lists.off[i], ke = subset ? sub_end[slot] : w.lists.off[i + 1];
    const NeighbourEntry* nb = subset ? sub_nb : w.lists.nb.data();
    const Prim& qi = w.pk[i].w;
    const double hi = H[i], h2 = hi * hi, inv_h = 1 / hi, norm = kernel.norm(hi) / w.omega[i];
    const Mat<Dim>& B = w.pk[i].B;
    Grad g{};
    Prim qmax = qi, qmin = qi;
    double vrel2 = 0;
    for (std::uint32_t k = kb; k < ke; ++k) {
      const std::uint32_t j = neighbour_index(nb[k]);
      const std::uint8_t code = neighbour_image(nb[k]);
      const Pack& pj = w.pk[j];
      const Vec3 d = dom_.displacement(pos[i], pos[j], code);
      double r2 = 0;
      for (int a = 0; a < Dim; ++a) r2 += d[a] * d[a];
      if (r2 >= h2) continue;
      const double wk = norm * kernel.f(std::sqrt(r2) * inv_h);
      std::array<double, Dim> s;
      for (int a = 0; a < Dim; ++a) {
        double t = 0;
        for (int b = 0; b < Dim; ++b) t += B[a * Dim + b] * d[b];
        s[a] = t * wk;
      }
      Prim qm;
      if (xf_[code].mirror) image_state(j, code, w, qm);
      const Prim& qj = xf_[code].mirror ? qm : pj.w;
      double dv2 = 0;
      for (int q = 0; q < NQ; ++q) {
        const double diff = qj[q] - qi[q];
        for (int a = 0; a < Dim; ++a) g[q * Dim + a] += diff * s[a];
        qmax[q] = std::max(qmax[q], qj[q]);
        qmin[q] = std::min(qmin[q], qj[q]);
        if (q >= 1 && q <= Dim) dv2 += diff * diff;
      }
      vrel2 = std::max(vrel2, dv2);
    }
    // divergence from the unlimited gradient (the limiter zeroes slopes at extrema, e.g. just ahead of a
    // shock, where the entropy switch must see the compression)
    double div = 0;
    for (int a = 0; a < Dim; ++a) div += g[(1 + a) * Dim + a];
    // smooth: density and pressure vary by less than kSmoothRatio over the kernel; elsewhere (shocks,
    // contacts) the limiters allow no overshoot
    const bool smooth = qmax[0] < kSmoothRatio * qmin[0] && qmax[NQ - 1] < kSmoothRatio * qmin[NQ - 1];
    w.pk[i].smooth = smooth;
    if (limit) {
      // a_lim = 1/4 for well-conditioned particles, growing to 1/2 (GIZMO)
      const double c = w.cond[i];
      const double alim = c <= 100 ? 0.25 : std::min(0.5, 0.25 + 0.25 * (c - 100) / 100);
      const double reach = alim * hi;
      for (int q = 0; q < NQ; ++q) {
        double gn = 0;
        for (int a = 0; a < Dim; ++a) gn += g[q * Dim + a] * g[q * Dim + a];
        const double f = gradient_limiter(std::sqrt(gn), qmax[q] - qi[q], qi[q] - qmin[q], reach, smooth ? kStol : 0.0);
        for (int a = 0; a < Dim; ++a) g[q * Dim + a] *= f;
      }
    }
    w.pk[i].g = g;
    w.divv[i] = div;
    w.vrel2[i] = vrel2;
  }
}

// MUSCL-Hancock half-step prediction of the centre values in the particle frame (the density is
// already time-centred by the half-step geometry): v -= dt/2 grad P / rho, u *= exp(-(gamma-1) dt/2 div v).
template <int Dim>
void Meshless<Dim>::predict(double dt, Workspace& w) const {
  const std::size_t n = w.pk.size();
  const double h = 0.5 * dt;
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    Prim& q = w.pk[i].w;
    const Grad& g = w.pk[i].g;
    const double rho = q[0];
    double div = 0;  // of the limited gradient, consistent with the reconstruction
    for (int a = 0; a < Dim; ++a) {
      q[1 + a] -= h * g[(NQ - 1) * Dim + a] / rho;
      div += g[(1 + a) * Dim + a];
    }
    q[NQ - 1] *= std::exp(-(gamma_ - 1) * h * div);
    w.pk[i].c = sound(q);
  }
  if (gravity_)
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < Dim; ++a) w.pk[i].w[1 + a] += h * gravity_->g[a];
}

}  // namespace
}  // namespace hb::mfm
