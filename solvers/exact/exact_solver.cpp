#include "solvers/exact/exact_solver.hpp"

#include <cmath>

#include "problems/ic_builders.hpp"
#include "solvers/common/particle_sets.hpp"

namespace hb {

namespace {

struct Settings {
  bool particles = false;  // sample at the particle positions of the scene instead of the cell centres
};

const OptionTable<Settings>& option_table() {
  static const OptionTable<Settings> t = [] {
    OptionTable<Settings> o;
    o.choice("layout", &Settings::particles, {{"cells", false}, {"particles", true}},
             "where to sample: cells | particles");
    return o;
  }();
  return t;
}

class ExactSolver : public Solver {
 public:
  std::string_view name() const override { return "exact"; }
  void init(const Scene& scene, const SolverOptions& opt) override {
    scene_ = scene;
    exact_ = scene.initial->exact(scene);
    if (!exact_)
      throw ConfigError(scene.file, "initial.type",
                        "scene '" + scene.name + "' has no exact solution for the exact pseudo-solver");
    elements_ = option_table().settings(opt).particles ? build_particles(scene) : build_cells(scene);
    // The initial state is the sampled IC itself (cell averages, the Sedov energy deposit), as for any
    // solver; later times are the exact solution at the element positions.
    initial_ = elements_;
  }
  double advance(double t_stop) override {
    t_ = t_stop;
    ++stats_.steps;
    stats_.element_updates += (std::int64_t)elements_.size();
    return t_;
  }
  double time() const override { return t_; }
  Snapshot view() const override {
    Snapshot s;
    s.time = t_;
    s.dim = scene_.dim;
    s.resize(elements_.size());
    for (std::size_t i = 0; i < elements_.size(); ++i) {
      const Primitive w = t_ > 0 ? exact_->at(elements_.x[i], t_) : initial_.w[i];
      s.x[i] = elements_.x[i];
      s.v[i] = w.v;
      s.volume[i] = elements_.volume[i];  // elements stay where they were sampled
      s.rho[i] = w.rho;
      s.mass[i] = w.rho * s.volume[i];
      s.P[i] = w.P;
      s.u[i] = w.P / ((scene_.gamma - 1) * w.rho);
      s.h[i] = std::pow(s.volume[i], 1.0 / scene_.dim);
      s.id[i] = i;
    }
    return s;
  }
  StepStats stats() const override { return stats_; }
  void save(Checkpoint& c) const override {
    c.put_scalar("exact/time", t_);
    c.put_int("exact/steps", stats_.steps);
  }
  void load(const Checkpoint& c) override {
    t_ = c.scalar("exact/time");
    stats_.steps = c.counter("exact/steps");
  }

 private:
  Scene scene_;
  std::unique_ptr<ExactSolution> exact_;
  ElementSet elements_, initial_;
  double t_ = 0;
  StepStats stats_;
};

}  // namespace

SolverInfo exact_info() {
  SolverInfo info;
  info.name = "exact";
  info.description = "pseudo-solver: the scene's exact solution sampled at cell centres (or particle positions)";
  info.options = option_table().specs();
  // The reference solution is what it is whatever the physics: every effect a scene may list.
  for (auto& e : effect_registry()) info.effects.push_back(e.name);
  info.make = [] { return std::make_unique<ExactSolver>(); };
  return info;
}

}  // namespace hb
