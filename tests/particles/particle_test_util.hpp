// Helpers of the particle-IC tests: scenes built directly (no scene files), an IC from a lambda, and
// an independent SPH density estimate (cubic spline, brute force, periodic minimum image or mirror
// images at walls) to check that particle sets follow their target density.
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "problems/ic_builders.hpp"
#include "solvers/common/particle_sets.hpp"
#include "problems/scene.hpp"

namespace hb::testing {

class LambdaIc : public InitialCondition {
 public:
  using Field = std::function<double(const Vec3&)>;
  LambdaIc(Field rho, int stretch_axis = -1, bool smooth = true)
      : rho_(std::move(rho)), axis_(stretch_axis), smooth_(smooth) {}
  Primitive at(const Vec3& x) const override {
    Primitive w;
    w.rho = rho_(x);
    w.v = {0.1 * x[1], -0.2 * x[0], 0.3};  // position-dependent, to check point values
    w.P = 1 + 0.5 * x[0];
    return w;
  }
  bool smooth() const override { return smooth_; }
  int stretch_axis() const override { return axis_; }

 private:
  Field rho_;
  int axis_;
  bool smooth_;
};

inline Scene make_scene(int dim, int n, std::shared_ptr<const InitialCondition> ic,
                        const std::string& lattice = "glass", std::uint64_t seed = 1, Vec3 lo = {0, 0, 0},
                        Vec3 hi = {1, 1, 1}, bool walls = false) {
  Scene s;
  s.name = "test";
  s.file = "test-scene";
  s.dim = dim;
  s.n = n;
  s.seed = seed;
  s.particle_lattice = lattice;
  s.box.lo = lo;
  s.box.hi = hi;
  for (int a = dim; a < 3; ++a) s.box.lo[a] = 0, s.box.hi[a] = 1;
  for (auto& b : s.boundary) {
    b.lo.kind = b.hi.kind = walls ? BoundaryKind::reflective : BoundaryKind::periodic;
  }
  s.initial = std::move(ic);
  return s;
}

// SPH density at every particle: rho_i = sum_j m_j W(r_ij, H_i), H_i = (n_ngb V_i / omega_d)^(1/d),
// cubic spline of support H. O(N^2): for the small sets of the tests.
inline std::vector<double> sph_density(const ElementSet& e, const Scene& s, double n_ngb) {
  const int d = s.dim;
  const double pi = 3.14159265358979323846;
  const double sig = d == 1 ? 4.0 / 3.0 : d == 2 ? 40.0 / (7.0 * pi) : 8.0 / pi;
  const double om = d == 1 ? 2.0 : d == 2 ? pi : 4.0 * pi / 3.0;
  const std::size_t N = e.size();
  // images: periodic (minimum image below) or mirrored across walls
  std::vector<Vec3> x = e.x;
  std::vector<double> m = e.mass;
  double Hmax = 0;
  std::vector<double> H(N);
  for (std::size_t i = 0; i < N; ++i) {
    H[i] = std::pow(n_ngb * e.volume[i] / om, 1.0 / d);
    Hmax = std::max(Hmax, H[i]);
  }
  for (int a = 0; a < d; ++a) {
    if (s.boundary[a].periodic()) continue;
    const std::size_t n = x.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (x[i][a] - s.box.lo[a] < Hmax) {
        Vec3 y = x[i];
        y[a] = 2 * s.box.lo[a] - y[a];
        x.push_back(y);
        m.push_back(m[i]);
      }
      if (s.box.hi[a] - x[i][a] < Hmax) {
        Vec3 y = x[i];
        y[a] = 2 * s.box.hi[a] - y[a];
        x.push_back(y);
        m.push_back(m[i]);
      }
    }
  }
  std::vector<double> rho(N, 0.0);
  for (std::size_t i = 0; i < N; ++i) {
    double sum = 0;
    for (std::size_t j = 0; j < x.size(); ++j) {
      Vec3 r = x[i] - x[j];
      for (int a = 0; a < d; ++a)
        if (s.boundary[a].periodic()) {
          const double L = s.box.length(a);
          r[a] -= L * std::round(r[a] / L);
        }
      const double q = norm(r) / H[i];
      if (q >= 1) continue;
      sum += m[j] * (q <= 0.5 ? 1 - 6 * q * q + 6 * q * q * q : 2 * std::pow(1 - q, 3));
    }
    rho[i] = sum * sig / std::pow(H[i], d);
  }
  return rho;
}

struct Scatter {
  double rms = 0, bias = 0, max = 0;
  std::size_t used = 0;
};

// Statistics of rho_est / rho_target - 1 over particles with keep(x).
inline Scatter density_scatter(const ElementSet& e, const std::vector<double>& rho_est,
                               const std::function<double(const Vec3&)>& rho_t,
                               const std::function<bool(const Vec3&)>& keep) {
  Scatter s;
  double s2 = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (!keep(e.x[i])) continue;
    const double r = rho_est[i] / rho_t(e.x[i]) - 1;
    s2 += r * r;
    s.bias += r;
    s.max = std::max(s.max, std::abs(r));
    ++s.used;
  }
  if (s.used) {
    s.rms = std::sqrt(s2 / double(s.used));
    s.bias /= double(s.used);
  }
  return s;
}

}  // namespace hb::testing
