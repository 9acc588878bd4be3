// Shear-flow scenes without an exact solution:
//  - the smooth Kelvin-Helmholtz set-up of McNally, Lyra & Passy 2012 (ApJS 201, 18), eqs. 1-4;
//  - a cloud in a supersonic wind (Agertz et al. 2007), in pressure equilibrium.
#include <cmath>

#include "problems/ic_registry.hpp"

namespace hb {

namespace {

class McNallyKhi : public InitialCondition {
 public:
  McNallyKhi(double rho1, double rho2, double U1, double U2, double L, double P, double amp)
      : rho1_(rho1), rho2_(rho2), U1_(U1), U2_(U2), L_(L), P_(P), amp_(amp) {}
  // McNally et al. eqs. 1-4: exponential profiles on [0,1/4), [1/4,1/2), [1/2,3/4), [3/4,1).
  static double profile(double y, double a1, double a2, double L) {
    const double am = 0.5 * (a1 - a2);
    if (y < 0.25) return a1 - am * std::exp((y - 0.25) / L);
    if (y < 0.5) return a2 + am * std::exp((0.25 - y) / L);
    if (y < 0.75) return a2 + am * std::exp((y - 0.75) / L);
    return a1 - am * std::exp((0.75 - y) / L);
  }
  Primitive at(const Vec3& x) const override {
    const double y = x[1] - std::floor(x[1]);
    Primitive w;
    w.rho = profile(y, rho1_, rho2_, L_);
    w.v = {profile(y, U1_, U2_, L_), amp_ * std::sin(4 * M_PI * x[0]), 0};
    w.P = P_;
    return w;
  }
  bool smooth() const override { return true; }
  int stretch_axis() const override { return 1; }
  // Tracer: the concentration of the dense band's fluid, (rho - rho1)/(rho2 - rho1).
  double scalar(const Vec3& x) const override {
    const double y = x[1] - std::floor(x[1]);
    return (profile(y, rho1_, rho2_, L_) - rho1_) / (rho2_ - rho1_);
  }

 private:
  double rho1_, rho2_, U1_, U2_, L_, P_, amp_;
};

class BlobIc : public InitialCondition {
 public:
  BlobIc(int dim, Vec3 c, double R, double chi, double rho, double P, double v_wind, int axis)
      : dim_(dim), c_(c), R_(R), chi_(chi), rho_(rho), P_(P), v_(v_wind), axis_(axis) {}
  Primitive at(const Vec3& x) const override {
    double r2 = 0;
    for (int a = 0; a < dim_; ++a) r2 += (x[a] - c_[a]) * (x[a] - c_[a]);
    Primitive w;
    w.P = P_;
    if (r2 < R_ * R_) {
      w.rho = chi_ * rho_;  // cloud at rest, chi times denser and colder
    } else {
      w.rho = rho_;
      w.v[axis_] = v_;
    }
    return w;
  }
  // Tracer: cloud material.
  double scalar(const Vec3& x) const override {
    double r2 = 0;
    for (int a = 0; a < dim_; ++a) r2 += (x[a] - c_[a]) * (x[a] - c_[a]);
    return r2 < R_ * R_ ? 1.0 : 0.0;
  }

 private:
  int dim_;
  Vec3 c_;
  double R_, chi_, rho_, P_, v_;
  int axis_;
};

}  // namespace

std::shared_ptr<const InitialCondition> make_kelvin_helmholtz_ic(JsonReader& r, const Scene& s) {
  if (s.dim != 2) r.fail("type", "kelvin_helmholtz is a 2D scene: set \"dimension\": 2");
  const double rho1 = r.real("rho1", 0, 1e300, true), rho2 = r.real("rho2", 0, 1e300, true);
  const double U1 = r.real("U1"), U2 = r.real("U2");
  const double L = r.real("L", 0, 1e300, true), P = r.real("P", 0, 1e300, true);
  const double amp = r.real("vy_amplitude");
  return std::make_shared<McNallyKhi>(rho1, rho2, U1, U2, L, P, amp);
}

std::shared_ptr<const InitialCondition> make_blob_ic(JsonReader& r, const Scene& s) {
  if (s.dim < 2) r.fail("type", "blob needs dimension 2 or 3");
  const Vec3 c = r.vec("centre", s.dim);
  const double R = r.real("radius", 0, 1e300, true);
  const double chi = r.real("density_contrast", 1, 1e300);
  const double rho = r.real("rho", 0, 1e300, true), P = r.real("P", 0, 1e300, true);
  const double mach = r.real("mach", 0, 1e300);
  const double v = mach * std::sqrt(s.gamma * P / rho);  // Mach of the ambient sound speed
  return std::make_shared<BlobIc>(s.dim, c, R, chi, rho, P, v, s.dim - 1);
}

}  // namespace hb
