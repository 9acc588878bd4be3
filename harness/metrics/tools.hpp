// Tools the metric kinds share (harness/metrics/*.cpp): the scene's IC parameters, distances
// about an advected centre, the exact solution at the elements, radial bins and 1D profiles.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "harness/metrics.hpp"
#include "problems/ic_registry.hpp"

namespace hb::metrics {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double param(const nlohmann::json& p, const char* key, double fallback);
// The scene's initial-condition parameters (centre, bulk velocity...) as the scene file gives them.
const nlohmann::json& ic_params(const Scene& s);
Vec3 ic_vec(const Scene& s, const char* key, Vec3 fallback);
Vec3 box_centre(const Scene& s);
// Centre of a (possibly advected) structure at time t.
Vec3 centre_at(const Scene& s, double t);
double radius(const Scene& s, const Vec3& x, const Vec3& c);
std::vector<Primitive> exact_at_elements(const MetricContext& c);
double mean_spacing(const Snapshot& s, int dim, std::size_t i);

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

inline double nanmax(const std::vector<double>& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (double x : v)
    if (std::isfinite(x)) m = std::max(m, x);
  return m;
}

// --- 1D profiles along an axis (Riemann problems) ---
struct Profile {
  std::vector<double> x, q, h;
};
Profile profile_along(const Snapshot& s, int axis, const std::vector<double>& q, int dim);
// Position in [xa, xb] where the profile crosses `level`, nearest to x_guess; NaN if none.
double crossing(const Profile& p, double level, double xa, double xb, double x_guess);
double local_spacing(const Profile& p, double x);

}  // namespace hb::metrics
