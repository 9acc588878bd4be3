// Vortices in equilibrium: Gresho & Chan 1990 (profile as PROBLEMS.md / Hopkins 2015 §4.3) and the
// isentropic vortex of Yee et al. 2000. Both may ride on a bulk flow; the exact solution is the initial
// vortex advected with it (periodic images wrapped).
#include <cmath>

#include "problems/ic_registry.hpp"
#include "reference/gresho.hpp"
#include "reference/yee_vortex.hpp"

namespace hb {

namespace {

class VortexField : public TimeField {
 public:
  enum class Kind { gresho, yee };
  VortexField(Kind k, const Scene& s, Vec3 centre, Vec3 bulk, double rho0, double beta)
      : kind_(k), scene_(s), centre_(centre), bulk_(bulk), rho0_(rho0), beta_(beta) {}

  Primitive at(const Vec3& x, double t) const override {
    const Vec3 d = periodic_offset(scene_, x - (centre_ + t * bulk_));
    Primitive w;
    if (kind_ == Kind::gresho) {
      const double r = std::hypot(d[0], d[1]);
      const double vphi = ref::gresho_vphi(r);
      w.rho = rho0_;
      w.P = ref::gresho_pressure(r);
      w.v = r > 0 ? Vec3{-vphi * d[1] / r, vphi * d[0] / r, 0} : Vec3{0, 0, 0};
    } else {
      const auto y = ref::yee_vortex(d[0], d[1], beta_, scene_.gamma);
      w.rho = y.rho;
      w.P = y.P;
      w.v = {y.vx, y.vy, 0};
    }
    w.v = w.v + bulk_;
    return w;
  }

 private:
  Kind kind_;
  Scene scene_;  // geometry only: copied before the initial condition exists
  Vec3 centre_, bulk_;
  double rho0_, beta_;
};

void require_2d(JsonReader& r, const Scene& s) {
  if (s.dim != 2) r.fail("type", "this vortex is a 2D scene: set \"dimension\": 2");
}

}  // namespace

std::shared_ptr<const InitialCondition> make_gresho_ic(JsonReader& r, const Scene& s) {
  require_2d(r, s);
  const Vec3 c = r.vec("centre", s.dim);
  const Vec3 bulk = r.vec_or("bulk_velocity", s.dim, {0, 0, 0});
  // rho = 1: PROBLEMS.md's pressure profile balances v_phi^2/r for unit density only.
  auto f = std::make_shared<VortexField>(VortexField::Kind::gresho, s, c, bulk, 1.0, 0);
  return std::make_shared<FieldIc>(f, /*smooth=*/false);  // the v_phi cusp at r = 0.2 is sub-sampled
}

std::shared_ptr<const InitialCondition> make_yee_ic(JsonReader& r, const Scene& s) {
  require_2d(r, s);
  const Vec3 c = r.vec("centre", s.dim);
  const Vec3 bulk = r.vec_or("bulk_velocity", s.dim, {0, 0, 0});
  const double beta = r.real("beta", 0, 1e300, true);
  auto f = std::make_shared<VortexField>(VortexField::Kind::yee, s, c, bulk, 1, beta);
  return std::make_shared<FieldIc>(f, /*smooth=*/true);
}

}  // namespace hb
