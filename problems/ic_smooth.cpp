// Uniform-background scenes with an exact solution at every time:
//  - a linear sound wave along the box diagonal, optionally on a bulk flow (Galilean invariance);
//  - a density pattern advected by a uniform flow in pressure equilibrium (cold_flow's sine,
//    the `square` test of Hopkins 2015 §4.4 / Saitoh & Makino 2013).
#include <cmath>

#include "problems/ic_registry.hpp"
#include "reference/sound_wave.hpp"

namespace hb {

namespace {

class SoundWaveField : public TimeField {
 public:
  SoundWaveField(const Scene& s, double rho0, double P0, double A, Vec3 bulk) : bulk_(bulk) {
    // A wave along the diagonal of the unit periodic box: k = 2 pi (1,..,1), wavelength 1/sqrt(d).
    for (int a = 0; a < s.dim; ++a) khat_[a] = 1 / std::sqrt((double)s.dim);
    wave_ = ref::SoundWave{rho0, P0, s.gamma, A, 1 / std::sqrt((double)s.dim)};
  }
  Primitive at(const Vec3& x, double t) const override {
    const double s = dot(khat_, x - t * bulk_);
    const auto q = wave_.at(s, t);
    Primitive w;
    w.rho = q.rho;
    w.P = q.P;
    w.v = q.u * khat_ + bulk_;
    return w;
  }

 private:
  Vec3 khat_{0, 0, 0}, bulk_;
  ref::SoundWave wave_{};
};

class AdvectedField : public TimeField {
 public:
  enum class Pattern { sine, square };
  AdvectedField(const Scene& s, Pattern p, double rho0, double amp, double P, Vec3 v)
      : scene_(s), p_(p), rho0_(rho0), amp_(amp), P_(P), v_(v) {}
  Primitive at(const Vec3& x, double t) const override {
    Vec3 y = x - t * v_;
    for (int a = 0; a < scene_.dim; ++a) {  // back into the periodic box
      const double L = scene_.box.length(a);
      y[a] -= L * std::floor((y[a] - scene_.box.lo[a]) / L);
    }
    Primitive w;
    w.P = P_;
    w.v = v_;
    if (p_ == Pattern::sine) {
      w.rho = rho0_ * (1 + amp_ * std::sin(2 * M_PI * (y[0] - scene_.box.lo[0]) / scene_.box.length(0)));
    } else {
      bool inside = true;
      for (int a = 0; a < scene_.dim; ++a) {
        const double c = 0.5 * (scene_.box.lo[a] + scene_.box.hi[a]);
        inside = inside && std::abs(y[a] - c) < 0.25 * scene_.box.length(a);
      }
      w.rho = inside ? amp_ * rho0_ : rho0_;
    }
    return w;
  }

 private:
  Scene scene_;
  Pattern p_;
  double rho0_, amp_, P_;
  Vec3 v_;
};

}  // namespace

std::shared_ptr<const InitialCondition> make_sound_wave_ic(JsonReader& r, const Scene& s) {
  for (int a = 0; a < s.dim; ++a)
    if (!s.boundary[a].periodic() || s.box.length(a) != 1.0) r.fail("type", "sound_wave needs the periodic unit box");
  const double rho0 = r.real("rho", 0, 1e300, true), P0 = r.real("P", 0, 1e300, true);
  const double A = r.real("amplitude", 0, 1e-2);
  const Vec3 bulk = r.vec_or("bulk_velocity", s.dim, {0, 0, 0});
  return std::make_shared<FieldIc>(std::make_shared<SoundWaveField>(s, rho0, P0, A, bulk), /*smooth=*/true);
}

std::shared_ptr<const InitialCondition> make_advected_ic(JsonReader& r, const Scene& s) {
  for (int a = 0; a < s.dim; ++a)
    if (!s.boundary[a].periodic()) r.fail("type", "advected patterns need a periodic box");
  const std::string pat = r.string("pattern", {"sine", "square"});
  const double rho0 = r.real("rho", 0, 1e300, true), P = r.real("P", 0, 1e300, true);
  // sine: rho0 (1 + amplitude sin(2 pi x / L)); square: amplitude * rho0 inside the central square.
  const double amp = r.real("amplitude", 0, 1e300);
  const Vec3 v = r.vec("velocity", s.dim);
  const auto p = pat == "sine" ? AdvectedField::Pattern::sine : AdvectedField::Pattern::square;
  if (p == AdvectedField::Pattern::sine && amp >= 1) r.fail("amplitude", "expected < 1 for a sine (positive density)");
  return std::make_shared<FieldIc>(std::make_shared<AdvectedField>(s, p, rho0, amp, P, v),
                                   p == AdvectedField::Pattern::sine);
}

}  // namespace hb
