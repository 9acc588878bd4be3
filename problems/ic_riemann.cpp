// Riemann problems (Sod, Toro's tests, Einfeldt 1-2-3, LeBlanc): two uniform states separated at x0
// along one axis. The exact solution is Toro's (reference/riemann_exact.hpp).
#include "problems/ic_registry.hpp"
#include "reference/riemann_exact.hpp"

namespace hb {

namespace {

class RiemannExactSolution : public ExactSolution {
 public:
  RiemannExactSolution(int axis, double x0, double gamma, const Primitive& l, const Primitive& r)
      : axis_(axis), x0_(x0), l_(l), r_(r), rs_(gamma, {l.rho, l.v[axis], l.P}, {r.rho, r.v[axis], r.P}) {}
  Primitive at(const Vec3& x, double t) const override {
    if (t <= 0) return x[axis_] < x0_ ? l_ : r_;
    const auto s = rs_.sample((x[axis_] - x0_) / t);
    // Tangential velocity is carried by the contact: left state's left of it.
    const bool left = (x[axis_] - x0_) / t < rs_.u_star();
    Primitive w = left ? l_ : r_;
    w.rho = s.rho;
    w.v[axis_] = s.u;
    w.P = s.P;
    return w;
  }

 private:
  int axis_;
  double x0_;
  Primitive l_, r_;
  ref::RiemannExact rs_;
};

class RiemannIc : public InitialCondition {
 public:
  RiemannIc(int axis, double x0, double gamma, Primitive l, Primitive r)
      : axis_(axis), x0_(x0), gamma_(gamma), l_(l), r_(r) {}
  Primitive at(const Vec3& x) const override { return x[axis_] < x0_ ? l_ : r_; }
  std::unique_ptr<ExactSolution> exact(const Scene&) const override {
    return std::make_unique<RiemannExactSolution>(axis_, x0_, gamma_, l_, r_);
  }
  int stretch_axis() const override { return axis_; }

 private:
  int axis_;
  double x0_, gamma_;
  Primitive l_, r_;
};

}  // namespace

std::shared_ptr<const InitialCondition> make_riemann_ic(JsonReader& r, const Scene& s) {
  const int axis = (int)r.integer_or("axis", 0, 0, s.dim - 1);
  const double x0 = r.real("x0", s.box.lo[axis], s.box.hi[axis]);
  const Primitive l = r.state("left", s.dim), rt = r.state("right", s.dim);
  return std::make_shared<RiemannIc>(axis, x0, s.gamma, l, rt);
}

}  // namespace hb
