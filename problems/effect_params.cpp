// The effect names a scene may list and the parsing of its effect parameters (effect_params.hpp).
#include "problems/effect_params.hpp"

#include <algorithm>

#include "problems/json_reader.hpp"
#include "problems/scene.hpp"

namespace hb {

const std::vector<EffectInfo>& effect_registry() {
  static const std::vector<EffectInfo> r = {
      {"hydro", "Euler hydrodynamics (always on)"},
      {"gravity.uniform", "constant acceleration g with the energy source rho v.g; parameters {\"g\": [..]}"},
      {"scalar",
       "one passive scalar (concentration) advected with the mass flux (meshes, MFV) or carried by particles (MFM, "
       "SPH); the IC gives c"},
      {"viscosity", "explicit Navier-Stokes shear viscosity; parameters {\"nu\": kinematic viscosity}"},
      {"conduction", "explicit thermal diffusion of the specific internal energy; parameters {\"chi\": diffusivity}"},
  };
  return r;
}

const EffectInfo* find_effect(const std::string& name) {
  for (auto& e : effect_registry())
    if (e.name == name) return &e;
  return nullptr;
}

namespace {

std::string effect_names() {
  std::string s;
  for (auto& e : effect_registry()) s += (s.empty() ? "" : ", ") + e.name;
  return s;
}

}  // namespace

void parse_effect_parameters(const nlohmann::json* params, const std::string& file, Scene& scene) {
  EffectParams p;
  bool hydro = false;
  for (std::size_t i = 0; i < scene.effects.size(); ++i) {
    const std::string& n = scene.effects[i];
    const std::string path = "effects." + std::to_string(i);
    if (!find_effect(n)) throw ConfigError(file, path, "unknown effect '" + n + "'; known: " + effect_names());
    if (std::count(scene.effects.begin(), scene.effects.end(), n) > 1)
      throw ConfigError(file, path, "effect '" + n + "' listed twice");
    hydro = hydro || n == "hydro";
  }
  if (!hydro) throw ConfigError(file, "effects", "the list must contain \"hydro\" (every solver is a hydro solver)");
  auto listed = [&](const std::string& n) {
    return std::find(scene.effects.begin(), scene.effects.end(), n) != scene.effects.end();
  };
  nlohmann::json empty = nlohmann::json::object();
  const nlohmann::json& pj = params ? *params : empty;
  JsonReader r(pj, file, "effect_parameters");
  for (auto& [k, v] : pj.items())
    if (!listed(k))
      throw ConfigError(file, "effect_parameters." + k,
                        "parameters of an effect the scene does not list in \"effects\" (or an unknown effect)");
  if (listed("gravity.uniform")) {
    JsonReader g = r.child("gravity.uniform");
    p.gravity = GravityParams{g.vec("g", scene.dim)};
    g.finish();
  }
  if (listed("scalar")) {
    ScalarParams s;
    if (r.has("scalar")) {
      JsonReader c = r.child("scalar");
      s.count = (int)c.integer_or("count", 1, 1, 1);
      if (c.has("uniform")) s.uniform = c.real("uniform");
      c.finish();
    }
    p.scalar = s;
  }
  if (listed("viscosity")) {
    JsonReader c = r.child("viscosity");
    p.viscosity = ViscosityParams{c.real("nu", 0, 1e300)};
    c.finish();
  }
  if (listed("conduction")) {
    JsonReader c = r.child("conduction");
    p.conduction = ConductionParams{c.real("chi", 0, 1e300)};
    c.finish();
  }
  r.finish();
  scene.effect_params = p;
}

}  // namespace hb
