// Speed of the SPH solver (Google Benchmark) on the set-ups MEASURED.md compares with SWIFT's SPHENIX:
// gresho_g53 at 128^2 (t = 1), sedov_2d at 128^2 and sedov at 32^3 (t = 0.05), for both formulations.
//  - sph_full_<formulation>_*: one iteration is the whole run to t_end, one thread, set-up (glass, first
//    density and force pass) outside the timing. Counters: particle_updates_per_cpu_s (particles x
//    steps / process CPU s; SWIFT's SPHENIX here: 4.4-4.6e5 Gresho 2D with 4091 steps, 2.6e5 Sedov
//    2D), steps, bytes_per_particle (state and scratch the solver holds).
//  - sph_step_*: one iteration is one time step; wall-time rows at 1 and 2 threads, whose ratio of
//    particle_updates_per_wall_s is the 2-thread speed-up.
// Run: ./bench --benchmark_filter=sph
#include <benchmark/benchmark.h>
#include <omp.h>

#include "problems/scene_loader.hpp"
#include "solvers/sph/sph.hpp"

namespace hb {
namespace {

std::unique_ptr<Solver> make_solver(const char* scene_name, int n, const char* formulation, Scene& scene) {
  SceneRequest r;
  r.name_or_path = scene_name;
  r.problems_dir = HB_SOURCE_DIR "/problems";
  r.n = n;
  scene = load_scene(r);
  const SolverInfo info = sph_info();
  const SolverOptions opts = SolverOptions::resolve(info.options, {{"formulation", formulation}});
  auto solver = info.make();
  solver->init(scene, opts);
  return solver;
}

void full_run(benchmark::State& state, const char* scene_name, int n, const char* formulation) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  std::int64_t steps = 0, updates = 0;
  double bytes = 0, particles = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Scene scene;
    auto solver = make_solver(scene_name, n, formulation, scene);
    particles = double(solver->view().size());
    state.ResumeTiming();
    while (solver->time() < scene.t_end) solver->advance(scene.t_end);
    const StepStats st = solver->stats();
    steps += st.steps;
    updates += st.element_updates;
    bytes = double(st.bytes) / particles;
  }
  state.counters["particle_updates_per_cpu_s"] = benchmark::Counter(double(updates), benchmark::Counter::kIsRate);
  state.counters["steps"] = double(steps) / double(state.iterations());
  state.counters["bytes_per_particle"] = bytes;
  state.counters["particles"] = particles;
  omp_set_num_threads(saved);
}

void steps(benchmark::State& state, const char* scene_name, int n, const char* formulation) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(int(state.range(0)));
  Scene scene;
  auto solver = make_solver(scene_name, n, formulation, scene);
  const double particles = double(solver->view().size());
  for (auto _ : state) solver->advance(1e30);
  state.counters["particle_updates_per_wall_s"] =
      benchmark::Counter(particles, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = double(state.range(0));
  state.counters["bytes_per_particle"] = double(solver->stats().bytes) / particles;
  omp_set_num_threads(saved);
}

void sph_full_psph_gresho_g53_128(benchmark::State& s) { full_run(s, "gresho_g53", 128, "psph"); }
void sph_full_psph_sedov_2d_128(benchmark::State& s) { full_run(s, "sedov_2d", 128, "psph"); }
void sph_full_psph_sedov_3d_32(benchmark::State& s) { full_run(s, "sedov", 32, "psph"); }
void sph_full_tsph_gresho_g53_128(benchmark::State& s) { full_run(s, "gresho_g53", 128, "tsph"); }
void sph_full_tsph_sedov_2d_128(benchmark::State& s) { full_run(s, "sedov_2d", 128, "tsph"); }
void sph_full_tsph_sedov_3d_32(benchmark::State& s) { full_run(s, "sedov", 32, "tsph"); }
void sph_step_psph_gresho_g53_128(benchmark::State& s) { steps(s, "gresho_g53", 128, "psph"); }
void sph_step_psph_sedov_3d_32(benchmark::State& s) { steps(s, "sedov", 32, "psph"); }

BENCHMARK(sph_full_psph_gresho_g53_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_psph_sedov_2d_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_psph_sedov_3d_32)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_tsph_gresho_g53_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_tsph_sedov_2d_128)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_full_tsph_sedov_3d_32)->Iterations(1)->MeasureProcessCPUTime()->Unit(benchmark::kSecond);
BENCHMARK(sph_step_psph_gresho_g53_128)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MinTime(2.0);
BENCHMARK(sph_step_psph_sedov_3d_32)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MinTime(2.0);

}  // namespace
}  // namespace hb
