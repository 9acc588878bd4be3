// The density pass (gather): smoothing lengths, the kernel sums, div v and curl v; and the symmetric neighbour lists
// (geometry). Part of the one translation unit sph_solver.cpp, which includes it once, in its order: the rooms of a
// solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/common/thread_part.hpp"
#include "solvers/sph/sph_class.hpp"

namespace hb::sph {
namespace {

// ------------------------------------------------------------------------------------------------ density

template <int Dim>
void Sph<Dim>::image_part(Part& p, std::uint8_t code) const {
  const ImageTransform& t = xf_[code];
  if (!t.mirror) return;
  if (t.inflow) {
    for (int a = 0; a < Dim; ++a) p.v[a] = t.inflow_state.v[a];
    return;
  }
  for (int a = 0; a < Dim; ++a) p.v[a] *= t.sv[a];
}

// Per particle: H_i (Newton/bisection on one gather query, repeated with a larger radius if needed),
// the kernel sums and their H-derivatives, div v, |curl v|, and the gather list {j' : r < H_i}.
// With `subset` (individual time steps: the active particles, sph_bins.hpp), only those particles'
// entries of w are computed, w.goff holds their gather lengths by position in the subset, and the
// symmetric lists are left to the caller; the others' entries of w stay as they are (predicted).
template <int Dim>
void Sph<Dim>::density(const std::vector<Vec3>& pos, const std::vector<Vec3>& vel, const std::vector<double>& s,
                       std::vector<double>& H, Workspace& w, const std::vector<std::uint32_t>* subset) const {
  const std::size_t n = pos.size(), count = subset ? subset->size() : n;
  build_search_grid(w.grid, pos, H);
  w.pk.resize(n);
  w.divv.resize(n);
  w.curl.resize(n);
  w.goff.assign(count + 1, 0);
  const int nth = count < (subset ? kParallelMinActive : kParallelMin) ? 1 : omp_get_max_threads();
  if (int(w.parts.size()) < nth) w.parts.resize(nth);
  const Kernel kernel = kernel_;
  const double gm1 = gamma_ - 1;
  const bool ps = psph();
  // weight x_j of particle j (H13): (gamma-1) m u (psph) or m (tsph); images carry their own u
  auto weight = [&](std::uint32_t j, std::uint8_t code) {
    if (!ps) return m_[j];
    const ImageTransform& t = xf_[code];
    if (t.inflow) return gm1 * m_[j] * t.inflow_state.P / (gm1 * t.inflow_state.rho);
    return gm1 * m_[j] * s[j];
  };
#pragma omp parallel num_threads(nth)
  {
    struct Cand {
      Vec3 d;
      NeighbourEntry e;
    };
    std::vector<Cand> cand;
    std::vector<double> rs;
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::size_t ib = count * t / nt, ie = count * (t + 1) / nt;
    ThreadPart<NeighbourEntry> part(w.parts[t]);  // not appended through the shared array (thread_part.hpp)
    std::vector<NeighbourEntry>& out = part.get();
    const std::size_t last = out.size();  // cleared before growing, which would copy the last entries
    out.clear();
    if (out.capacity() < last + last / 16) out.reserve(last + last / 8);
    for (std::size_t slot = ib; slot < ie; ++slot) {
      const std::size_t i = subset ? (*subset)[slot] : slot;
      const Vec3 xi = pos[i];
      double R = std::min(H_cap_, kSearchSlack * H[i]);
      SmoothingLengthResult res;
      for (;;) {
        cand.clear();
        rs.clear();
        const double R2 = R * R;
        w.grid.gather(xi, R, [&](std::uint32_t j, std::uint8_t code) {
          const Vec3 d = dom_.displacement(xi, pos[j], code);
          const double r2 = dot(d, d);
          if (r2 < R2) {
            cand.push_back({d, pack_neighbour(j, code)});
            rs.push_back(std::sqrt(r2));
          }
        });
        res = solve_smoothing_length(kernel, rs.data(), rs.size(), n_target_, std::min(H[i], R), R, set_.h_tolerance,
                                     100, false);
        if (res.beyond_radius && R < H_cap_) {
          R = std::min(H_cap_, 1.6 * R);
          continue;
        }
        break;
      }
      const double Hi = res.H, ih = 1 / Hi;
      // sums of f(q) and of d f/dH terms: W = norm f, dW/dH = -(norm/H)(d f + q f')
      double sn = 0, dsn = 0, srho = 0, dsrho = 0, sy = 0, dsy = 0, sdiv = 0;
      std::array<double, 3> scurl{0, 0, 0};
      const Vec3 vi = vel[i];
      const std::size_t start = out.size();
      for (std::size_t k = 0; k < cand.size(); ++k) {
        const double q = rs[k] * ih;
        if (q >= 1) continue;
        const std::uint32_t j = neighbour_index(cand[k].e);
        const std::uint8_t code = neighbour_image(cand[k].e);
        const double f = kernel.f(q), fp = kernel.df(q);
        const double g = Dim * f + q * fp;
        const double xj = weight(j, code);
        sn += f;
        dsn += g;
        srho += m_[j] * f;
        dsrho += m_[j] * g;
        sy += xj * f;
        dsy += xj * g;
        if (rs[k] > 0) {
          // Monaghan (1992) eqs. 3.4-3.5 (with rho_i applied below): sum_j m_j (v_j - v_i) . x_ij W'/r
          Vec3 vj = vel[j];
          const ImageTransform& tf = xf_[code];
          if (tf.inflow)
            for (int a = 0; a < Dim; ++a) vj[a] = tf.inflow_state.v[a];
          else if (tf.mirror)
            for (int a = 0; a < Dim; ++a) vj[a] *= tf.sv[a];
          const Vec3& d = cand[k].d;
          const double wr = -fp / rs[k];  // -f'(q)/r (times norm/H below)
          double dv[3] = {0, 0, 0};
          for (int a = 0; a < Dim; ++a) dv[a] = vj[a] - vi[a];
          double vdd = 0;
          for (int a = 0; a < Dim; ++a) vdd += dv[a] * d[a];
          sdiv += m_[j] * vdd * wr;
          if constexpr (Dim == 2) {
            scurl[2] += m_[j] * (dv[0] * d[1] - dv[1] * d[0]) * wr;
          } else if constexpr (Dim == 3) {
            scurl[0] += m_[j] * (dv[1] * d[2] - dv[2] * d[1]) * wr;
            scurl[1] += m_[j] * (dv[2] * d[0] - dv[0] * d[2]) * wr;
            scurl[2] += m_[j] * (dv[0] * d[1] - dv[1] * d[0]) * wr;
          }
        }
        if (!(j == i && code == 0)) out.push_back(cand[k].e);
      }
      std::sort(out.begin() + std::ptrdiff_t(start), out.end());
      w.goff[slot + 1] = std::uint32_t(out.size() - start);
      const double nrm = kernel.norm(Hi), dn = -nrm * ih;
      // Dehnen & Aly (2012) eq. 18: remove eps times the self contribution (W(0) = norm f(0))
      const double f0 = kernel.f(0.0), eps = da_eps_;
      double n_i = nrm * (sn - eps * f0), dn_i = dn * (dsn - eps * Dim * f0);
      double rho = nrm * (srho - eps * m_[i] * f0);
      const double xi_w = weight(std::uint32_t(i), 0);
      double y = nrm * (sy - eps * xi_w * f0), dy = dn * (dsy - eps * Dim * xi_w * f0);
      if (!ps) {
        y = rho;
        dy = dn * (dsrho - eps * Dim * m_[i] * f0);
      }
      const double hd = Hi / (Dim * n_i);
      Part& p = w.pk[i];
      p.v = vi;
      p.m = m_[i];
      p.H = Hi;
      p.xw = xi_w;
      p.y = y;
      p.corr = hd * dy / (1 + hd * dn_i);
      p.rho = rho;
      p.P = ps ? y : s[i] * std::pow(rho, gamma_);
      p.u = u_from(s[i], rho);
      // psph: the particle's own sound speed sqrt(gamma (gamma-1) u) (H13 §2.2); tsph: sqrt(gamma P / rho)
      p.c = ps ? std::sqrt(gamma_ * gm1 * std::max(s[i], 0.0)) : std::sqrt(gamma_ * std::max(p.P, 0.0) / rho);
      const double k = nrm * ih / rho;  // W' = norm/H f'
      w.divv[i] = sdiv * k;
      w.curl[i] = std::sqrt(scurl[0] * scurl[0] + scurl[1] * scurl[1] + scurl[2] * scurl[2]) * k;
      H[i] = Hi;
    }
  }
  if (!subset) build_lists(nth, w);
}

// Symmetric lists {j' : |x_j' - x_i| < max(H_i, H_j)} (solvers/common/pair_lists.hpp).
template <int Dim>
void Sph<Dim>::build_lists(int nth, Workspace& w) const {
  w.lists.build(nth, w.parts, w.goff, w.goff.size() - 1 >= kParallelMin);
}

}  // namespace
}  // namespace hb::sph
