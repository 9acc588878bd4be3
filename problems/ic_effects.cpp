// Initial conditions of the effects scenes (PROBLEMS.md "Effects scenes"):
//  - "stratified": two fluids joined by a smooth interface along the gravity axis, in hydrostatic
//    balance with the scene's gravity.uniform, optionally seeded: rayleigh_taylor (heavy above,
//    uniform-density layers, Hopkins 2015 §4.8 after Abel 2011) and hydrostatic_box (heavy below,
//    isothermal layers: convectively stable, no seed);
//  - "kelvin_helmholtz_lecoanet": the smooth double shear layer of Lecoanet et al. 2016 (MNRAS 455,
//    4274, §2, eqs. 8-11) with its passive scalar;
//  - "shear_wave": v_y = A sin(2 pi x / L) in a uniform periodic box; with kinematic viscosity nu the
//    exact solution decays as exp(-nu k^2 t) (a transverse wave is incompressible: no pressure response).
#include <cmath>

#include "problems/ic_registry.hpp"

namespace hb {

namespace {

// Two layers joined by the logistic step sigma(s) = 1 / (1 + e^-s), s = (y - y0)/Delta, along axis `a`
// (the gravity axis), in one of two forms:
//  - uniform_density (rayleigh_taylor): rho = rho1 + (rho2 - rho1) sigma(s), P from the hydrostatic
//    integral or PROBLEMS.md's "linear" form;
//  - isothermal (hydrostatic_box): T = P/rho = T1 + (T2 - T1) sigma(s), T1 = P0/rho1, T2 = P0/rho2 (so
//    rho jumps rho1 : rho2 across the interface at P0), P = P0 exp(g int_{y0}^{y} dy'/T), rho = P/T.
// Why isothermal for the stable box: within a uniform-density layer P falls with height at constant rho,
// so the entropy K = P/rho^gamma falls upward: Schwarzschild-unstable, the Brunt-Vaisala frequency
//   N^2 = |g| ((1/gamma) d ln P/dy - d ln rho/dy) = (|g|/gamma) d ln K/dy = -g^2 rho/(gamma P) < 0
// (gravity -|g| y; Schwarzschild 1906; Kippenhahn, Weigert & Weiss, Stellar Structure and Evolution,
// ch. 6, for a uniform composition): any noise convects, growing as e^{0.4 t} in the
// hydrostatic_box (measured on the mesh from a 1e-4 seed). With isothermal layers,
//   d ln K/dy = (1 - gamma) d ln P/dy + gamma d ln T/dy = (gamma - 1) |g|/T + gamma T'/T > 0
// everywhere (T' >= 0: the hot, light gas on top), so N^2 > 0: convectively stable, with N^2 =
// (1 - 1/gamma) g^2/T = 0.1 below (buoyancy period 2 pi/N = 20) and 0.05 above (28) in hydrostatic_box.
class Stratified : public InitialCondition {
 public:
  enum class Layers { uniform_density, isothermal };
  Stratified(int axis, Layers layers, double rho1, double rho2, double y0, double delta, double P0, double g,
             bool hydrostatic, double seed, double x_lo)
      : a_(axis),
        layers_(layers),
        rho1_(rho1),
        rho2_(rho2),
        y0_(y0),
        d_(delta),
        P0_(P0),
        g_(g),
        hydro_(hydrostatic),
        seed_(seed),
        xlo_(x_lo),
        T1_(P0 / rho1),
        T2_(P0 / rho2) {}
  double sigma(double y) const { return 1 / (1 + std::exp(-(y - y0_) / d_)); }
  double temperature(double y) const { return T1_ + (T2_ - T1_) * sigma(y); }  // P/rho, isothermal form
  // int_{y0}^{y} rho dy' = rho1 (y - y0) + (rho2 - rho1) Delta [ln(1 + e^s) - ln 2], s = (y - y0)/Delta.
  double column(double y) const {
    const double s = (y - y0_) / d_;
    const double softplus = s > 0 ? s + std::log1p(std::exp(-s)) : std::log1p(std::exp(s));
    return rho1_ * (y - y0_) + (rho2_ - rho1_) * d_ * (softplus - std::log(2.0));
  }
  // int_{y0}^{y} dy'/T in closed form: with u = e^s, 1/T = (u + 1)/(T2 u + T1), and
  // int (u + 1) du / (u (T2 u + T1)) = ln(u)/T1 + (1/T2 - 1/T1) ln(T2 u + T1), so
  //   I(y) = Delta [s/T1 + (1/T2 - 1/T1) (ln(T2 e^s + T1) - ln(T2 + T1))]
  // (ln(T2 e^s + T1) written as s + ln(T2 + T1 e^-s) for s > 0: no overflow, round-off accurate).
  double inverse_temperature_column(double y) const {
    const double s = (y - y0_) / d_;
    const double l = s > 0 ? s + std::log(T2_ + T1_ * std::exp(-s)) : std::log(T2_ * std::exp(s) + T1_);
    return d_ * (s / T1_ + (1 / T2_ - 1 / T1_) * (l - std::log(T2_ + T1_)));
  }
  Primitive at(const Vec3& x) const override {
    const double y = x[a_];
    Primitive w;
    if (layers_ == Layers::isothermal) {
      // dP/dy = g rho = g P/T exactly: P = P0 exp(g I(y)).
      w.P = P0_ * std::exp(g_ * inverse_temperature_column(y));
      w.rho = w.P / temperature(y);
    } else {
      w.rho = rho1_ + (rho2_ - rho1_) * sigma(y);
      // Hydrostatic: dP/dy = rho g exactly. The "linear" form P0 + g (y - y0) rho(y) of PROBLEMS.md
      // balances only a sharp interface: inside the layer it misses g (y - y0) rho'(y), up to 0.22 g
      // (rho2 - rho1), which a stable box would turn into flows of order 0.1 c_s.
      w.P = hydro_ ? P0_ + g_ * column(y) : P0_ + g_ * (y - y0_) * w.rho;
    }
    if (seed_ != 0 && y > y0_ - 0.2 && y < y0_ + 0.2) {
      // PROBLEMS.md's seed: delta [1 + cos(8 pi (x + 1/4))] [1 + cos(5 pi (y - 1/2))] for 0.3 < y < 0.7
      // (x from the box's low edge: two wavelengths across the 0.5-wide box, crests at x = 0, 1/4, 1/2).
      const double xx = x[0] - xlo_;
      w.v[a_] = seed_ * (1 + std::cos(8 * M_PI * (xx + 0.25))) * (1 + std::cos(5 * M_PI * (y - y0_)));
    }
    return w;
  }
  // The heavy-fluid fraction: (rho - rho1)/(rho2 - rho1) for uniform-density layers, the same step
  // sigma of T for isothermal ones.
  double scalar(const Vec3& x) const override { return sigma(x[a_]); }
  bool smooth() const override { return seed_ == 0; }
  int stretch_axis() const override { return a_; }
  std::unique_ptr<ExactSolution> exact(const Scene&) const override {
    if (seed_ != 0 || !hydro_) return nullptr;
    return std::make_unique<Static>(this);
  }

