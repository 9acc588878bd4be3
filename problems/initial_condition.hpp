// Initial conditions and exact solutions, seen by solvers only through this interface.
// A solver never learns which problem it runs: it asks for cells or particles
// (problems/ic_builders.hpp) and gets an ElementSet.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "problems/vocabulary/state.hpp"

namespace hb {

struct Scene;

// Elements as the IC builders hand them to a solver: one per cell or particle.
struct ElementSet {
  std::vector<Vec3> x;         // cell centre or particle position
  std::vector<double> volume;  // cell volume or V = m/rho
  std::vector<double> mass;
  std::vector<Primitive> w;  // cell average (cells) or point value (particles)
  std::size_t size() const { return x.size(); }
};

// The exact (or reference) solution of a scene, when one exists.
class ExactSolution {
 public:
  virtual ~ExactSolution() = default;
  virtual Primitive at(const Vec3& x, double t) const = 0;
};

class InitialCondition {
 public:
  virtual ~InitialCondition() = default;
  virtual Primitive at(const Vec3& x) const = 0;  // point value at t = 0
  // Smooth ICs are cell-averaged by Gauss-Legendre quadrature; others by sub-sampling.
  virtual bool smooth() const { return false; }
  // Element-level changes after sampling, e.g. the Sedov energy put into the 4^d elements
  // nearest the centre. Works on cells and particles alike.
  virtual void finalize(ElementSet&, const Scene&) const {}
  // nullptr when the scene has no exact solution (KHI, blob...).
  virtual std::unique_ptr<ExactSolution> exact(const Scene&) const { return nullptr; }
  // Initial value of the passive scalar (effect "scalar") at a point: the concentration of the
  // scene's tracer fluid (KHI dense band, blob cloud material, RT upper fluid, ...); 0 by default.
  virtual double scalar(const Vec3&) const { return 0; }
  // Directions along which `at` varies, for stretched particle lattices: -1 none/many.
  virtual int stretch_axis() const { return -1; }
};

}  // namespace hb
