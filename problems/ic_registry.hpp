// Initial-condition types by name: the "initial" object of a scene file names its "type" and the
// builder reads the remaining keys. Adding a scene type = one builder + one line in ic_registry.cpp.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "problems/json_reader.hpp"
#include "problems/scene.hpp"

namespace hb {

// The scene is complete except for `initial` when a builder runs (dim, box, gamma are set).
using IcBuilder = std::function<std::shared_ptr<const InitialCondition>(JsonReader&, const Scene&)>;

struct IcType {
  std::string name;
  std::string help;
  IcBuilder build;
};

const std::vector<IcType>& ic_types();

// Builders, one per file (problems/ic_*.cpp).
std::shared_ptr<const InitialCondition> make_riemann_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_gresho_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_yee_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_sedov_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_noh_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_kelvin_helmholtz_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_blob_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_sound_wave_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_advected_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_stratified_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_lecoanet_ic(JsonReader&, const Scene&);
std::shared_ptr<const InitialCondition> make_shear_wave_ic(JsonReader&, const Scene&);

// Many scenes are known at every time (vortices, waves, advected patterns): the IC is the field at
// t = 0 and the exact solution the field at t. FieldIc wraps such a field.
class TimeField {
 public:
  virtual ~TimeField() = default;
  virtual Primitive at(const Vec3& x, double t) const = 0;
};

class FieldIc : public InitialCondition {
 public:
  FieldIc(std::shared_ptr<const TimeField> f, bool smooth, int stretch_axis = -1)
      : f_(std::move(f)), smooth_(smooth), stretch_(stretch_axis) {}
  Primitive at(const Vec3& x) const override { return f_->at(x, 0); }
  bool smooth() const override { return smooth_; }
  int stretch_axis() const override { return stretch_; }
  std::unique_ptr<ExactSolution> exact(const Scene&) const override;

 private:
  std::shared_ptr<const TimeField> f_;
  bool smooth_;
  int stretch_;
};

// Shortest periodic image of d along each periodic axis of the scene.
Vec3 periodic_offset(const Scene& scene, Vec3 d);

}  // namespace hb
