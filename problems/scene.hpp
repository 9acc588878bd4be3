// Scene: everything a problem is (DESIGN.md "Data flow"), independent of any solver.
// Loaded from problems/<name>.json by problems/scene_loader, validated there.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "problems/effect_params.hpp"
#include "problems/initial_condition.hpp"
#include "problems/vocabulary/state.hpp"

namespace hb {

enum class BoundaryKind { periodic, reflective, outflow, inflow };

struct BoundarySide {
  BoundaryKind kind = BoundaryKind::periodic;
  Primitive inflow;  // the fixed state of an inflow side
};

struct AxisBoundary {
  BoundarySide lo, hi;
  bool periodic() const { return lo.kind == BoundaryKind::periodic; }
};

struct Box {
  Vec3 lo{0, 0, 0}, hi{1, 1, 1};
  double length(int axis) const { return hi[axis] - lo[axis]; }
};

struct MetricRequest {
  std::string name;
  nlohmann::json params = nlohmann::json::object();  // metric-specific parameters (bin width, radius...)
};

struct Scene {
  std::string name;         // e.g. "gresho_boost"
  std::string file;         // path it was loaded from (for error messages)
  std::string parent;       // scene it derives from, "" if none
  std::string description;  // one line
  std::string source;       // where the numbers come from
  int dim = 1;
  Box box;
  std::array<AxisBoundary, 3> boundary;
  double gamma = 5.0 / 3.0;
  std::vector<std::string> effects{"hydro"};
  EffectParams effect_params;  // parameters of the listed effects (problems/effect_params.hpp)
  double t_end = 1;
  std::vector<double> outputs;               // output times, ascending, last == t_end
  std::vector<double> outputs_beyond_t_end;  // listed outputs this tier's t_end does not reach
  std::string tier = "quick";
  int n = 0;  // elements along x (cells: per axis scales with the box; particles: see ic)
  std::uint64_t seed = 1;
  std::string particle_lattice = "glass";  // glass | lattice | equal_volume ... (solvers/common/particle_sets.cpp)
  std::string mesh_points = "lattice";     // moving-mesh generators: lattice | polar (problems/mesh_points.cpp)
  std::vector<MetricRequest> metrics;
  std::shared_ptr<const InitialCondition> initial;
  nlohmann::json effective;  // the full effective scene JSON after parents and overrides

  // Cells per axis of a uniform mesh with cubic cells: n along x, the box shape fixes the others.
  std::array<int, 3> grid_shape() const;
  double volume() const;  // box length, area or volume in `dim` dimensions
  bool all_periodic() const;
};

}  // namespace hb
