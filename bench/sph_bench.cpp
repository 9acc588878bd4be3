// Speed of the SPH solver (Google Benchmark) on the set-ups MEASURED.md compares with SWIFT's SPHENIX:
// gresho_g53 at 128^2 (t = 1), sedov_2d at 128^2 and sedov at 32^3 (t = 0.05), for both formulations.
//  - sph_full_<formulation>_*: one iteration is the whole run to t_end, one thread, set-up (glass, first
//    density and force pass) outside the timing. Counters: particle_updates_per_cpu_s (particles x
//    steps / process CPU s; SWIFT's SPHENIX here: 4.4-4.6e5 Gresho 2D with 4091 steps, 2.6e5 Sedov
//    2D), steps, bytes_per_particle (state and scratch the solver holds).
//  - sph_full_psph_*_individual: the same runs with timestep=individual (time bins, issue 22); the
//    CPU-time ratio to the row without the suffix is what individual steps save; `steps` counts
//    system steps and particle_updates_per_cpu_s active-particle updates.
//  - sph_step_*: one iteration is one time step; wall-time rows at 1 and 2 threads, whose ratio of
//    particle_updates_per_wall_s is the 2-thread speed-up.
// Run: ./bench --benchmark_filter=sph
#include "bench/particle_bench.hpp"
#include "solvers/sph/sph.hpp"

namespace hb {
namespace {

const nlohmann::json psph{{"formulation", "psph"}}, tsph{{"formulation", "tsph"}};
const nlohmann::json psph_bins{{"formulation", "psph"}, {"timestep", "individual"}};

void sph_full_psph_gresho_g53_128(benchmark::State& s) { bench::full_run(s, sph_info(), psph, "gresho_g53", 128); }
void sph_full_psph_sedov_2d_128(benchmark::State& s) { bench::full_run(s, sph_info(), psph, "sedov_2d", 128); }
void sph_full_psph_sedov_3d_32(benchmark::State& s) { bench::full_run(s, sph_info(), psph, "sedov", 32); }
void sph_full_tsph_gresho_g53_128(benchmark::State& s) { bench::full_run(s, sph_info(), tsph, "gresho_g53", 128); }
void sph_full_tsph_sedov_2d_128(benchmark::State& s) { bench::full_run(s, sph_info(), tsph, "sedov_2d", 128); }
void sph_full_tsph_sedov_3d_32(benchmark::State& s) { bench::full_run(s, sph_info(), tsph, "sedov", 32); }
void sph_full_psph_sedov_2d_128_individual(benchmark::State& s) {
  bench::full_run(s, sph_info(), psph_bins, "sedov_2d", 128);
}
void sph_full_psph_sedov_3d_32_individual(benchmark::State& s) {
  bench::full_run(s, sph_info(), psph_bins, "sedov", 32);
}
void sph_step_psph_gresho_g53_128(benchmark::State& s) { bench::steps(s, sph_info(), psph, "gresho_g53", 128); }
void sph_step_psph_sedov_3d_32(benchmark::State& s) { bench::steps(s, sph_info(), psph, "sedov", 32); }

BENCHMARK(sph_full_psph_gresho_g53_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_psph_sedov_2d_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_psph_sedov_3d_32)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_tsph_gresho_g53_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_tsph_sedov_2d_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_tsph_sedov_3d_32)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_psph_sedov_2d_128_individual)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_psph_sedov_3d_32_individual)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_step_psph_gresho_g53_128)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MinTime(2.0);
BENCHMARK(sph_step_psph_sedov_3d_32)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MinTime(2.0);

}  // namespace
}  // namespace hb
