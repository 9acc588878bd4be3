// Options and registration of `mfm` and `mfv`; the dimension is chosen when init() sees the scene.
#include "solvers/mfm/mfm.hpp"

#include "solvers/dimension_dispatch.hpp"
#include "solvers/mfm/meshless.hpp"
#include "solvers/mfm/settings.hpp"

namespace hb {

namespace mfm {

namespace {

OptionSpec spec(std::string key, OptionSpec::Type type, nlohmann::json def, std::string help) {
  OptionSpec s;
  s.key = std::move(key);
  s.type = type;
  s.default_value = std::move(def);
  s.help = std::move(help);
  return s;
}

}  // namespace

std::vector<OptionSpec> option_specs(FaceMotion motion) {
  using T = OptionSpec::Type;
  std::vector<OptionSpec> o;
  OptionSpec k = spec("kernel", T::choice, "cubic",
                      "smoothing kernel (solvers/common/kernels.hpp): cubic spline (thesis, GIZMO default), "
                      "quintic spline (H15 eq. 4), Wendland C2/C4 with the Dehnen & Aly 2012 correction");
  k.choices = {"cubic", "quintic", "wendland_c2", "wendland_c4"};
  o.push_back(k);
  OptionSpec n = spec("neighbours", T::real, 0,
                      "effective neighbour number V_d H^d sum W; 0 = the kernel's default (cubic 4/20/32 in "
                      "1D/2D/3D: thesis and GIZMO; quintic 6/40/64; Wendland C2 5/40/100, C4 6/60/200)");
  n.min = 0;
  n.max = 1000;
  o.push_back(n);
  OptionSpec cfl = spec("cfl", T::real, 0.3,
                        "Courant factor C of dt = C H_i / v_sig,i (thesis eqs. 3.17-3.18, H = kernel support "
                        "radius, v_sig = max_j c_i + c_j - min(0, v_ij . x_ij / r_ij)); global steps");
  cfl.min = 0;
  cfl.max = 1;
  cfl.min_exclusive = true;
  o.push_back(cfl);
  OptionSpec lim = spec("limiter", T::choice, "pairwise",
                        "slope limiting: pairwise = per-particle gradient limiter + H15 appendix B pairwise "
                        "limiter (GIZMO's scheme); gradient = per-particle limiter only; none = unlimited");
  lim.choices = {"pairwise", "gradient", "none"};
  o.push_back(lim);
  OptionSpec rs = spec("riemann", T::choice, "hllc",
                       "Riemann solver at the faces: HLLC (Toro ch. 10) with the exact solver (Toro ch. 4) "
                       "where the HLLC star state is unphysical, or the exact solver everywhere");
  rs.choices = {"hllc", "exact"};
  o.push_back(rs);
  OptionSpec order = spec("order", T::integer, 2,
                          "2: least-squares gradients, limited linear reconstruction and MUSCL-Hancock "
                          "half-step prediction; 1: first order (centre values at the faces)");
  order.min = 1;
  order.max = 2;
  o.push_back(order);
  o.push_back(spec("entropy_switch", T::boolean, true,
                   "energy-entropy (dual energy) switch of H15 §2.5: where the thermal energy from the total "
                   "energy is below 1% of the local kinetic energy and the flow is not shocked, take it from "
                   "adiabatic evolution instead (counted as entropy_switch_uses)"));
  OptionSpec q = spec("quadrature", T::choice, "midpoint",
                      "face point x_ij: midpoint (GIZMO's current choice) or x_i + h_i/(h_i+h_j)(x_j-x_i) "
                      "(H15 §2.3)");
  q.choices = {"midpoint", "h_weighted"};
  o.push_back(q);
  OptionSpec m = spec("masses", T::choice, "matched",
                      motion == FaceMotion::mfm
                          ? "initial particle masses: matched = m_i = rho(x_i) V_i with the kernel volume V_i "
                            "where the initial density is smooth over the kernel (an equal-mass glass differs "
                            "by its ~0.1% volume noise), equal masses elsewhere; equal = as built"
                          : "initial particle masses: matched = rho(x_i) V_i where the IC is smooth over the "
                            "kernel; equal = as built");
  m.choices = {"matched", "equal"};
  o.push_back(m);
  OptionSpec tol = spec("h_tolerance", T::real, 1e-4, "relative tolerance of the smoothing-length Newton solve");
  tol.min = 1e-12;
  tol.max = 0.1;
  o.push_back(tol);
  OptionSpec ps = spec("pair_fluxes", T::choice, "auto",
                       "stored: each pair's flux computed once and kept for both particles (more memory); "
                       "recomputed: computed identically from both sides; auto: stored in 1D/2D, recomputed "
                       "in 3D (keeps 3D under 1 KiB per particle). Both give bit-identical results");
  ps.choices = {"auto", "stored", "recomputed"};
  o.push_back(ps);
  return o;
}

Settings Settings::from(const SolverOptions& o, FaceMotion motion) {
  Settings s;
  s.motion = motion;
  s.kernel = kernel_from_name(o.choice("kernel"));
  s.neighbours = o.real("neighbours");
  s.cfl = o.real("cfl");
  const std::string lim = o.choice("limiter");
  s.limiter = lim == "pairwise" ? SlopeLimiter::pairwise : lim == "gradient" ? SlopeLimiter::gradient : SlopeLimiter::none;
  s.riemann = riemann::kind_from_name(o.choice("riemann"));
  s.order = o.integer("order");
  s.entropy_switch = o.boolean("entropy_switch");
  s.quadrature = o.choice("quadrature") == "h_weighted" ? Quadrature::h_weighted : Quadrature::midpoint;
  s.masses = o.choice("masses") == "equal" ? Masses::equal : Masses::matched;
  s.h_tolerance = o.real("h_tolerance");
  const std::string ps = o.choice("pair_fluxes");
  s.pair_storage = ps == "stored" ? 1 : ps == "recomputed" ? 0 : -1;
  return s;
}

}  // namespace mfm

SolverInfo mfm_info() {
  SolverInfo info;
  info.name = "mfm";
  info.description =
      "meshless finite mass (Hopkins 2015): kernel volume partition, least-squares gradients, pairwise-limited "
      "MUSCL-Hancock, HLLC at Lagrangian faces (no mass flux)";
  info.options = mfm::option_specs(mfm::FaceMotion::mfm);
  info.make = [] {
    return std::make_unique<DimensionDispatch>("mfm", [](const Scene& s, const SolverOptions& o) {
      return mfm::make_meshless(s.dim, mfm::Settings::from(o, mfm::FaceMotion::mfm));
    });
  };
  return info;
}

SolverInfo mfv_info() {
  SolverInfo info;
  info.name = "mfv";
  info.description =
      "meshless finite volume (Hopkins 2015): as mfm, but faces move with the interpolated particle velocity and "
      "HLLC mass fluxes change the particle masses";
  info.options = mfm::option_specs(mfm::FaceMotion::mfv);
  info.make = [] {
    return std::make_unique<DimensionDispatch>("mfv", [](const Scene& s, const SolverOptions& o) {
      return mfm::make_meshless(s.dim, mfm::Settings::from(o, mfm::FaceMotion::mfv));
    });
  };
  return info;
}

}  // namespace hb
