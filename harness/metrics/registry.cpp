// The metric registry: the names scenes ask for, bound to their kinds; validation of a scene's
// requests; evaluation of every requested metric plus the conservation errors at each output.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "harness/metrics/metric_kinds.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

using json = nlohmann::json;
using metrics::Q;
using namespace metrics;

Totals totals(const Snapshot& s, double gamma) {
  // Long-double sums: the totals of 1e5-1e6 elements must not add their own round-off (~1e-12 in
  // double) to the conservation errors they are meant to measure.
  long double m = 0, e = 0, p[3] = {0, 0, 0};
  for (std::size_t i = 0; i < s.size(); ++i) {
    m += s.mass[i];
    for (int a = 0; a < 3; ++a) p[a] += (long double)s.mass[i] * s.v[i][a];
    e += (long double)s.mass[i] *
         (s.u[i] + 0.5L * ((long double)s.v[i][0] * s.v[i][0] + (long double)s.v[i][1] * s.v[i][1] +
                           (long double)s.v[i][2] * s.v[i][2]));
  }
  Totals t;
  t.mass = (double)m;
  t.energy = (double)e;
  t.momentum = {(double)p[0], (double)p[1], (double)p[2]};
  return t;
}

const std::vector<MetricInfo>& metric_registry() {
  using C = const MetricContext&;
  static const std::vector<MetricInfo> m = {
      {"l1_density", "sum V|rho - rho_exact| / sum V (r_max: only r < r_max)", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_density", Q::rho, false); }},
      {"l1_pressure", "volume-weighted L1 of P", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_pressure", Q::P, false); }},
      {"l1_velocity", "volume-weighted L1 of |v - v_exact|", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_velocity", Q::v, false); }},
      {"l1_internal_energy", "volume-weighted L1 of u", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_internal_energy", Q::u, false); }},
      {"l1_rel_density", "mean over elements of |rho - rho_exact| / rho_exact (AREPO's measure)", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_rel_density", Q::rho, true); }},
      {"l1_rel_pressure", "mean over elements of |P - P_exact| / P_exact", true,
       [](C c, const json& p, json& o) { l1_metric(c, p, o, "l1_rel_pressure", Q::P, true); }},
      {"l1_vphi", "volume-weighted L1 of v_phi about the advected centre, whole box", true,
       [](C c, const json&, json& o) { l1_vphi(c, 0, o, "l1_vphi"); }},
      {"l1_vphi_r05", "the same over r < 0.5 (SWIFT's Gresho measure)", true,
       [](C c, const json&, json& o) { l1_vphi(c, 0.5, o, "l1_vphi_r05"); }},
      {"vphi_peak_retention",
       "max over radial bins (0.02) of mean v_phi, normalised by the exact binned alike; _raw / analytic peak", true,
       [](C c, const json& p, json& o) { vphi_peak(c, p, o); }},
      {"angular_momentum_err", "|L_z(t) - L_z(0)| / |L_z(0)| about the advected centre", false,
       [](C c, const json&, json& o) { angular_momentum(c, o); }},
      {"shock_position_err", "|x_shock - x_shock(exact sampled alike)|; _raw against the analytic position", true,
       [](C c, const json& p, json& o) { wave_metrics(c, p, o, true, false, false); }},
      {"contact_position_err", "the same for the contact", true,
       [](C c, const json& p, json& o) { wave_metrics(c, p, o, false, true, false); }},
      {"shock_width", "5-95% width of the shock in local mean spacings", true,
       [](C c, const json& p, json& o) { wave_metrics(c, p, o, true, false, true); }},
      {"contact_width", "5-95% width of the contact in local mean spacings", true,
       [](C c, const json& p, json& o) { wave_metrics(c, p, o, false, true, true); }},
      {"density_jump", "Sedov: max radial-bin mean density / exact binned alike; _raw / rho0", true,
       [](C c, const json& p, json& o) { sedov_metrics(c, p, o, "density_jump"); }},
      {"density_max", "largest single element density / rho0", false,
       [](C c, const json& p, json& o) { sedov_metrics(c, p, o, "density_max"); }},
      {"shock_radius_rel_err",
       "Sedov: half-height radius of the binned profile vs exact binned alike, / r_s; _raw vs r_s", true,
       [](C c, const json& p, json& o) { sedov_metrics(c, p, o, "shock_radius_rel_err"); }},
      {"l1_density_profile", "Sedov: volume-weighted L1 of rho for r < 1.2 r_s", true,
       [](C c, const json& p, json& o) { sedov_metrics(c, p, o, "l1_density_profile"); }},
      {"postshock_density", "Noh: mean rho over 0.3 r_s < r < 0.8 r_s", false,
       [](C c, const json&, json& o) { noh_density(c, o, false); }},
      {"central_density", "Noh: mean rho near the centre (wall heating)", false,
       [](C c, const json&, json& o) { noh_density(c, o, true); }},
      {"mode_amplitude", "KHI mode amplitude, McNally et al. 2012 eqs. 6-9", false,
       [](C c, const json&, json& o) { mode_amplitude(c, o); }},
      {"surviving_fraction", "mass with rho > 0.64 rho_cloud and T < 0.9 T_ambient / initial cloud mass", false,
       [](C c, const json&, json& o) {
         o["surviving_fraction"] = cloud_mass(c.scene, c.snap) / cloud_mass(c.scene, c.initial);
       }},
      {"velocity_max_over_cs", "max over elements of |v| / c_s", false,
       [](C c, const json&, json& o) { velocity_over_cs(c, o); }},
      {"mixing_layer",
       "Rayleigh-Taylor mixing layer: heights where the horizontal mean heavy fraction crosses 5% and 95%", false,
       [](C c, const json&, json& o) { mixing_layer(c, o); }},
      {"mixed_volume_fraction", "fraction of the volume with passive scalar 0.1 < c < 0.9 (KHI mixing)", false,
       [](C c, const json&, json& o) { mixed_volume(c, o); }},
      {"shear_wave_decay", "amplitude of v_y sin(kx) against its initial projection times exp(-nu k^2 t)", false,
       [](C c, const json&, json& o) { shear_wave_amplitude(c, o); }},
      {"pressure_deviation_max", "max |P/P0 - 1|", false, [](C c, const json&, json& o) { cold_flow(c, o, true); }},
      {"internal_energy_drift", "relative drift of the mass-weighted mean specific internal energy", false,
       [](C c, const json&, json& o) { cold_flow(c, o, false); }},
  };
  return m;
}

const std::vector<std::string>& series_metric_names() {
  static const std::vector<std::string> s = {"mode_growth_rate", "mode_amplitude_rel_err", "t_half"};
  return s;
}

void validate_metrics(const Scene& scene) {
  for (std::size_t i = 0; i < scene.metrics.size(); ++i) {
    const auto& name = scene.metrics[i].name;
    bool ok =
        std::any_of(metric_registry().begin(), metric_registry().end(), [&](auto& m) { return m.name == name; }) ||
        std::count(series_metric_names().begin(), series_metric_names().end(), name);
    if (!ok)
      throw ConfigError(scene.file, "metrics." + std::to_string(i),
                        "unknown metric '" + name + "' (see `hydrobench list`)");
    // Parameters: positive numbers with known names only.
    static const std::vector<std::string> allowed = {"bin", "r_max", "tau_kh"};
    for (auto& [k, v] : scene.metrics[i].params.items()) {
      const std::string path = "metrics." + std::to_string(i) + "." + k;
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
        throw ConfigError(scene.file, path, "unknown metric parameter; expected bin, r_max or tau_kh");
      if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0))
        throw ConfigError(scene.file, path, "expected a positive number, got " + v.dump());
    }
    for (auto& m : metric_registry())
      if (m.name == name && m.needs_exact && !scene.initial->exact(scene))
        throw ConfigError(scene.file, "metrics." + std::to_string(i),
                          "metric '" + name + "' needs an exact solution, which this scene has not");
  }
}

json evaluate_metrics(const MetricContext& ctx, json* errors) {
  json out = json::object();
  for (auto& req : ctx.scene.metrics)
    for (auto& m : metric_registry())
      if (m.name == req.name) {
        if (m.needs_exact && !ctx.exact) continue;
        try {
          if (ctx.snap.size() == 0)
            throw std::runtime_error("no elements in the domain (all have left through its boundaries)");
          m.eval(ctx, req.params, out);
        } catch (const std::exception& e) {
          if (!out.contains(req.name)) out[req.name] = nullptr;
          if (errors) (*errors)[req.name] = e.what();
        }
      }
  if (ctx.snap.size() == 0 || ctx.initial.size() == 0) {
    for (const char* k : {"mass_rel_err", "momentum_err", "energy_rel_err"}) out[k] = nullptr;
    if (errors) (*errors)["conservation"] = "no elements in the domain";
    return out;
  }
  // Conservation, every run (PROBLEMS.md definitions).
  const Totals a = totals(ctx.initial, ctx.scene.gamma), b = totals(ctx.snap, ctx.scene.gamma);
  double vmax = 0, cmax = 0;
  for (std::size_t i = 0; i < ctx.initial.size(); ++i) {
    vmax = std::max(vmax, norm(ctx.initial.v[i]));
    cmax = std::max(cmax, std::sqrt(ctx.scene.gamma * ctx.initial.P[i] / ctx.initial.rho[i]));
  }
  const double vref = vmax > 0 ? vmax : cmax;
  out["mass_rel_err"] = std::abs(b.mass - a.mass) / a.mass;
  out["momentum_err"] = norm(b.momentum - a.momentum) / (a.mass * vref);
  out["energy_rel_err"] = std::abs(b.energy - a.energy) / a.energy;
  return out;
}

}  // namespace hb
