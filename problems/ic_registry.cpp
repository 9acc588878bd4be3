#include "problems/ic_registry.hpp"

#include <cmath>

namespace hb {

const std::vector<IcType>& ic_types() {
  static const std::vector<IcType> types = {
      {"riemann", "1D Riemann problem along an axis: x0, left, right states (exact: Toro ch. 4)", make_riemann_ic},
      {"gresho", "Gresho-Chan vortex with optional bulk velocity (exact: stationary, advected)", make_gresho_ic},
      {"yee_vortex", "isentropic vortex, Yee et al. 2000 (exact: advected)", make_yee_ic},
      {"sedov", "Sedov-Taylor blast: energy in the 4^d elements nearest the centre (Kamm & Timmes 2007)",
       make_sedov_ic},
      {"noh", "Noh 1987 implosion (exact)", make_noh_ic},
      {"kelvin_helmholtz", "smooth Kelvin-Helmholtz of McNally, Lyra & Passy 2012", make_kelvin_helmholtz_ic},
      {"blob", "cloud in a supersonic wind, Agertz et al. 2007", make_blob_ic},
      {"sound_wave", "linear acoustic wave along the box diagonal (exact: linear theory)", make_sound_wave_ic},
      {"advected", "a density pattern (sine or square) advected by a uniform flow in pressure equilibrium",
       make_advected_ic},
      {"stratified",
       "two fluids joined smoothly along the gravity axis in hydrostatic balance (Rayleigh-Taylor, hydrostatic box)",
       make_stratified_ic},
      {"kelvin_helmholtz_lecoanet", "smooth double shear layer with a passive scalar, Lecoanet et al. 2016",
       make_lecoanet_ic},
      {"shear_wave", "transverse velocity wave decaying by viscosity (exact: exp(-nu k^2 t))", make_shear_wave_ic},
  };
  return types;
}

namespace {
class FieldExact : public ExactSolution {
 public:
  explicit FieldExact(std::shared_ptr<const TimeField> f) : f_(std::move(f)) {}
  Primitive at(const Vec3& x, double t) const override { return f_->at(x, t); }

 private:
  std::shared_ptr<const TimeField> f_;
};
}  // namespace

std::unique_ptr<ExactSolution> FieldIc::exact(const Scene&) const { return std::make_unique<FieldExact>(f_); }

Vec3 periodic_offset(const Scene& scene, Vec3 d) {
  for (int a = 0; a < scene.dim; ++a) {
    if (!scene.boundary[a].periodic()) continue;
    const double L = scene.box.length(a);
    d[a] -= L * std::round(d[a] / L);
  }
  return d;
}

}  // namespace hb
