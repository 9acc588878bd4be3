// Speed of the meshless solvers (Google Benchmark), on the set-ups MEASURED.md compares with SWIFT's
// GIZMO-MFM: gresho_g53 at 128^2 (t = 1), sedov_2d at 128^2 and sedov at 32^3 (t = 0.05), and the 1D
// Sod tube sod_toro1 at 900 (t = 0.2; SWIFT's GIZMO-MFM 1D: 1.1e6), each for mfm and for mfv.
//  - mfm_full_*: one iteration is the whole run to t_end, one thread, set-up (glass, first geometry)
//    outside the timing. Counters: particle_updates_per_cpu_s (particles x steps / process CPU s;
//    SWIFT's GIZMO-MFM here: 4.3-4.9e5 Gresho 2D, 1.9-2.3e5 Sedov 2D, 1.1e6 Sod 1D), steps (to t_end; SWIFT takes
//    16406 on the Gresho set-up), bytes_per_particle (state and scratch the solver holds).
//  - mfm_full_*_individual, mfv_full_*_individual: the same runs with timestep=individual (time bins,
//    issue 22; sedov_thesis at 64^3 too); the CPU-time ratio to the row without the suffix is what individual steps
//    save; `steps` counts system steps and particle_updates_per_cpu_s active-particle updates.
//  - mfm_step_*: one iteration is one time step; wall-time rows at 1 and 2 threads, whose ratio of
//    particle_updates_per_wall_s is the 2-thread speed-up.
// Run: ./bench --benchmark_filter=mfm
#include "bench/particle_bench.hpp"
#include "solvers/mfm/mfm.hpp"

namespace hb {
namespace {

const nlohmann::json defaults = nlohmann::json::object();
const nlohmann::json bins{{"timestep", "individual"}};

void mfm_full_gresho_g53_128(benchmark::State& s) { bench::full_run(s, mfm_info(), defaults, "gresho_g53", 128); }
void mfm_full_sedov_2d_128(benchmark::State& s) { bench::full_run(s, mfm_info(), defaults, "sedov_2d", 128); }
void mfm_full_sedov_3d_32(benchmark::State& s) { bench::full_run(s, mfm_info(), defaults, "sedov", 32); }
void mfm_full_sod_toro1_900(benchmark::State& s) { bench::full_run(s, mfm_info(), defaults, "sod_toro1", 900); }
void mfv_full_gresho_g53_128(benchmark::State& s) { bench::full_run(s, mfv_info(), defaults, "gresho_g53", 128); }
void mfv_full_sedov_2d_128(benchmark::State& s) { bench::full_run(s, mfv_info(), defaults, "sedov_2d", 128); }
void mfv_full_sedov_3d_32(benchmark::State& s) { bench::full_run(s, mfv_info(), defaults, "sedov", 32); }
void mfv_full_sod_toro1_900(benchmark::State& s) { bench::full_run(s, mfv_info(), defaults, "sod_toro1", 900); }
void mfm_full_sedov_2d_128_individual(benchmark::State& s) { bench::full_run(s, mfm_info(), bins, "sedov_2d", 128); }
void mfm_full_sedov_3d_32_individual(benchmark::State& s) { bench::full_run(s, mfm_info(), bins, "sedov", 32); }
void mfv_full_sedov_2d_128_individual(benchmark::State& s) { bench::full_run(s, mfv_info(), bins, "sedov_2d", 128); }
void mfv_full_sedov_3d_32_individual(benchmark::State& s) { bench::full_run(s, mfv_info(), bins, "sedov", 32); }
// The thesis' Sedov (the blast to 1/16 of the box side) at 64^3, where issue 22 asks for 8x.
void mfm_full_sedov_thesis_64(benchmark::State& s) { bench::full_run(s, mfm_info(), defaults, "sedov_thesis", 64); }
void mfv_full_sedov_thesis_64(benchmark::State& s) { bench::full_run(s, mfv_info(), defaults, "sedov_thesis", 64); }
void mfm_full_sedov_thesis_64_individual(benchmark::State& s) {
  bench::full_run(s, mfm_info(), bins, "sedov_thesis", 64);
}
void mfv_full_sedov_thesis_64_individual(benchmark::State& s) {
  bench::full_run(s, mfv_info(), bins, "sedov_thesis", 64);
}
void mfm_step_gresho_g53_128(benchmark::State& s) { bench::steps(s, mfm_info(), defaults, "gresho_g53", 128); }
void mfm_step_sedov_3d_32(benchmark::State& s) { bench::steps(s, mfm_info(), defaults, "sedov", 32); }

BENCHMARK(mfm_full_gresho_g53_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfm_full_sedov_2d_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfm_full_sedov_3d_32)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfm_full_sod_toro1_900)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfv_full_gresho_g53_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfv_full_sedov_2d_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfv_full_sedov_3d_32)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfv_full_sod_toro1_900)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfm_full_sedov_2d_128_individual)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfm_full_sedov_3d_32_individual)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfv_full_sedov_2d_128_individual)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfv_full_sedov_3d_32_individual)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfm_full_sedov_thesis_64)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfv_full_sedov_thesis_64)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfm_full_sedov_thesis_64_individual)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfv_full_sedov_thesis_64_individual)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(mfm_step_gresho_g53_128)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MinTime(2.0);
BENCHMARK(mfm_step_sedov_3d_32)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MinTime(2.0);

}  // namespace
}  // namespace hb