 private:
  class Static : public ExactSolution {
   public:
    explicit Static(const Stratified* s) : s_(s) {}
    Primitive at(const Vec3& x, double) const override { return s_->at(x); }

   private:
    const Stratified* s_;
  };
  int a_;
  Layers layers_;
  double rho1_, rho2_, y0_, d_, P0_, g_;
  bool hydro_;
  double seed_, xlo_, T1_, T2_;
};

// Lecoanet et al. 2016 §2: x in [0, 1), z in [0, 2) (our y), periodic; z1 = 0.5, z2 = 1.5.
//   u_x = u_flow [tanh((z - z1)/a) - tanh((z - z2)/a) - 1]                          (eq. 8)
//   u_z = A sin(2 pi x) [exp(-(z - z1)^2/sigma^2) + exp(-(z - z2)^2/sigma^2)]         (eq. 9)
//   rho = 1 + (Delta rho / rho0) (1/2) [tanh((z - z1)/a) - tanh((z - z2)/a)]           (eq. 10)
//   c   = (1/2) [tanh((z - z2)/a) - tanh((z - z1)/a) + 2]                               (eq. 11)
//   P = P0 uniform.
class LecoanetKhi : public InitialCondition {
 public:
  LecoanetKhi(double u, double a, double A, double sigma, double drho, double P0, double z1, double z2)
      : u_(u), a_(a), A_(A), s_(sigma), drho_(drho), P0_(P0), z1_(z1), z2_(z2) {}
  Primitive at(const Vec3& x) const override {
    const double z = x[1];
    const double t1 = std::tanh((z - z1_) / a_), t2 = std::tanh((z - z2_) / a_);
    Primitive w;
    w.rho = 1 + drho_ * 0.5 * (t1 - t2);
    w.v = {u_ * (t1 - t2 - 1),
           A_ * std::sin(2 * M_PI * x[0]) *
               (std::exp(-(z - z1_) * (z - z1_) / (s_ * s_)) + std::exp(-(z - z2_) * (z - z2_) / (s_ * s_))),
           0};
    w.P = P0_;
    return w;
  }
  double scalar(const Vec3& x) const override {
    const double z = x[1];
    return 0.5 * (std::tanh((z - z2_) / a_) - std::tanh((z - z1_) / a_) + 2);
  }
  bool smooth() const override { return true; }
  int stretch_axis() const override { return 1; }

