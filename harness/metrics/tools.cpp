// The shared tools of the metric kinds (tools.hpp).
#include "harness/metrics/tools.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace hb::metrics {

using json = nlohmann::json;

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

}  // namespace hb::metrics
