// Speed of the Cartesian solver (Google Benchmark): one iteration is one time step of a scene at a
// fixed resolution, set up once outside the timed loop. Counters:
//   cell_updates_per_cpu_s  cells x steps / process CPU seconds (all threads), Athena++'s
//                           "zone-cycles per CPU second" (MEASURED.md: 8.7e6 1D, 4.5e6 2D, 3.5e6 3D)
//   cell_updates_per_wall_s the same per wall second; its ratio between the /threads:2 and
//                           /threads:1 rows is the 2-thread speed-up
//   bytes_per_cell          memory the solver holds (state, half-step copy, primitives, scratch)
// Scenes: sod_toro1 at 1024 cells (long run: steps continue past t_end), kelvin_helmholtz at 256^2,
// the 3D sedov blast at 64^3. Run: ./bench --benchmark_filter=Cartesian
#include <benchmark/benchmark.h>
#include <omp.h>

#include "problems/scene_loader.hpp"
#include "solvers/cartesian/cartesian.hpp"
#include "solvers/cartesian/godunov.hpp"

namespace hb {
namespace {

void run_scene(benchmark::State& state, const char* scene_name, int n, bool wall) {
  const int threads = int(state.range(0));
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  SceneRequest r;
  r.name_or_path = scene_name;
  r.problems_dir = HB_SOURCE_DIR "/problems";
  r.n = n;
  const Scene scene = load_scene(r);
  const SolverOptions opts = SolverOptions::resolve(cartesian_info().options, nlohmann::json::object());
  auto solver = cartesian::make_solver(scene.dim);
  solver->init(scene, opts);
  const double cells = double(solver->view().size());
  for (auto _ : state) solver->advance(1e30);
  const StepStats st = solver->stats();
  state.counters[wall ? "cell_updates_per_wall_s" : "cell_updates_per_cpu_s"] =
      benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes_per_cell"] = double(st.bytes) / cells;
  state.counters["threads"] = threads;
  state.counters["hlle_fallbacks"] = double(st.counters.at("hlle_fallbacks"));
  state.SetItemsProcessed(std::int64_t(cells) * state.iterations());
  omp_set_num_threads(saved);
}

// CPU-time rows (process CPU of all threads, one thread) and wall-time rows for the speed-up.
void cartesian_sod_1d(benchmark::State& s) { run_scene(s, "sod_toro1", 1024, false); }
void cartesian_kh_2d(benchmark::State& s) { run_scene(s, "kelvin_helmholtz", 256, false); }
void cartesian_blast_3d(benchmark::State& s) { run_scene(s, "sedov", 64, false); }
void cartesian_kh_2d_wall(benchmark::State& s) { run_scene(s, "kelvin_helmholtz", 256, true); }
void cartesian_blast_3d_wall(benchmark::State& s) { run_scene(s, "sedov", 64, true); }

BENCHMARK(cartesian_sod_1d)->ArgName("threads")->Arg(1)->MeasureProcessCPUTime()->MinTime(1.0);
BENCHMARK(cartesian_kh_2d)->ArgName("threads")->Arg(1)->MeasureProcessCPUTime()->MinTime(1.0);
BENCHMARK(cartesian_blast_3d)->ArgName("threads")->Arg(1)->MeasureProcessCPUTime()->MinTime(2.0);
BENCHMARK(cartesian_kh_2d_wall)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MinTime(1.0);
BENCHMARK(cartesian_blast_3d_wall)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MinTime(2.0);

}  // namespace
}  // namespace hb
