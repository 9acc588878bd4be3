// Geometry: the support H_i, the volume partition and effective faces (Hopkins 2015 eqs. 7-18), and the symmetric
// neighbour lists. Part of the one translation unit meshless.cpp, which includes it once, in its order: the rooms of a
// solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/common/thread_part.hpp"
#include "solvers/mfm/meshless_class.hpp"

namespace hb::mfm {
namespace {

// ------------------------------------------------------------------------------------------------ geometry

// Per particle: the support H_i (Newton/bisection on the candidates of one gather query, repeated
// with a larger radius if needed), omega_i, V_i, E_i and B_i, and the gather list {j' : r < H_i}.
// The symmetric lists {j' : r < max(H_i, H_j)} are then the union of each gather list with its
// transpose, which saves a second tree query.
template <int Dim>
void Meshless<Dim>::compute_geometry(const std::vector<Vec3>& pos, std::vector<double>& H, Workspace& w,
                                     const std::vector<std::uint32_t>* subset) const {
  const std::size_t n = pos.size(), count = subset ? subset->size() : n;
  build_search_grid(w.grid, pos, H);
  w.omega.resize(n);
  w.vol.resize(n);
  w.cond.resize(n);
  w.pk.resize(n);
  std::vector<std::uint32_t>& gcount = w.goff;
  gcount.assign(count + 1, 0);
  const int nth = count < (subset ? kParallelMinActive : kParallelMin) ? 1 : omp_get_max_threads();
  std::vector<std::vector<NeighbourEntry>>& parts = w.parts;
  if (int(parts.size()) < nth) parts.resize(nth);
  std::int64_t ill = 0;
  const Kernel kernel = kernel_;
  const double w0 = kernel.f(0.0);
#pragma omp parallel num_threads(nth) reduction(+ : ill)
  {
    struct Cand {
      Vec3 d;
      double r2;
      NeighbourEntry e;
    };
    std::vector<Cand> cand;  // the first nc are this query's candidates (the vector only grows)
    std::size_t nc = 0;
    std::vector<double> rs;            // their distances
    std::vector<NeighbourEntry> kept;  // the gather list before sorting
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::size_t ib = count * t / nt, ie = count * (t + 1) / nt;
    ThreadPart<NeighbourEntry> part(parts[t]);  // not appended through the shared array (thread_part.hpp)
    std::vector<NeighbourEntry>& out = part.get();
    // room for this step's entries with headroom (their number hardly changes between steps), made
    // once the last step's are cleared: growing before would copy them
    const std::size_t last = out.size();
    out.clear();
    if (out.capacity() < last + last / 16) out.reserve(last + last / 8);
    if (out.capacity() == 0) out.reserve(std::size_t(double(ie - ib) * n_target_));  // first geometry
    for (std::size_t slot = ib; slot < ie; ++slot) {
      const std::size_t i = subset ? (*subset)[slot] : slot;
      const Vec3 xi = pos[i];
      double target = n_target_;
      double R = std::min(H_cap_, kSearchSlack * H[i]);
      double Hn = H[i], omega = 0, cond = 1;
      bool is_ill = false;
      Mat<Dim> Bi{}, Ei{};
      for (int attempt = 0;; ++attempt) {
        SmoothingLengthResult res;
        for (;;) {
          // candidates within R, in the grid's scan order: every scanned particle is written and
          // kept (nc advanced) only if within R, without a branch
          nc = 0;
          const double R2 = R * R;
          w.grid.gather_each(xi, R, [&](std::uint32_t j, std::uint8_t code, const Vec3& xj, bool near) {
            if (nc == cand.size()) cand.resize(2 * nc + 64);
            const Vec3 d = dom_.displacement(xi, xj, code);
            const double r2 = dot(d, d);
            cand[nc] = {d, r2, pack_neighbour(j, code)};
            nc += std::size_t(near & (r2 < R2));
          });
          rs.resize(nc);
          for (std::size_t k = 0; k < nc; ++k) rs[k] = std::sqrt(cand[k].r2);
          res = solve_smoothing_length(kernel, rs.data(), nc, target, std::min(Hn, R), R, set_.h_tolerance, 100, false);
          if (res.beyond_radius && R < H_cap_) {
            R = std::min(H_cap_, 1.6 * R);
            continue;
          }
          break;
        }
        Hn = res.H;
        // omega_i (H15 eq. 7) and E_i = sum_j d d^T W(r, H_i) / omega_i (H15 eq. 11) in one sweep
        Ei = Mat<Dim>{};
        double s = 0;
        const double inv_h = 1 / Hn;
        for (std::size_t k = 0; k < nc; ++k) {
          const Cand& c = cand[k];
          // candidates beyond H (q >= 1) add f = 0 exactly: no branch to mispredict
          const double f = kernel.f(rs[k] * inv_h);
          s += f;
          for (int a = 0; a < Dim; ++a)
            for (int b = 0; b < Dim; ++b) Ei[a * Dim + b] += f * c.d[a] * c.d[b];
        }
        omega = kernel.norm(Hn) * s;
        const double inv_s = 1 / s;
        for (auto& e : Ei) e *= inv_s;
        bool ok = invert<Dim>(Ei, Bi, cond);
        if (Dim > 1 && (!ok || cond > kCondDanger) && attempt < 2) {
          // more neighbours (H15 §2.3): x1.5, then x2 of the target
          target = n_target_ * (attempt == 0 ? 1.5 : 2.0);
          R = std::min(H_cap_, std::max(R, 1.3 * Hn));
          continue;
        }
        if (!ok || cond > kCondDanger) {
          // regularise with a multiple of the identity until well conditioned; faces of this
          // particle use the SPH-like area
          ++ill;
          is_ill = true;
          double tr = 0;
          for (int a = 0; a < Dim; ++a) tr += Ei[a * Dim + a];
          double add = (tr > 0 ? tr : 1e-300) / (Dim * kCondDanger);
          for (int k = 0; k < 60; ++k) {
            Mat<Dim> Er = Ei;
            for (int a = 0; a < Dim; ++a) Er[a * Dim + a] += add;
            if (invert<Dim>(Er, Bi, cond) && cond <= kCondDanger) break;
            add *= 2;
          }
        }
        break;
      }
      H[i] = Hn;
      w.omega[i] = omega;
      const double vol = 1.0 / (omega - da_eps_ * kernel.norm(Hn) * w0);
      w.vol[i] = vol;
      w.cond[i] = cond;
      Pack& pk = w.pk[i];
      pk.x = xi;
      pk.H = Hn;
      pk.inv_h = 1 / Hn;
      pk.area_k = vol * kernel.norm(Hn) / omega;
      pk.sph_k = vol * vol * kernel.norm(Hn) / Hn;
      pk.B = Bi;
      pk.ill = is_ill;
      // gather list (self excluded), sorted
      // (kept without a branch, as the candidates)
      const double H2 = Hn * Hn;
      const NeighbourEntry self = pack_neighbour(std::uint32_t(i), 0);
      if (kept.size() < nc) kept.resize(nc);
      std::size_t nk = 0;
      for (std::size_t k = 0; k < nc; ++k) {
        kept[nk] = cand[k].e;
        nk += std::size_t((cand[k].r2 < H2) & (cand[k].e != self));
      }
      const std::size_t start = out.size();
      // grow by 1/8 when full, not by resize()'s doubling (the buffers count in bytes_per_particle)
      if (start + nk > out.capacity()) out.reserve(out.capacity() + out.capacity() / 8 + nk);
      out.resize(start + nk);
      sort_unique(kept.data(), nk, out.data() + start);
      gcount[slot + 1] = std::uint32_t(out.size() - start);
    }
  }
  w.ill_count = ill;
  if (!subset) build_lists(nth, w);
}

// Symmetric neighbour lists (solvers/common/pair_lists.hpp) and, when pair fluxes are stored, the
// partner slot of every entry.
template <int Dim>
void Meshless<Dim>::build_lists(int nth, Workspace& w) const {
  const std::size_t n = w.goff.size() - 1;
  const bool par = n >= kParallelMin;
  w.lists.build(nth, w.parts, w.goff, par);
  if (stored_) {
    // partner slot of every non-mirror entry (i -> j'): the slot of (j -> i') in j's list. An inbox per
    // particle collects, in increasing source order, the slots that point at it; the particle's own
    // list is sorted by source too, so the two align run by run (a source with several images is
    // matched by image code).
    std::vector<std::uint32_t>& ioff = w.lists.toff;  // the list builder's scratch, free now
    ioff.assign(n + 1, 0);
    for (NeighbourEntry e : w.lists.nb)
      if (!ParticleDomain::mirrored(neighbour_image(e))) ++ioff[neighbour_index(e) + 1];
    for (std::size_t i = 0; i < n; ++i) ioff[i + 1] += ioff[i];
    std::vector<std::uint32_t>& inbox = w.fill;
    std::vector<std::uint32_t>& inbox_src = w.lists.tr;  // the particle whose list holds that slot
    fit(inbox, ioff[n]);
    fit(inbox_src, ioff[n]);
    {
      std::vector<std::uint32_t>& at = w.goff;  // reuse as a cursor
      at.assign(ioff.begin(), ioff.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        for (std::uint32_t k = w.lists.off[i]; k < w.lists.off[i + 1]; ++k) {
          const NeighbourEntry e = w.lists.nb[k];
          if (ParticleDomain::mirrored(neighbour_image(e))) continue;
          const std::uint32_t slot = at[neighbour_index(e)]++;
          inbox[slot] = k;
          inbox_src[slot] = std::uint32_t(i);
        }
    }
    fit(w.partner, w.lists.nb.size());
    std::fill(w.partner.begin(), w.partner.end(), 0xffffffffu);
    std::int64_t bad = 0;
#pragma omp parallel for schedule(static) if (par) reduction(+ : bad)
    for (std::size_t j = 0; j < n; ++j) {
      std::uint32_t p = ioff[j];
      const std::uint32_t pe = ioff[j + 1];
      std::uint32_t m = w.lists.off[j];
      const std::uint32_t me = w.lists.off[j + 1];
      while (m < me) {
        if (ParticleDomain::mirrored(neighbour_image(w.lists.nb[m]))) {
          ++m;
          continue;
        }
        const std::uint32_t src = neighbour_index(w.lists.nb[m]);
        // the run of entries from this source in j's list and in j's inbox
        std::uint32_t m1 = m;
        while (m1 < me && neighbour_index(w.lists.nb[m1]) == src) ++m1;
        std::uint32_t p1 = p;
        while (p1 < pe && inbox_src[p1] == src) ++p1;
        for (std::uint32_t a = m; a < m1; ++a) {
          const std::uint8_t code = neighbour_image(w.lists.nb[a]);
          if (ParticleDomain::mirrored(code)) continue;
          const std::uint8_t want = ParticleDomain::inverse(code);
          for (std::uint32_t b = p; b < p1; ++b)
            if (neighbour_image(w.lists.nb[inbox[b]]) == want) {
              w.partner[a] = inbox[b];
              break;
            }
          if (w.partner[a] == 0xffffffffu) ++bad;
        }
        m = m1;
        p = p1;
      }
    }
    if (bad) throw std::logic_error("mfm: neighbour lists are not symmetric");
  }
}

// Inlined into both face loops (one call per pair otherwise).
template <int Dim>
[[gnu::always_inline]] inline typename Meshless<Dim>::EffectiveFace Meshless<Dim>::effective_face(
    const Pack& pa, const Pack& pb, const std::array<double, Dim>& d, double r, double inv_r) const {
  const double qa = r * pa.inv_h, qb = r * pb.inv_h;
  const double ca = qa < 1 ? pa.area_k * kernel_.f(qa) : 0.0;
  const double cb = qb < 1 ? pb.area_k * kernel_.f(qb) : 0.0;
  EffectiveFace face;
  double adotd = 0;
  for (int k = 0; k < Dim; ++k) {
    double sa = 0, sb = 0;
    for (int l = 0; l < Dim; ++l) {
      sa += pa.B[k * Dim + l] * d[l];
      sb += pb.B[k * Dim + l] * d[l];
    }
    face.A[k] = ca * sa + cb * sb;
    adotd += face.A[k] * d[k];
  }
  face.sph = pa.ill || pb.ill || !(adotd > 0);
  if (face.sph) {
    const double dwa = qa < 1 ? pa.sph_k * kernel_.df(qa) : 0.0;
    const double dwb = qb < 1 ? pb.sph_k * kernel_.df(qb) : 0.0;
    const double sc = -(dwa + dwb) * inv_r;
    for (int k = 0; k < Dim; ++k) face.A[k] = sc * d[k];
  }
  return face;
}

}  // namespace
}  // namespace hb::mfm
