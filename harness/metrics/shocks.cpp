// Shocks: wave positions and widths of Riemann problems (1D profiles), the Sedov blast, the Noh implosion.
#include "harness/metrics/metric_kinds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "reference/riemann_exact.hpp"
#include "reference/sedov.hpp"

namespace hb::metrics {

// --- 1D wave positions (Riemann problems) -----------------------------------------------------
void wave_metrics(const MetricContext& c, const json& p, json& out, bool want_shock, bool want_contact,
                  bool want_width) {
  const json& ic = ic_params(c.scene);
  const int axis = ic.value("axis", 0);
  const double x0 = ic.at("x0").get<double>();
  auto st = [&](const char* k) {
    const json& s = ic.at(k);
    return ref::RiemannState{s.at("rho").get<double>(), s.at("v")[axis].get<double>(), s.at("P").get<double>()};
  };
  const auto L = st("left"), R = st("right");
  const ref::RiemannExact rs(c.scene.gamma, L, R);
  const auto w = rs.waves();
  const double t = c.t;
  const auto e = exact_at_elements(c);
  std::vector<double> qs(e.size()), qe(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    qs[i] = c.snap.rho[i];
    qe[i] = e[i].rho;
  }
  const Profile ps = profile_along(c.snap, axis, qs, c.scene.dim), pe = profile_along(c.snap, axis, qe, c.scene.dim);
  if (ps.x.size() < 2) throw std::runtime_error("fewer than two elements along the axis: no wave to locate");
  const double xc = x0 + w.contact * t;
  // The shock: the right one if it is a shock, else the left one.
  const bool right = w.right_shock;
  const double xs = x0 + (right ? w.right_head : w.left_head) * t;
  struct Wave {
    std::string name;
    double x, a, b, lo, hi;
  };
  std::vector<Wave> waves;
  if (want_contact)
    waves.push_back({"contact", xc, rs.rho_star_left(), rs.rho_star_right(), x0 + 0.5 * (w.left_tail + w.contact) * t,
                     right ? 0.5 * (xc + xs) : x0 + 0.5 * (w.contact + w.right_tail) * t});
  if (want_shock && (w.right_shock || w.left_shock)) {
    if (right)
      waves.push_back({"shock", xs, rs.rho_star_right(), R.rho, 0.5 * (xc + xs), xs + 0.5 * (xs - xc)});
    else
      waves.push_back({"shock", xs, L.rho, rs.rho_star_left(), xs - 0.5 * (xc - xs), 0.5 * (xs + xc)});
  }
  for (auto& wv : waves) {
    const double mid = 0.5 * (wv.a + wv.b);
    const double xs_ = crossing(ps, mid, wv.lo, wv.hi, wv.x), xe_ = crossing(pe, mid, wv.lo, wv.hi, wv.x);
    const double h = local_spacing(ps, wv.x);
    out[wv.name + "_position_err"] = std::abs(xs_ - xe_);  // against the exact sampled alike
    out[wv.name + "_position_err_raw"] = xs_ - wv.x;       // against the analytic position
    out[wv.name + "_position_err_spacings"] = std::abs(xs_ - wv.x) / h;
    if (want_width) {
      const double l5 = wv.a + 0.05 * (wv.b - wv.a), l95 = wv.a + 0.95 * (wv.b - wv.a);
      const double x5 = crossing(ps, l5, wv.lo, wv.hi, wv.x), x95 = crossing(ps, l95, wv.lo, wv.hi, wv.x);
      out[wv.name + "_width"] = std::abs(x95 - x5) / h;
    }
  }
  (void)p;
}

// --- Sedov ----------------------------------------------------------------------------------------
void sedov_metrics(const MetricContext& c, const json& p, json& out, const std::string& which) {
  const json& ic = ic_params(c.scene);
  const double rho0 = ic.at("rho").get<double>();
  const ref::Sedov sed(c.scene.dim, c.scene.gamma, ic.at("energy").get<double>(), rho0);
  const double rs = sed.shock_radius(c.t);
  const Vec3 ctr = centre_at(c.scene, c.t);
  const auto e = exact_at_elements(c);
  std::vector<double> r(c.snap.size());
  double vol = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    r[i] = radius(c.scene, c.snap.x[i], ctr);
    vol += c.snap.volume[i];
  }
  const double dr = param(p, "bin", std::pow(vol / c.snap.size(), 1.0 / c.scene.dim));  // one mean spacing
  const int nb = int(std::ceil(2 * rs / dr)) + 2;
  const auto bs = binned(c.snap, r, dr, nb, [&](std::size_t i) { return c.snap.rho[i]; });
  const auto be = binned(c.snap, r, dr, nb, [&](std::size_t i) { return e[i].rho; });
  const double peak_s = nanmax(bs), peak_e = nanmax(be);
  if (which == "density_jump") {
    out["density_jump"] = peak_s / peak_e;
    out["density_jump_raw"] = peak_s / rho0;
  } else if (which == "density_max") {
    double m = 0;
    for (double x : c.snap.rho) m = std::max(m, x);
    out["density_max"] = m / rho0;
  } else if (which == "shock_radius_rel_err") {
    // Outer flank: from the outermost bin inwards, the first crossing of (rho0 + peak)/2.
    auto cross = [&](const std::vector<double>& b, double peak) {
      const double level = 0.5 * (rho0 + peak);
      for (int k = nb - 2; k >= 0; --k) {
        if (!std::isfinite(b[k]) || !std::isfinite(b[k + 1])) continue;
        if (b[k] >= level && b[k + 1] < level) return (k + 0.5) * dr + dr * (b[k] - level) / (b[k] - b[k + 1]);
      }
      return kNaN;
    };
    const double xs = cross(bs, peak_s), xe = cross(be, peak_e);
    out["shock_radius_rel_err"] = (xs - xe) / rs;
    out["shock_radius_rel_err_raw"] = (xs - rs) / rs;
    out["shock_radius"] = xs;
  } else if (which == "l1_density_profile") {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (r[i] >= 1.2 * rs) continue;
      num += c.snap.volume[i] * std::abs(c.snap.rho[i] - e[i].rho);
      den += c.snap.volume[i];
    }
    out["l1_density_profile"] = num / den;
  }
}

// --- Noh ------------------------------------------------------------------------------------------
void noh_density(const MetricContext& c, json& out, bool central) {
  const double rs = c.t / 3;  // gamma = 5/3, unit inflow (Noh 1987)
  const Vec3 ctr = centre_at(c.scene, c.t);
  double num = 0, den = 0, h = 0;
  for (std::size_t i = 0; i < c.snap.size(); ++i) h = std::max(h, mean_spacing(c.snap, c.scene.dim, i));
  for (std::size_t i = 0; i < c.snap.size(); ++i) {
    const double r = radius(c.scene, c.snap.x[i], ctr);
    const bool in = central ? r < std::max(0.15 * rs, 1.5 * h) : (r > 0.3 * rs && r < 0.8 * rs);
    if (!in) continue;
    num += c.snap.volume[i] * c.snap.rho[i];
    den += c.snap.volume[i];
  }
  out[central ? "central_density" : "postshock_density"] = den > 0 ? num / den : kNaN;
}

}  // namespace hb::metrics
