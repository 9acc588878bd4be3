// Blasts and implosions: Sedov-Taylor (energy as heat in the 4^d elements nearest the centre, as
// GIZMO's set-up puts it in the central 64 particles; exact: Kamm & Timmes 2007) and Noh 1987.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "problems/ic_registry.hpp"
#include "reference/noh.hpp"
#include "reference/sedov.hpp"

namespace hb {

namespace {

class SedovExact : public ExactSolution {
 public:
  SedovExact(const Scene& s, Vec3 c, double E, double rho0, double P0)
      : scene_(s), c_(c), P0_(P0), sedov_(s.dim, s.gamma, E, rho0) {}
  Primitive at(const Vec3& x, double t) const override {
    const Vec3 d = periodic_offset(scene_, x - c_);
    double r = 0;
    for (int a = 0; a < scene_.dim; ++a) r += d[a] * d[a];
    r = std::sqrt(r);
    const auto q = sedov_.at(r, t);
    Primitive w;
    w.rho = q.rho;
    w.P = q.P + P0_;  // the similarity solution has P = 0 ahead of the shock
    w.v = r > 0 ? (q.u / r) * d : Vec3{0, 0, 0};
    for (int a = scene_.dim; a < 3; ++a) w.v[a] = 0;
    return w;
  }

 private:
  Scene scene_;
  Vec3 c_;
  double P0_;
  ref::Sedov sedov_;
};

class SedovIc : public InitialCondition {
 public:
  SedovIc(const Scene& s, Vec3 c, double E, double rho0, double P0, int n_hot)
      : scene_(s), c_(c), E_(E), rho0_(rho0), P0_(P0), n_hot_(n_hot) {}
  Primitive at(const Vec3&) const override { return {rho0_, {0, 0, 0}, P0_}; }
  bool smooth() const override { return true; }  // uniform until finalize() adds the energy

  void finalize(ElementSet& e, const Scene& s) const override {
    // The n_hot^d elements nearest the centre share E in proportion to their mass (a top hat in
    // specific energy). Nearest in the max-norm first, then Euclidean, then index: on a mesh centred
    // on a cell corner this is exactly the central n_hot^d block (Euclidean order alone has a 32-way
    // tie at the 64th cell in 3D, and breaking it by index would make the blast asymmetric).
    std::size_t k = 1;
    for (int a = 0; a < s.dim; ++a) k *= n_hot_;
    k = std::min(k, e.size());
    std::vector<double> r2(e.size()), rinf(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) {
      const Vec3 d = periodic_offset(scene_, e.x[i] - c_);
      r2[i] = dot(d, d);
      rinf[i] = std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
    }
    std::vector<std::size_t> idx(e.size());
    std::iota(idx.begin(), idx.end(), 0);
    // Distances are compared to 1e-12 relative so that round-off in cell centres cannot split a shell.
    auto less = [](double a, double b) { return a < b * (1 - 1e-12); };
    std::stable_sort(idx.begin(), idx.end(), [&](auto a, auto b) {
      if (less(rinf[a], rinf[b])) return true;
      if (less(rinf[b], rinf[a])) return false;
      return less(r2[a], r2[b]);
    });
    double m = 0;
    for (std::size_t j = 0; j < k; ++j) m += e.mass[idx[j]];
    for (std::size_t j = 0; j < k; ++j) {
      auto& w = e.w[idx[j]];
      w.P += (s.gamma - 1) * w.rho * E_ / m;
    }
  }
  std::unique_ptr<ExactSolution> exact(const Scene&) const override {
    return std::make_unique<SedovExact>(scene_, c_, E_, rho0_, P0_);
  }

 private:
  Scene scene_;
  Vec3 c_;
  double E_, rho0_, P0_;
  int n_hot_;
};

class NohField : public TimeField {
 public:
  NohField(const Scene& s, Vec3 c, double P0) : scene_(s), c_(c), P0_(P0) {}
  Primitive at(const Vec3& x, double t) const override {
    const Vec3 d = periodic_offset(scene_, x - c_);
    const double r = norm(d);
    Primitive w;
    if (t <= 0) {
      w.rho = 1;
      w.P = P0_;
      w.v = r > 0 ? (-1 / r) * d : Vec3{0, 0, 0};
      return w;
    }
    const auto q = ref::noh(scene_.dim, scene_.gamma, r, t);
    w.rho = q.rho;
    w.P = std::max(q.P, P0_);
    w.v = r > 0 ? (q.u / r) * d : Vec3{0, 0, 0};
    return w;
  }

 private:
  Scene scene_;
  Vec3 c_;
  double P0_;
};

}  // namespace

std::shared_ptr<const InitialCondition> make_sedov_ic(JsonReader& r, const Scene& s) {
  const Vec3 c = r.vec("centre", s.dim);
  const double E = r.real("energy", 0, 1e300, true);
  const double rho0 = r.real("rho", 0, 1e300, true);
  const double P0 = r.real("P", 0, 1e300, true);
  const int n_hot = (int)r.integer_or("hot_elements_per_axis", 4, 1, 64);
  return std::make_shared<SedovIc>(s, c, E, rho0, P0, n_hot);
}

std::shared_ptr<const InitialCondition> make_noh_ic(JsonReader& r, const Scene& s) {
  const Vec3 c = r.vec_or("centre", s.dim, {0, 0, 0});
  const double P0 = r.real("P", 0, 1e300, true);
  if (r.real_or("rho", 1, 0, 1e300, true) != 1.0 || r.real_or("speed", 1, 0, 1e300, true) != 1.0)
    r.fail("rho", "the Noh solution here is for rho = 1, inflow speed 1 (omit the keys)");
  // Noh's velocity field has a kink at the centre only; smooth quadrature is adequate.
  return std::make_shared<FieldIc>(std::make_shared<NohField>(s, c, P0), /*smooth=*/false);
}

}  // namespace hb
