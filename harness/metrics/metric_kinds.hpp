// The metric kinds, one file each (harness/metrics/): what registry.cpp binds to the names scenes
// ask for. Each writes one or more values (name, name_raw, ...) into `out`, as PROBLEMS.md defines
// them; they read only the snapshot, the scene and its exact solution.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "harness/metrics/tools.hpp"

namespace hb::metrics {

using json = nlohmann::json;

// norms.cpp: L1 norms against the exact solution, deviations of a state that should not change,
// the shear wave's projected amplitude.
enum class Q { rho, P, v, u };
void l1_metric(const MetricContext& c, const json& p, json& out, const std::string& name, Q q, bool relative);
void cold_flow(const MetricContext& c, json& out, bool pressure);
void velocity_over_cs(const MetricContext& c, json& out);
void shear_wave_amplitude(const MetricContext& c, json& out);

// shocks.cpp: wave positions and widths of Riemann problems, Sedov's and Noh's shocks.
void wave_metrics(const MetricContext& c, const json& p, json& out, bool want_shock, bool want_contact,
                  bool want_width);
void sedov_metrics(const MetricContext& c, const json& p, json& out, const std::string& which);
void noh_density(const MetricContext& c, json& out, bool central);

// vortices.cpp: the Gresho vortex's azimuthal velocity and angular momentum.
void l1_vphi(const MetricContext& c, double rmax, json& out, const std::string& name);
void vphi_peak(const MetricContext& c, const json& p, json& out);
void angular_momentum(const MetricContext& c, json& out);

// mixing.cpp: instabilities and mixing: the KHI mode amplitude, the RT mixing layer, the mixed
// volume of a passive scalar, the surviving mass of a cloud in a wind.
void mode_amplitude(const MetricContext& c, json& out);
void mixing_layer(const MetricContext& c, json& out);
void mixed_volume(const MetricContext& c, json& out);
double cloud_mass(const Scene& sc, const Snapshot& s);

}  // namespace hb::metrics