 private:
  double u_, a_, A_, s_, drho_, P0_, z1_, z2_;
};

class ShearWave : public TimeField {
 public:
  ShearWave(double rho, double P, double A, double L, double x0, double nu)
      : rho_(rho), P_(P), A_(A), k_(2 * M_PI / L), x0_(x0), nu_(nu) {}
  Primitive at(const Vec3& x, double t) const override {
    Primitive w;
    w.rho = rho_;
    w.P = P_;
    w.v[1] = A_ * std::exp(-nu_ * k_ * k_ * t) * std::sin(k_ * (x[0] - x0_));
    return w;
  }

 private:
  double rho_, P_, A_, k_, x0_, nu_;
};

}  // namespace

std::shared_ptr<const InitialCondition> make_stratified_ic(JsonReader& r, const Scene& s) {
  if (s.dim < 2) r.fail("type", "stratified needs dimension 2 or 3 (gravity along the last axis)");
  if (!s.effect_params.gravity) r.fail("type", "stratified needs the effect \"gravity.uniform\" (its g sets P)");
  const int axis = s.dim - 1;
  const Vec3 g = s.effect_params.gravity->g;
  for (int d = 0; d < axis; ++d)
    if (g[d] != 0) r.fail("type", "stratified needs gravity along the last axis only");
  const double rho1 = r.real("rho_below", 0, 1e300, true), rho2 = r.real("rho_above", 0, 1e300, true);
  const double y0 = r.real("interface"), delta = r.real("width", 0, 1e300, true);
  const double P0 = r.real("P0", 0, 1e300, true);
  const std::string layers = r.string_or("layers", "uniform_density", {"uniform_density", "isothermal"});
  const std::string pform = r.string_or("pressure", "hydrostatic", {"hydrostatic", "linear"});
  if (layers == "isothermal" && pform != "hydrostatic")
    r.fail("pressure", "isothermal layers are hydrostatic by construction (P = P0 exp(g int dy/T))");
  const double seed = r.real_or("seed_amplitude", 0);
  auto ic = std::make_shared<Stratified>(
      axis, layers == "isothermal" ? Stratified::Layers::isothermal : Stratified::Layers::uniform_density, rho1, rho2,
      y0, delta, P0, g[axis], pform == "hydrostatic", seed, s.box.lo[0]);
  for (double y : {s.box.lo[axis], s.box.hi[axis]})
    if (!(ic->at(Vec3{s.box.lo[0], y, y}).P > 0)) r.fail("P0", "pressure must stay positive over the box");
  return ic;
}

std::shared_ptr<const InitialCondition> make_lecoanet_ic(JsonReader& r, const Scene& s) {
  if (s.dim != 2) r.fail("type", "kelvin_helmholtz_lecoanet is 2D");
  const double u = r.real("u_flow"), a = r.real("a", 0, 1e300, true), A = r.real("amplitude");
  const double sigma = r.real("sigma", 0, 1e300, true), drho = r.real("delta_rho", 0, 1e300);
  const double P0 = r.real("P0", 0, 1e300, true);
  const double z1 = r.real("z1"), z2 = r.real("z2");
  return std::make_shared<LecoanetKhi>(u, a, A, sigma, drho, P0, z1, z2);
}

std::shared_ptr<const InitialCondition> make_shear_wave_ic(JsonReader& r, const Scene& s) {
  if (!s.boundary[0].periodic()) r.fail("type", "shear_wave needs a periodic x axis");
  if (s.dim < 2) r.fail("type", "shear_wave needs dimension 2 or 3 (v_y varies along x)");
  const double rho = r.real("rho", 0, 1e300, true), P = r.real("P", 0, 1e300, true), A = r.real("amplitude");
  const double nu = s.effect_params.viscosity ? s.effect_params.viscosity->nu : 0.0;
  return std::make_shared<FieldIc>(std::make_shared<ShearWave>(rho, P, A, s.box.length(0), s.box.lo[0], nu),
                                   /*smooth=*/true);
}

}  // namespace hb
