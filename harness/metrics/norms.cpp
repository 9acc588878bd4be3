// Norms: L1 errors against the exact solution, deviations of states that should not change, projected amplitudes.
#include "harness/metrics/metric_kinds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace hb::metrics {

// --- L1 norms ---------------------------------------------------------------------------------
double quantity(const Primitive& w, Q q, double gamma) {
  switch (q) {
    case Q::rho:
      return w.rho;
    case Q::P:
      return w.P;
    case Q::u:
      return w.P / ((gamma - 1) * w.rho);
    case Q::v:
      return 0;
  }
  return 0;
}
double snap_quantity(const Snapshot& s, std::size_t i, Q q) {
  switch (q) {
    case Q::rho:
      return s.rho[i];
    case Q::P:
      return s.P[i];
    case Q::u:
      return s.u[i];
    case Q::v:
      return 0;
  }
  return 0;
}

// Element filter: r < r_max about the (advected) centre, if r_max is given.
std::vector<char> region(const MetricContext& c, const json& p) {
  std::vector<char> in(c.snap.size(), 1);
  const double rmax = param(p, "r_max", 0);
  if (rmax > 0) {
    const Vec3 ctr = centre_at(c.scene, c.t);
    for (std::size_t i = 0; i < in.size(); ++i) in[i] = radius(c.scene, c.snap.x[i], ctr) < rmax;
  }
  return in;
}

void l1_metric(const MetricContext& c, const json& p, json& out, const std::string& name, Q q, bool relative) {
  const auto e = exact_at_elements(c);
  const auto in = region(c, p);
  double num = 0, den = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (!in[i]) continue;
    double err;
    if (q == Q::v) {
      Vec3 d = c.snap.v[i] - e[i].v;
      err = std::sqrt(dot(d, d));
    } else {
      const double qe = quantity(e[i], q, c.scene.gamma);
      err = std::abs(snap_quantity(c.snap, i, q) - qe);
      if (relative) err /= std::abs(qe);
    }
    if (relative) {  // AREPO's measure: unweighted mean over elements
      num += err;
      den += 1;
    } else {
      num += c.snap.volume[i] * err;
      den += c.snap.volume[i];
    }
    ++count;
  }
  out[name] = count ? num / den : kNaN;
}

// --- cold flow ----------------------------------------------------------------------------------------
void cold_flow(const MetricContext& c, json& out, bool pressure) {
  if (pressure) {
    const double P0 = ic_params(c.scene).at("P").get<double>();
    double m = 0;
    for (double P : c.snap.P) m = std::max(m, std::abs(P / P0 - 1));
    out["pressure_deviation_max"] = m;
  } else {
    auto mean_u = [](const Snapshot& s) {
      double mu = 0, m = 0;
      for (std::size_t i = 0; i < s.size(); ++i) {
        mu += s.mass[i] * s.u[i];
        m += s.mass[i];
      }
      return mu / m;
    };
    const double u0 = mean_u(c.initial);
    out["internal_energy_drift"] = (mean_u(c.snap) - u0) / u0;
  }
}

// --- effects scenes -----------------------------------------------------------------------------------
// max over elements of |v| / c_s (hydrostatic_box: a state in balance stays at rest).
void velocity_over_cs(const MetricContext& c, json& out) {
  double m = 0;
  for (std::size_t i = 0; i < c.snap.size(); ++i)
    m = std::max(m, norm(c.snap.v[i]) / std::sqrt(c.scene.gamma * c.snap.P[i] / c.snap.rho[i]));
  out["velocity_max_over_cs"] = m;
}

// Shear wave: the amplitude of v_y ~ sin(k (x - x0)) (projection) against A exp(-nu k^2 t).
void shear_wave_amplitude(const MetricContext& c, json& out) {
  const Snapshot& s = c.snap;
  const double L = c.scene.box.length(0), x0 = c.scene.box.lo[0], k = 2 * M_PI / L;
  double num = 0, den = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    num += s.volume[i] * s.v[i][1] * std::sin(k * (s.x[i][0] - x0));
    den += s.volume[i];
  }
  const double amp = 2 * num / den;
  const double nu = c.scene.effect_params.viscosity ? c.scene.effect_params.viscosity->nu : 0.0;
  // The exact amplitude measured alike (PROBLEMS.md convention): the same projection of the exact
  // solution at the same element positions, so that the exact pseudo-solver scores 0. (Cell averages
  // of sin(kx) are sinc(k dx/2) = 1 - 1e-4 smaller at 128 cells: part of a mesh's error here.) Without
  // an exact solution: the initial projection times exp(-nu k^2 t).
  double exact = 0;
  if (c.exact) {
    for (std::size_t i = 0; i < s.size(); ++i)
      exact += s.volume[i] * c.exact->at(s.x[i], c.t).v[1] * std::sin(k * (s.x[i][0] - x0));
    exact = 2 * exact / den;
  } else {
    for (std::size_t i = 0; i < c.initial.size(); ++i)
      exact += c.initial.volume[i] * c.initial.v[i][1] * std::sin(k * (c.initial.x[i][0] - x0));
    exact = 2 * exact / den * std::exp(-nu * k * k * c.t);
  }
  out["shear_wave_amplitude"] = amp;
  out["shear_wave_amplitude_exact"] = exact;
  out["shear_wave_decay_rel_err"] = amp / exact - 1;
}

}  // namespace hb::metrics
