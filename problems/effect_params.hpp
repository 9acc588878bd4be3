// The effects a scene can ask for by name, and the parsed parameters a Scene carries for them
// (DESIGN.md "Effects"):
//
//   "effects": ["hydro", "gravity.uniform", "scalar", "viscosity", "conduction"]
//   "effect_parameters": {"gravity.uniform": {"g": [0, -0.5]}, "viscosity": {"nu": 2e-5}, ...}
//
// This is scene vocabulary: which names exist and what each reads. Which solver implements which
// effect is the solver's own declaration (SolverInfo::effects, solvers/solver.hpp); the numerics that
// need no discretisation of their own are in solvers/effects/effects.hpp.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "problems/vocabulary/vec.hpp"

namespace hb {

struct Scene;

struct GravityParams {
  Vec3 g{0, 0, 0};  // constant acceleration
};
struct ScalarParams {
  int count = 1;                  // passive scalars (concentrations) carried by the flow; only 1 is implemented
  std::optional<double> uniform;  // a constant c everywhere instead of the IC's tracer (consistency tests)
};
struct ViscosityParams {
  double nu = 0;  // kinematic shear viscosity: stress = rho nu (grad v + grad v^T - 2/3 div v I)
};
struct ConductionParams {
  double chi = 0;  // thermal diffusivity: heat flux = -rho chi grad u (diffusion of specific energy)
};

// The parsed parameters of the effects a scene lists; an effect not listed stays empty.
struct EffectParams {
  std::optional<GravityParams> gravity;
  std::optional<ScalarParams> scalar;
  std::optional<ViscosityParams> viscosity;
  std::optional<ConductionParams> conduction;
  bool any_beyond_hydro() const { return gravity || scalar || viscosity || conduction; }
};

struct EffectInfo {
  std::string name;
  std::string help;
};

// Every effect name a scene may list, "hydro" first.
const std::vector<EffectInfo>& effect_registry();
const EffectInfo* find_effect(const std::string& name);

// Reads the scene's `effects` list (already in scene.effects) and its `effect_parameters` object into
// scene.effect_params. Unknown effect names, parameters of effects not listed, and unknown keys are
// ConfigErrors with the key path. `params` is the reader of `effect_parameters` (may be absent).
void parse_effect_parameters(const nlohmann::json* params, const std::string& file, Scene& scene);

}  // namespace hb
