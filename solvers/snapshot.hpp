// The solver-neutral view of a state: one element per cell or particle.
// Metrics and output read only this, so every metric serves every solver.
#pragma once
#include <cstdint>
#include <vector>

#include "problems/vocabulary/vec.hpp"

namespace hb {

struct Snapshot {
  double time = 0;
  int dim = 1;
  std::vector<Vec3> x;         // position (cell centre / particle / mesh generator)
  std::vector<Vec3> v;         // velocity
  std::vector<double> volume;  // cell volume, or m/rho for particles
  std::vector<double> mass;
  std::vector<double> rho;
  std::vector<double> P;
  std::vector<double> u;          // specific internal energy
  std::vector<double> h;          // length scale: smoothing length or cell size
  std::vector<std::uint64_t> id;  // stable element identity
  std::vector<double> scalar;     // passive scalar c (effect "scalar"); empty when the run has none
  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) {
    x.resize(n);
    v.resize(n);
    volume.resize(n);
    mass.resize(n);
    rho.resize(n);
    P.resize(n);
    u.resize(n);
    h.resize(n);
    id.resize(n);
  }
};

}  // namespace hb
