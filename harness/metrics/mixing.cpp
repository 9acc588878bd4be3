// Mixing: the KHI mode amplitude, the Rayleigh-Taylor mixing layer, the mixed volume of a passive scalar, a cloud in a
// wind.
#include "harness/metrics/metric_kinds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace hb::metrics {

// --- McNally KHI mode amplitude, eqs. 6-9 of McNally, Lyra & Passy 2012 ----------------------------
void mode_amplitude(const MetricContext& c, json& out) {
  double s = 0, co = 0, d = 0;
  for (std::size_t i = 0; i < c.snap.size(); ++i) {
    const double x = c.snap.x[i][0], y = c.snap.x[i][1] - std::floor(c.snap.x[i][1]);
    const double E =
        y < 0.5 ? std::exp(-4 * M_PI * std::abs(y - 0.25)) : std::exp(-4 * M_PI * std::abs((1 - y) - 0.25));
    const double vy = c.snap.v[i][1], V = c.snap.volume[i];
    s += vy * V * std::sin(4 * M_PI * x) * E;
    co += vy * V * std::cos(4 * M_PI * x) * E;
    d += V * E;
  }
  out["mode_amplitude"] = 2 * std::sqrt((s / d) * (s / d) + (co / d) * (co / d));
}

// --- cloud in a wind --------------------------------------------------------------------------------
double cloud_mass(const Scene& sc, const Snapshot& s) {
  const json& ic = ic_params(sc);
  const double rho = ic.at("rho").get<double>(), chi = ic.at("density_contrast").get<double>();
  const double T_amb = ic.at("P").get<double>() / rho;  // T in units of P/rho
  double m = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.rho[i] > 0.64 * chi * rho && s.P[i] / s.rho[i] < 0.9 * T_amb) m += s.mass[i];
  return m;
}

// Rayleigh-Taylor mixing layer: the horizontal (volume-weighted) mean of the heavy-fluid fraction
// phi = (rho - rho_below)/(rho_above - rho_below), or of the passive scalar when the run carries one,
// in bins of one mean spacing along the gravity axis; the layer spans from where phi first exceeds 5%
// (from below) to where it last stays under 95% (from above), crossings interpolated linearly
// (PROBLEMS.md `rayleigh_taylor`; the 5%/95% levels as Dimonte et al. 2004, Phys. Fluids 16, 1668).
void mixing_layer(const MetricContext& c, json& out) {
  const Snapshot& s = c.snap;
  const int a = c.scene.dim - 1;
  const json& ic = ic_params(c.scene);
  const double r1 = ic.at("rho_below").get<double>(), r2 = ic.at("rho_above").get<double>();
  const bool use_scalar = s.scalar.size() == s.size() && !s.scalar.empty();
  double vol = 0;
  for (std::size_t i = 0; i < s.size(); ++i) vol += s.volume[i];
  const double h = std::pow(vol / std::max<std::size_t>(s.size(), 1), 1.0 / c.scene.dim);
  const double lo = c.scene.box.lo[a], L = c.scene.box.length(a);
  const int nb = std::max(4, (int)std::lround(L / h));
  std::vector<double> num(nb, 0.0), den(nb, 0.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int b = std::clamp((int)std::floor((s.x[i][a] - lo) / L * nb), 0, nb - 1);
    const double phi = use_scalar ? s.scalar[i] : (s.rho[i] - r1) / (r2 - r1);
    num[b] += s.volume[i] * phi;
    den[b] += s.volume[i];
  }
  std::vector<double> y(nb), phi(nb);
  for (int b = 0; b < nb; ++b) {
    y[b] = lo + (b + 0.5) * L / nb;
    phi[b] = den[b] > 0 ? num[b] / den[b] : kNaN;
  }
  double y_lo = kNaN, y_hi = kNaN;
  for (int b = 1; b < nb; ++b)
    if (phi[b] >= 0.05 && phi[b - 1] < 0.05) {
      y_lo = y[b - 1] + (0.05 - phi[b - 1]) / (phi[b] - phi[b - 1]) * (y[b] - y[b - 1]);
      break;
    }
  for (int b = nb - 2; b >= 0; --b)
    if (phi[b] <= 0.95 && phi[b + 1] > 0.95) {
      y_hi = y[b] + (0.95 - phi[b]) / (phi[b + 1] - phi[b]) * (y[b + 1] - y[b]);
      break;
    }
  out["mixing_layer_lo"] = y_lo;
  out["mixing_layer_hi"] = y_hi;
  out["mixing_layer_height"] = y_hi - y_lo;
}

// KHI mixing measure: the volume (fraction of the box) where the passive scalar is mixed, 0.1 < c < 0.9.
void mixed_volume(const MetricContext& c, json& out) {
  const Snapshot& s = c.snap;
  if (s.scalar.size() != s.size() || s.size() == 0) {
    out["mixed_volume_fraction"] = kNaN;
    return;
  }
  double m = 0, v = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    v += s.volume[i];
    if (s.scalar[i] > 0.1 && s.scalar[i] < 0.9) m += s.volume[i];
  }
  out["mixed_volume_fraction"] = m / v;
}

}  // namespace hb::metrics
