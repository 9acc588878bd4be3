#include "harness/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <sstream>

#include "problems/ic_registry.hpp"
#include "reference/riemann_exact.hpp"
#include "reference/sedov.hpp"
#include "solvers/common/errors.hpp"

namespace hb {

namespace {

using json = nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double param(const json& p, const char* key, double fallback) {
  return p.contains(key) && p[key].is_number() ? p[key].get<double>() : fallback;
}

// The scene's initial-condition parameters (centre, bulk velocity...) as the scene file gives them.
const json& ic_params(const Scene& s) {
  static const json empty = json::object();
  return s.effective.contains("initial") ? s.effective["initial"] : empty;
}

Vec3 ic_vec(const Scene& s, const char* key, Vec3 fallback) {
  const json& ic = ic_params(s);
  if (!ic.contains(key)) return fallback;
  Vec3 v{0, 0, 0};
  for (int a = 0; a < s.dim && a < (int)ic[key].size(); ++a) v[a] = ic[key][a].get<double>();
  return v;
}

Vec3 box_centre(const Scene& s) { return 0.5 * (s.box.lo + s.box.hi); }

// Centre of a (possibly advected) structure at time t.
Vec3 centre_at(const Scene& s, double t) {
  return ic_vec(s, "centre", box_centre(s)) + t * ic_vec(s, "bulk_velocity", {0, 0, 0});
}

double radius(const Scene& s, const Vec3& x, const Vec3& c) {
  const Vec3 d = periodic_offset(s, x - c);
  double r2 = 0;
  for (int a = 0; a < s.dim; ++a) r2 += d[a] * d[a];
  return std::sqrt(r2);
}

std::vector<Primitive> exact_at_elements(const MetricContext& c) {
  std::vector<Primitive> e(c.snap.size());
  for (std::size_t i = 0; i < e.size(); ++i) e[i] = c.exact->at(c.snap.x[i], c.t);
  return e;
}

double mean_spacing(const Snapshot& s, int dim, std::size_t i) { return std::pow(s.volume[i], 1.0 / dim); }

// --- L1 norms ---------------------------------------------------------------------------------
enum class Q { rho, P, v, u };
double quantity(const Primitive& w, Q q, double gamma) {
  switch (q) {
    case Q::rho: return w.rho;
    case Q::P: return w.P;
    case Q::u: return w.P / ((gamma - 1) * w.rho);
    case Q::v: return 0;
  }
  return 0;
}
double snap_quantity(const Snapshot& s, std::size_t i, Q q) {
  switch (q) {
    case Q::rho: return s.rho[i];
    case Q::P: return s.P[i];
    case Q::u: return s.u[i];
    case Q::v: return 0;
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

// Volume-weighted mean of f per radial bin [k dr, (k+1) dr); empty bins are NaN.
template <class F>
std::vector<double> binned(const Snapshot& s, const std::vector<double>& r, double dr, int nbins, F f) {
  std::vector<double> num(nbins, 0), den(nbins, 0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int k = int(r[i] / dr);
    if (k < 0 || k >= nbins) continue;
    num[k] += s.volume[i] * f(i);
    den[k] += s.volume[i];
  }
  std::vector<double> m(nbins, kNaN);
  for (int k = 0; k < nbins; ++k)
    if (den[k] > 0) m[k] = num[k] / den[k];
  return m;
}

double nanmax(const std::vector<double>& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (double x : v)
    if (std::isfinite(x)) m = std::max(m, x);
  return m;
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

// --- 1D wave positions (Riemann problems) -----------------------------------------------------
struct Profile {
  std::vector<double> x, q, h;
};
Profile profile_along(const Snapshot& s, int axis, const std::vector<double>& q, int dim) {
  std::vector<std::size_t> idx(s.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](auto a, auto b) { return s.x[a][axis] < s.x[b][axis]; });
  Profile p;
  for (auto i : idx) {
    p.x.push_back(s.x[i][axis]);
    p.q.push_back(q[i]);
    p.h.push_back(mean_spacing(s, dim, i));
  }
  return p;
}

// Position in [xa, xb] where the profile crosses `level`, nearest to x_guess; NaN if none.
double crossing(const Profile& p, double level, double xa, double xb, double x_guess) {
  double best = kNaN, bestd = 1e300;
  for (std::size_t i = 0; i + 1 < p.x.size(); ++i) {
    if (p.x[i + 1] < xa || p.x[i] > xb) continue;
    const double a = p.q[i] - level, b = p.q[i + 1] - level;
    if (a == 0 && b == 0) continue;
    if ((a <= 0 && b > 0) || (a >= 0 && b < 0) || (a > 0 && b <= 0) || (a < 0 && b >= 0)) {
      const double x = p.x[i] + (p.x[i + 1] - p.x[i]) * a / (a - b);
      if (std::abs(x - x_guess) < bestd) {
        bestd = std::abs(x - x_guess);
        best = x;
      }
    }
  }
  return best;
}

double local_spacing(const Profile& p, double x) {
  if (p.x.empty()) throw std::runtime_error("no elements along the axis");
  std::size_t best = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i)
    if (std::abs(p.x[i] - x) < std::abs(p.x[best] - x)) best = i;
  return p.h[best];
}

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
    waves.push_back({"contact", xc, rs.rho_star_left(), rs.rho_star_right(),
                     x0 + 0.5 * (w.left_tail + w.contact) * t, right ? 0.5 * (xc + xs) : x0 + 0.5 * (w.contact + w.right_tail) * t});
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
    out[wv.name + "_position_err"] = std::abs(xs_ - xe_);          // against the exact sampled alike
    out[wv.name + "_position_err_raw"] = xs_ - wv.x;               // against the analytic position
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
        if (b[k] >= level && b[k + 1] < level)
          return (k + 0.5) * dr + dr * (b[k] - level) / (b[k] - b[k + 1]);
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

// --- McNally KHI mode amplitude, eqs. 6-9 of McNally, Lyra & Passy 2012 ----------------------------
void mode_amplitude(const MetricContext& c, json& out) {
  double s = 0, co = 0, d = 0;
  for (std::size_t i = 0; i < c.snap.size(); ++i) {
    const double x = c.snap.x[i][0], y = c.snap.x[i][1] - std::floor(c.snap.x[i][1]);
    const double E = y < 0.5 ? std::exp(-4 * M_PI * std::abs(y - 0.25)) : std::exp(-4 * M_PI * std::abs((1 - y) - 0.25));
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

// --- effects scenes -----------------------------------------------------------------------------------
// max over elements of |v| / c_s (hydrostatic_box: a state in balance stays at rest).
void velocity_over_cs(const MetricContext& c, json& out) {
  double m = 0;
  for (std::size_t i = 0; i < c.snap.size(); ++i)
    m = std::max(m, norm(c.snap.v[i]) / std::sqrt(c.scene.gamma * c.snap.P[i] / c.snap.rho[i]));
  out["velocity_max_over_cs"] = m;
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
    for (std::size_t i = 0; i < s.size(); ++i) exact += s.volume[i] * c.exact->at(s.x[i], c.t).v[1] * std::sin(k * (s.x[i][0] - x0));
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

}  // namespace

Totals totals(const Snapshot& s, double gamma) {
  // Long-double sums: the totals of 1e5-1e6 elements must not add their own round-off (~1e-12 in
  // double) to the conservation errors they are meant to measure.
  long double m = 0, e = 0, p[3] = {0, 0, 0};
  for (std::size_t i = 0; i < s.size(); ++i) {
    m += s.mass[i];
    for (int a = 0; a < 3; ++a) p[a] += (long double)s.mass[i] * s.v[i][a];
    e += (long double)s.mass[i] * (s.u[i] + 0.5L * ((long double)s.v[i][0] * s.v[i][0] + (long double)s.v[i][1] * s.v[i][1] +
                                                     (long double)s.v[i][2] * s.v[i][2]));
  }
  Totals t;
  t.mass = (double)m;
  t.energy = (double)e;
  t.momentum = {(double)p[0], (double)p[1], (double)p[2]};
  return t;
}

const std::vector<MetricInfo>& metric_registry() {
  using C = const MetricContext&;
  static const std::vector<MetricInfo> m = {
      {"l1_density", "sum V|rho - rho_exact| / sum V (r_max: only r < r_max)", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_density", Q::rho, false); }},
      {"l1_pressure", "volume-weighted L1 of P", true, [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_pressure", Q::P, false); }},
      {"l1_velocity", "volume-weighted L1 of |v - v_exact|", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_velocity", Q::v, false); }},
      {"l1_internal_energy", "volume-weighted L1 of u", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_internal_energy", Q::u, false); }},
      {"l1_rel_density", "mean over elements of |rho - rho_exact| / rho_exact (AREPO's measure)", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_rel_density", Q::rho, true); }},
      {"l1_rel_pressure", "mean over elements of |P - P_exact| / P_exact", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_rel_pressure", Q::P, true); }},
      {"l1_vphi", "volume-weighted L1 of v_phi about the advected centre, whole box", true,
       [](C c, const json&, json& o) { l1_vphi(c, 0, o, "l1_vphi"); }},
      {"l1_vphi_r05", "the same over r < 0.5 (SWIFT's Gresho measure)", true,
       [](C c, const json&, json& o) { l1_vphi(c, 0.5, o, "l1_vphi_r05"); }},
      {"vphi_peak_retention", "max over radial bins (0.02) of mean v_phi, normalised by the exact binned alike; _raw / analytic peak", true,
       [](C c, const json& p, json& o) { vphi_peak(c, p, o); }},
      {"angular_momentum_err", "|L_z(t) - L_z(0)| / |L_z(0)| about the advected centre", false,
       [](C c, const json&, json& o) { angular_momentum(c, o); }},
      {"shock_position_err", "|x_shock - x_shock(exact sampled alike)|; _raw against the analytic position", true,
       [](C c, const json& p, json& o) { wave_metrics(c, p, o, true, false, false); }},
      {"contact_position_err", "the same for the contact", true,
       [](C c, const json& p, json& o) { wave_metrics(c, p, o, false, true, false); }},
      {"shock_width", "5-95% width of the shock in local mean spacings", true,
       [](C c, const json& p, json& o) { wave_metrics(c, p, o, true, false, true); }},
      {"contact_width", "5-95% width of the contact in local mean spacings", true,
       [](C c, const json& p, json& o) { wave_metrics(c, p, o, false, true, true); }},
      {"density_jump", "Sedov: max radial-bin mean density / exact binned alike; _raw / rho0", true,
       [](C c, const json& p, json& o) { sedov_metrics(c, p, o, "density_jump"); }},
      {"density_max", "largest single element density / rho0", false,
       [](C c, const json& p, json& o) { sedov_metrics(c, p, o, "density_max"); }},
      {"shock_radius_rel_err", "Sedov: half-height radius of the binned profile vs exact binned alike, / r_s; _raw vs r_s", true,
       [](C c, const json& p, json& o) { sedov_metrics(c, p, o, "shock_radius_rel_err"); }},
      {"l1_density_profile", "Sedov: volume-weighted L1 of rho for r < 1.2 r_s", true,
       [](C c, const json& p, json& o) { sedov_metrics(c, p, o, "l1_density_profile"); }},
      {"postshock_density", "Noh: mean rho over 0.3 r_s < r < 0.8 r_s", false,
       [](C c, const json&, json& o) { noh_density(c, o, false); }},
      {"central_density", "Noh: mean rho near the centre (wall heating)", false,
       [](C c, const json&, json& o) { noh_density(c, o, true); }},
      {"mode_amplitude", "KHI mode amplitude, McNally et al. 2012 eqs. 6-9", false,
       [](C c, const json&, json& o) { mode_amplitude(c, o); }},
      {"surviving_fraction", "mass with rho > 0.64 rho_cloud and T < 0.9 T_ambient / initial cloud mass", false,
       [](C c, const json&, json& o) { o["surviving_fraction"] = cloud_mass(c.scene, c.snap) / cloud_mass(c.scene, c.initial); }},
      {"velocity_max_over_cs", "max over elements of |v| / c_s", false, [](C c, const json&, json& o) { velocity_over_cs(c, o); }},
      {"mixing_layer", "Rayleigh-Taylor mixing layer: heights where the horizontal mean heavy fraction crosses 5% and 95%", false,
       [](C c, const json&, json& o) { mixing_layer(c, o); }},
      {"mixed_volume_fraction", "fraction of the volume with passive scalar 0.1 < c < 0.9 (KHI mixing)", false,
       [](C c, const json&, json& o) { mixed_volume(c, o); }},
      {"shear_wave_decay", "amplitude of v_y sin(kx) against its initial projection times exp(-nu k^2 t)", false,
       [](C c, const json&, json& o) { shear_wave_amplitude(c, o); }},
      {"pressure_deviation_max", "max |P/P0 - 1|", false, [](C c, const json&, json& o) { cold_flow(c, o, true); }},
      {"internal_energy_drift", "relative drift of the mass-weighted mean specific internal energy", false,
       [](C c, const json&, json& o) { cold_flow(c, o, false); }},
  };
  return m;
}

const std::vector<std::string>& series_metric_names() {
  static const std::vector<std::string> s = {"mode_growth_rate", "mode_amplitude_rel_err", "t_half"};
  return s;
}

void validate_metrics(const Scene& scene) {
  for (std::size_t i = 0; i < scene.metrics.size(); ++i) {
    const auto& name = scene.metrics[i].name;
    bool ok = std::any_of(metric_registry().begin(), metric_registry().end(), [&](auto& m) { return m.name == name; }) ||
              std::count(series_metric_names().begin(), series_metric_names().end(), name);
    if (!ok) throw ConfigError(scene.file, "metrics." + std::to_string(i), "unknown metric '" + name + "' (see `hydrobench list`)");
    // Parameters: positive numbers with known names only.
    static const std::vector<std::string> allowed = {"bin", "r_max", "tau_kh"};
    for (auto& [k, v] : scene.metrics[i].params.items()) {
      const std::string path = "metrics." + std::to_string(i) + "." + k;
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
        throw ConfigError(scene.file, path, "unknown metric parameter; expected bin, r_max or tau_kh");
      if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0))
        throw ConfigError(scene.file, path, "expected a positive number, got " + v.dump());
    }
    for (auto& m : metric_registry())
      if (m.name == name && m.needs_exact && !scene.initial->exact(scene))
        throw ConfigError(scene.file, "metrics." + std::to_string(i), "metric '" + name + "' needs an exact solution, which this scene has not");
  }
}

json evaluate_metrics(const MetricContext& ctx, json* errors) {
  json out = json::object();
  for (auto& req : ctx.scene.metrics)
    for (auto& m : metric_registry())
      if (m.name == req.name) {
        if (m.needs_exact && !ctx.exact) continue;
        try {
          if (ctx.snap.size() == 0) throw std::runtime_error("no elements in the domain (all have left through its boundaries)");
          m.eval(ctx, req.params, out);
        } catch (const std::exception& e) {
          if (!out.contains(req.name)) out[req.name] = nullptr;
          if (errors) (*errors)[req.name] = e.what();
        }
      }
  if (ctx.snap.size() == 0 || ctx.initial.size() == 0) {
    for (const char* k : {"mass_rel_err", "momentum_err", "energy_rel_err"}) out[k] = nullptr;
    if (errors) (*errors)["conservation"] = "no elements in the domain";
    return out;
  }
  // Conservation, every run (PROBLEMS.md definitions).
  const Totals a = totals(ctx.initial, ctx.scene.gamma), b = totals(ctx.snap, ctx.scene.gamma);
  double vmax = 0, cmax = 0;
  for (std::size_t i = 0; i < ctx.initial.size(); ++i) {
    vmax = std::max(vmax, norm(ctx.initial.v[i]));
    cmax = std::max(cmax, std::sqrt(ctx.scene.gamma * ctx.initial.P[i] / ctx.initial.rho[i]));
  }
  const double vref = vmax > 0 ? vmax : cmax;
  out["mass_rel_err"] = std::abs(b.mass - a.mass) / a.mass;
  out["momentum_err"] = norm(b.momentum - a.momentum) / (a.mass * vref);
  out["energy_rel_err"] = std::abs(b.energy - a.energy) / a.energy;
  return out;
}

void evaluate_series_metrics(const Scene& scene, const json& outputs, json& summary, const std::string& reference_dir) {
  auto wants = [&](const std::string& n) {
    return std::any_of(scene.metrics.begin(), scene.metrics.end(), [&](auto& m) { return m.name == n; });
  };
  std::vector<double> t, v;
  if (wants("mode_growth_rate") || wants("mode_amplitude_rel_err")) {
    for (auto& o : outputs)
      if (o["metrics"].contains("mode_amplitude") && o["metrics"]["mode_amplitude"].is_number()) {
        t.push_back(o["time"].get<double>());
        v.push_back(o["metrics"]["mode_amplitude"].get<double>());
      }
  }
  if (wants("mode_growth_rate")) {
    // Least-squares slope of ln M over the linear phase, 0.5 <= t <= 1.5 (before t = 0.5 the seed
    // first adjusts and M dips; see reference/data/kelvin_helmholtz_mode_amplitude.csv).
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= 0.5 - 1e-9 && t[i] <= 1.5 + 1e-9 && v[i] > 0) {
        sx += t[i];
        sy += std::log(v[i]);
        sxx += t[i] * t[i];
        sxy += t[i] * std::log(v[i]);
        ++n;
      }
    summary["mode_growth_rate"] = n >= 2 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : kNaN;
  }
  if (wants("mode_amplitude_rel_err")) {
    // The converged reference curve (reference/data/kelvin_helmholtz_mode_amplitude.csv: t,M).
    std::ifstream in(reference_dir + "/kelvin_helmholtz_mode_amplitude.csv");
    double ref15 = kNaN;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || !std::isdigit((unsigned char)line[0])) continue;
      double tt, mm;
      char comma;
      std::istringstream ls(line);
      if (ls >> tt >> comma >> mm && std::abs(tt - 1.5) < 1e-9) ref15 = mm;
    }
    double m15 = kNaN;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (std::abs(t[i] - 1.5) < 1e-9) m15 = v[i];
    summary["mode_amplitude_rel_err"] = (m15 - ref15) / ref15;
    summary["mode_amplitude_mcnally_rel_err"] = (m15 - 0.1479) / 0.1479;  // McNally et al.'s converged value
  }
  if (wants("t_half")) {
    double tau = 1;
    for (auto& m : scene.metrics)
      if (m.name == "t_half" && m.params.contains("tau_kh")) tau = m.params["tau_kh"].get<double>();
    double prev_t = 0, prev_f = 1, th = kNaN;
    for (auto& o : outputs) {
      if (!o["metrics"].contains("surviving_fraction") || !o["metrics"]["surviving_fraction"].is_number()) continue;
      const double tt = o["time"].get<double>(), f = o["metrics"]["surviving_fraction"].get<double>();
      if (f < 0.5) {
        th = prev_t + (tt - prev_t) * (prev_f - 0.5) / (prev_f - f);
        break;
      }
      prev_t = tt;
      prev_f = f;
    }
    summary["t_half"] = th;
    summary["t_half_tau_kh"] = th / tau;
  }
}

}  // namespace hb
