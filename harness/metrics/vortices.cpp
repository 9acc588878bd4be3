// Vortices: the Gresho vortex: azimuthal velocity about the advected centre, its peak, angular momentum.
#include "harness/metrics/metric_kinds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace hb::metrics {

// --- Gresho: azimuthal velocity about the advected centre, minus the bulk flow ----------------
struct Polar {
  double r, vphi;
};
Polar polar(const Scene& s, const Vec3& x, const Vec3& v, double t) {
  const Vec3 d = periodic_offset(s, x - centre_at(s, t));
  const Vec3 vb = v - ic_vec(s, "bulk_velocity", {0, 0, 0});
  const double r = std::hypot(d[0], d[1]);
  return {r, r > 0 ? (d[0] * vb[1] - d[1] * vb[0]) / r : 0.0};
}

void l1_vphi(const MetricContext& c, double rmax, json& out, const std::string& name) {
  const auto e = exact_at_elements(c);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const Polar a = polar(c.scene, c.snap.x[i], c.snap.v[i], c.t);
    if (rmax > 0 && a.r >= rmax) continue;
    const Polar b = polar(c.scene, c.snap.x[i], e[i].v, c.t);
    num += c.snap.volume[i] * std::abs(a.vphi - b.vphi);
    den += c.snap.volume[i];
  }
  out[name] = den > 0 ? num / den : kNaN;
}

void vphi_peak(const MetricContext& c, const json& p, json& out) {
  const double dr = param(p, "bin", 0.02);
  const auto e = exact_at_elements(c);
  std::vector<double> r(c.snap.size()), vs(c.snap.size()), ve(c.snap.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const Polar a = polar(c.scene, c.snap.x[i], c.snap.v[i], c.t);
    r[i] = a.r;
    vs[i] = a.vphi;
    ve[i] = polar(c.scene, c.snap.x[i], e[i].v, c.t).vphi;
  }
  const int nb = int(0.5 / dr);
  const double ps = nanmax(binned(c.snap, r, dr, nb, [&](std::size_t i) { return vs[i]; }));
  const double pe = nanmax(binned(c.snap, r, dr, nb, [&](std::size_t i) { return ve[i]; }));
  // The analytic peak of v_phi (1 at r = 0.2 for Gresho), found on a fine radial line.
  double peak = 0;
  const Vec3 ctr = centre_at(c.scene, c.t);
  for (int k = 1; k <= 5000; ++k) {
    const double rr = 0.5 * k / 5000;
    const Vec3 x = ctr + Vec3{rr, 0, 0};
    peak = std::max(peak, polar(c.scene, x, c.exact->at(x, c.t).v, c.t).vphi);
  }
  out["vphi_peak_retention"] = ps / pe;
  out["vphi_peak_retention_raw"] = ps / peak;
}

void angular_momentum(const MetricContext& c, json& out) {
  auto L = [&](const Snapshot& s, double t) {
    double l = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Polar a = polar(c.scene, s.x[i], s.v[i], t);
      l += s.mass[i] * a.r * a.vphi;
    }
    return l;
  };
  const double l0 = L(c.initial, 0), l1 = L(c.snap, c.t);
  out["angular_momentum_err"] = std::abs(l1 - l0) / std::abs(l0);
}

}  // namespace hb::metrics
