#include "solvers/common/particle_base.hpp"

#include <algorithm>

#include "problems/vocabulary/errors.hpp"

namespace hb {

ElementSet ParticleBase::start_particles(const Scene& scene, int dim) {
  // The buffers are thick enough that what their far walls (mirror images, as any wall here) do never
  // reaches the box before t_end.
  BufferedParticles bp = build_particles_with_outflow_buffers(scene);
  measured_ = bp;
  measured_.e = {};
  dom_ = ParticleDomain::from_scene(bp.scene);
  double Lmax = 0;
  for (int a = 0; a < dim; ++a) Lmax = std::max(Lmax, dom_.L[a]);
  H_cap_ = 2 * Lmax;
  dt_floor_ = 1e-10 * scene.t_end;
  for (int c = 0; c < 125; ++c) {
    ImageTransform& t = xf_[c];
    t = ImageTransform{};
    for (int a = 0; a < dim; ++a) {
      const int d = ParticleDomain::image_digit(std::uint8_t(c), a);
      if (d < 3) continue;  // a periodic copy (or the particle itself): the state as it is
      t.mirror = true;
      const BoundarySide& side = d == 3 ? scene.boundary[a].lo : scene.boundary[a].hi;
      t.sx[a] = -1;
      if (side.kind == BoundaryKind::reflective) t.sv[a] = -1;
      if (side.kind == BoundaryKind::inflow) {
        t.inflow = true;
        t.inflow_state = side.inflow;
      }
    }
  }
  if (bp.e.size() < 2) throw ConfigError(scene.file, "n", "at least 2 particles");
  return std::move(bp.e);
}

void ParticleBase::first_supports(const ElementSet& e, double n_target, int dim) {
  const std::size_t n = e.size();
  H_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    H_[i] = std::min(H_cap_, std::pow(n_target * e.volume[i] / unit_ball_volume(dim), 1.0 / dim));
}

void ParticleBase::start_effects(const Scene& scene) {
  fx_ = scene.effect_params;
  gravity_ = fx_.gravity;
  diffusion_ = fx_.viscosity || fx_.conduction;
  scalar_ = fx_.scalar.has_value();
  sec_gravity_ = sec_scalar_ = sec_diffusion_ = 0;
  if (diffusion_) pair_diffusion_clock_.reserve();
  frozen_.clear();
}

void ParticleBase::freeze_wall_layer(const Scene& scene, int dim, double thickness) {
  frozen_.clear();
  if (!gravity_) return;
  for (int a = 0; a < dim; ++a) {
    if (gravity_->g[a] == 0) continue;
    const bool lo = scene.boundary[a].lo.kind == BoundaryKind::reflective;
    const bool hi = scene.boundary[a].hi.kind == BoundaryKind::reflective;
    for (std::size_t i = 0; i < x_.size(); ++i) {
      const double layer = thickness * H_[i];
      if ((lo && x_[i][a] - dom_.lo[a] < layer) || (hi && dom_.hi[a] - x_[i][a] < layer))
        frozen_.push_back(std::uint32_t(i));
    }
  }
  std::sort(frozen_.begin(), frozen_.end());
  frozen_.erase(std::unique(frozen_.begin(), frozen_.end()), frozen_.end());
}

void ParticleBase::start_scalar(const Scene& scene) {
  if (!scalar_) return;
  c_.resize(x_.size());
  for (std::size_t i = 0; i < x_.size(); ++i)
    c_[i] = fx_.scalar->uniform ? *fx_.scalar->uniform : scene.initial->scalar(x_[i]);
}

void ParticleBase::build_search_grid(CellGrid& grid, const std::vector<Vec3>& pos, const std::vector<double>& H) const {
  double hs = 0;
  for (std::size_t i = 0; i < pos.size(); ++i) hs += H[i];
  grid.build(dom_, pos, 0.6 * kSearchSlack * hs / double(pos.size()));
}

void ParticleBase::fail(std::size_t i, const char* quantity, double value) const {
  throw NumericalFailure({steps_, t_, std::int64_t(i), i < x_.size() ? x_[i] : Vec3{0, 0, 0}, quantity, value});
}

Snapshot ParticleBase::base_view(int dim, const std::vector<double>& H, std::vector<std::size_t>& shown) const {
  Snapshot s;
  s.time = t_;
  s.dim = dim;
  shown = measured_.shown(x_);
  s.resize(shown.size());
  for (std::size_t k = 0; k < shown.size(); ++k) {
    const std::size_t i = shown[k];
    s.x[k] = x_[i];
    s.mass[k] = m_[i];
    s.h[k] = H[i];
    s.id[k] = i;
  }
  if (scalar_) {
    s.scalar.resize(shown.size());
    for (std::size_t k = 0; k < shown.size(); ++k) s.scalar[k] = c_[shown[k]];
  }
  return s;
}

void ParticleBase::base_stats(StepStats& st) const {
  st.steps = steps_;
  st.element_updates = updates_;
  st.last_dt = dt_next_;
  st.counters["wall_reflections"] = wall_reflections_;
  if (gravity_) {
    st.phase_seconds["effect:gravity.uniform"] = sec_gravity_;
    st.counters["frozen_particles"] = std::int64_t(frozen_.size());
  }
  // A particle carries its scalar unchanged (SPH, MFM: no work); MFV moves tracer mass with its fluxes.
  if (scalar_) st.phase_seconds["effect:scalar"] = sec_scalar_;
  // Viscosity and conduction share one pair loop: listed together, each is charged half of it.
  const double share = (fx_.viscosity && fx_.conduction) ? 0.5 : 1.0;
  if (fx_.viscosity) st.phase_seconds["effect:viscosity"] = share * sec_diffusion_;
  if (fx_.conduction) st.phase_seconds["effect:conduction"] = share * sec_diffusion_;
}

std::size_t ParticleBase::base_bytes() const {
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return cap(x_) + cap(m_) + cap(H_) + cap(c_) + cap(frozen_);
}

void ParticleBase::save_base(Checkpoint& c, const std::string& pre, int dim,
                             const std::vector<std::int64_t>& counters) const {
  c.put_int(pre + "dim", dim);
  c.put_int(pre + "n", std::int64_t(x_.size()));
  c.put_scalar(pre + "time", t_);
  c.put_scalar(pre + "dt_next", dt_next_);
  c.put_int(pre + "steps", steps_);
  c.put_int(pre + "element_updates", updates_);
  c.put(pre + "counters", counters);
  put_vectors(c, pre + "x", x_);
  c.put(pre + "m", m_);
  c.put(pre + "H", H_);
  if (scalar_) c.put(pre + "scalar0", c_);
}

std::size_t ParticleBase::load_base(const Checkpoint& c, const std::string& pre, int dim, std::size_t ncounters,
                                    std::vector<std::int64_t>& counters) {
  if (c.integer(pre + "dim") != dim) throw ConfigError(c.file, pre + "dim", "a checkpoint of this dimension");
  const std::size_t n = std::size_t(c.integer(pre + "n"));
  t_ = c.scalar(pre + "time");
  dt_next_ = c.scalar(pre + "dt_next");
  steps_ = c.counter(pre + "steps");
  updates_ = c.counter(pre + "element_updates");
  counters = c.counters(pre + "counters");
  if (counters.size() != ncounters)
    throw ConfigError(c.file, pre + "counters", std::to_string(ncounters) + " counters");
  x_ = get_vectors(c, pre + "x", n);
  m_ = get_reals(c, pre + "m", n);
  H_ = get_reals(c, pre + "H", n);
  if (scalar_) c_ = get_reals(c, pre + "scalar0", n);
  return n;
}

void ParticleBase::put_vectors(Checkpoint& c, const std::string& key, const std::vector<Vec3>& v) {
  std::vector<double> o(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int a = 0; a < 3; ++a) o[3 * i + a] = v[i][a];
  c.put(key, std::move(o));
}

std::vector<Vec3> ParticleBase::get_vectors(const Checkpoint& c, const std::string& key, std::size_t n) {
  const auto& o = c.reals(key);
  if (o.size() != 3 * n) throw ConfigError(c.file, key, std::to_string(3 * n) + " values");
  std::vector<Vec3> v(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) v[i][a] = o[3 * i + a];
  return v;
}

std::vector<double> ParticleBase::get_reals(const Checkpoint& c, const std::string& key, std::size_t n) {
  const auto& o = c.reals(key);
  if (o.size() != n) throw ConfigError(c.file, key, std::to_string(n) + " values");
  return o;
}

}  // namespace hb
