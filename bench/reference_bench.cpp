// Micro-benchmarks of the exact references (foundation issue: 1e5 sample points "well under a
// second"). Exact Riemann solver on Sod (Toro test 1): one construction + 1e5 samples, and 1e5
// construct+sample(0) pairs as a mesh code's exact flux solver would call it; Sedov-Taylor
// (sedov scene: 3D, gamma 5/3, E = 1, rho0 = 1, t = 0.05): construction, and 1e5 radii.
#include <benchmark/benchmark.h>

#include "reference/riemann_exact.hpp"
#include "reference/sedov.hpp"

namespace {

constexpr int kPoints = 100000;

void BM_RiemannExact_Sod_Sample1e5(benchmark::State& state) {
  for (auto _ : state) {
    const hb::ref::RiemannExact rs(1.4, {1, 0, 1}, {0.125, 0, 0.1});
    double acc = 0;
    for (int i = 0; i < kPoints; ++i) acc += rs.sample(-2.5 + 5.0 * i / kPoints).rho;
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_RiemannExact_Sod_Sample1e5)->Unit(benchmark::kMillisecond);

void BM_RiemannExact_Sod_ConstructSample1e5(benchmark::State& state) {
  for (auto _ : state) {
    double acc = 0;
    for (int i = 0; i < kPoints; ++i) {
      // Slightly different states each time so nothing is hoisted out of the loop.
      const double d = 1e-6 * (i & 1023);
      const hb::ref::RiemannExact rs(1.4, {1 + d, 0, 1}, {0.125, d, 0.1});
      acc += rs.sample(0).P;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_RiemannExact_Sod_ConstructSample1e5)->Unit(benchmark::kMillisecond);

void BM_Sedov_Construct(benchmark::State& state) {
  for (auto _ : state) {
    const hb::ref::Sedov s(3, 5.0 / 3.0, 1, 1);
    benchmark::DoNotOptimize(s.xi0());
  }
}
BENCHMARK(BM_Sedov_Construct)->Unit(benchmark::kMillisecond);

void BM_Sedov_At1e5(benchmark::State& state) {
  const hb::ref::Sedov s(3, 5.0 / 3.0, 1, 1);
  const double t = 0.05, rmax = 1.2 * s.shock_radius(t);
  for (auto _ : state) {
    double acc = 0;
    for (int i = 0; i < kPoints; ++i) acc += s.at(rmax * i / kPoints, t).rho;
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}
BENCHMARK(BM_Sedov_At1e5)->Unit(benchmark::kMillisecond);

}  // namespace
