// The moving Voronoi mesh solver through the harness, at resolutions ctest can afford: AREPO's own
// bounds where they are cheap (sod_arepo at 128, gresho_boost at 40^2), the thesis Sod bound,
// conservation to round-off over 200 steps of periodic runs in 1D, 2D and 3D, mesh motion, restarts
// that continue bit-identically, and the first-order scheme failing the Sod and Gresho bounds.
#include <gtest/gtest.h>

#include <tuple>

#include <cmath>
#include <omp.h>

#include <filesystem>

#include "harness/metrics.hpp"
#include "harness/paths.hpp"
#include "harness/registry.hpp"
#include "harness/runner.hpp"
#include "problems/ic_builders.hpp"
#include "problems/scene_loader.hpp"
#include "solvers/voronoi/moving_mesh.hpp"
#include "tests/support/fit.hpp"
#include "tests/support/snapshot_checks.hpp"
#include "tests/support/solvers.hpp"

namespace hb {
namespace {

namespace fs = std::filesystem;

// One thread: these small meshes gain nothing from two, and ctest runs test binaries side by side.
// (Thread-count independence has its own test below.)
[[maybe_unused]] const int kSingleThread = [] {
  omp_set_num_threads(1);
  return 1;
}();

RunResult run_voronoi(const std::string& scene, int n, std::vector<std::string> opts = {},
                      std::vector<std::string> sets = {}) {
  RunResult res = run(testing_support::request("voronoi", scene, n, std::move(opts), std::move(sets)));
  EXPECT_EQ(res.status, "completed") << scene << " " << n << ": " << res.results["error"];
  return res;
}

double m(const RunResult& r, const std::string& name, double t = -1) {
  const double v = metric(r, name, t);
  EXPECT_TRUE(std::isfinite(v)) << "no metric " << name;
  return v;
}

TEST(VoronoiPhysics, SodArepoBounds) {
  const RunResult r = run_voronoi("sod_arepo", 128);
  const double bound = 2.0 / 128;
  EXPECT_LE(m(r, "l1_rel_density"), bound);
  EXPECT_LE(m(r, "l1_rel_pressure"), bound);
  EXPECT_LE(m(r, "l1_velocity"), bound);
}

TEST(VoronoiPhysics, SodThesisAndFirstOrderFails) {
  EXPECT_LE(m(run_voronoi("sod", 320), "l1_density"), 2.5e-3);
  EXPECT_GT(m(run_voronoi("sod", 320, {"order=1"}), "l1_density"), 2.5e-3);
}

TEST(VoronoiPhysics, GreshoBoostArepoBound40) {
  const RunResult r = run_voronoi("gresho_boost", 40);
  const double bound = 0.03;
  EXPECT_LE(m(r, "l1_density"), bound);
  EXPECT_LE(m(r, "l1_vphi"), bound);
  EXPECT_LE(m(r, "l1_internal_energy"), bound);
  EXPECT_LE(m(r, "mass_rel_err"), 1e-12);
  EXPECT_LE(m(r, "energy_rel_err"), 1e-12);
  // The first-order scheme must fail it (measured 0.199 on the polar start).
  EXPECT_GT(m(run_voronoi("gresho_boost", 40, {"order=1"}), "l1_vphi"), bound);
}

TEST(VoronoiPhysics, GreshoFirstOrderFailsRetention) {
  // The bound is normalised retention >= 0.85 at 64^2, t = 2.5; first order fails it.
  const RunResult r = run_voronoi("gresho", 64, {"order=1"}, {"t_end=2.5", "outputs=[2.5]"});
  EXPECT_LT(m(r, "vphi_peak_retention"), 0.85);
}

// Issue 6: sound_wave 2D fitted order >= 1.8 (l1_density 1.58e-8, 3.94e-9, 9.33e-10 at 32, 64, 128:
// 2.04); first order (2.54e-7, 1.43e-7: 0.83)
// stays below it.
TEST(VoronoiPhysics, SoundWave2DSecondOrder) {
  const std::vector<int> n{32, 64, 128};
  std::vector<double> e, e1;
  for (int k : n) e.push_back(m(run_voronoi("sound_wave_2d", k), "l1_density"));
  EXPECT_GE(testing_support::fitted_order(n, e), 1.8);
  for (int k : {32, 64}) e1.push_back(m(run_voronoi("sound_wave_2d", k, {"order=1"}), "l1_density"));
  EXPECT_LT(testing_support::fitted_order({32, 64}, e1), 1.8);
}

// Issue 6's Sedov bounds at 32^3 (normalised jump >= 0.75, shock radius within 5%), here at 16^3 for
// CI (measured 0.917 / +1.40%; 32^3 in the report tiers: 0.930 / +3.91%); first order fails the
// radius (0.768 / +13.8%).
TEST(VoronoiPhysics, SedovBoundsAndFirstOrderFails) {
  const RunResult r = run_voronoi("sedov", 16);
  EXPECT_GE(m(r, "density_jump"), 0.75);
  EXPECT_LE(std::abs(m(r, "shock_radius_rel_err")), 0.05);
  const RunResult o = run_voronoi("sedov", 16, {"order=1"});
  EXPECT_TRUE(m(o, "density_jump") < 0.75 || std::abs(m(o, "shock_radius_rel_err")) > 0.05);
}

// `shaping_sound_speed=coldest` (docs/voronoi.md): the drift of a hot cell no longer outruns its colder
// neighbours, so the drained cells at the blast centre stop setting the global step. At 16^3 the
// default takes 124 steps, coldest 39 (0.911 / +1.59%); the same bounds hold and the steps must fall
// to below half, which an option that is parsed but not applied would fail.
TEST(VoronoiPhysics, ColdestShapingSpeedKeepsSedovBoundsInFewerSteps) {
  const RunResult d = run_voronoi("sedov", 16);
  const RunResult c = run_voronoi("sedov", 16, {"shaping_sound_speed=coldest"});
  EXPECT_GE(m(c, "density_jump"), 0.75);
  EXPECT_LE(std::abs(m(c, "shock_radius_rel_err")), 0.05);
  EXPECT_LT(2 * c.results.at("steps").get<double>(), d.results.at("steps").get<double>());
}

// Totals of a snapshot: mass, momentum and total energy (PROBLEMS.md's conservation measures).
void expect_conserved_over_steps(const std::string& scene_name, int n, int steps, std::vector<std::string> sets = {}) {
  SceneRequest sr{scene_name, problems_dir(), "quick", n, sets};
  const Scene scene = load_scene(sr);
  auto solver = find_solver("voronoi").make();
  solver->init(scene, SolverOptions::resolve(find_solver("voronoi").options, nlohmann::json::object()));
  const Snapshot a = solver->view();
  for (int s = 0; s < steps; ++s) solver->advance(1e30);
  ASSERT_EQ(solver->stats().steps, steps);
  const Snapshot b = solver->view();
  const Totals ta = totals(a, scene.gamma), tb = totals(b, scene.gamma);
  double vref = 0, cref = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    vref = std::max(vref, norm(a.v[i]));
    cref = std::max(cref, std::sqrt(scene.gamma * a.P[i] / a.rho[i]));
  }
  if (vref == 0) vref = cref;
  EXPECT_LE(std::abs(tb.mass - ta.mass) / ta.mass, 1e-12) << scene_name;
  EXPECT_LE(norm(tb.momentum - ta.momentum) / (ta.mass * vref), 1e-12) << scene_name;
  EXPECT_LE(std::abs(tb.energy - ta.energy) / ta.energy, 1e-12) << scene_name;
  // The mesh moved.
  double moved = 0;
  for (std::size_t i = 0; i < a.size(); ++i) moved = std::max(moved, norm(b.x[i] - a.x[i]));
  EXPECT_GT(moved, 0) << scene_name;
}

TEST(VoronoiConservation, PeriodicRuns200Steps) {
  expect_conserved_over_steps("gresho_boost", 24, 200);
  expect_conserved_over_steps("kelvin_helmholtz", 24, 200);
  expect_conserved_over_steps("sound_wave", 64, 200, {"initial.amplitude=0.01"});
  expect_conserved_over_steps("sedov", 8, 200);
}

TEST(VoronoiMesh, StaticKeepsTheGeneratorsFixed) {
  SceneRequest sr{"gresho", problems_dir(), "quick", 16, {}};
  const Scene scene = load_scene(sr);
  auto s = voronoi::make_solver(2);
  voronoi::Settings set;
  set.static_mesh = true;
  s->init_elements(scene, set, build_cells(scene));
  const auto r0 = s->generators();
  for (int k = 0; k < 5; ++k) s->advance(1);
  EXPECT_EQ(r0, s->generators());
  auto moving = voronoi::make_solver(2);
  moving->init_elements(scene, voronoi::Settings{}, build_cells(scene));
  for (int k = 0; k < 5; ++k) moving->advance(1);
  EXPECT_NE(r0, moving->generators());
}

TEST(VoronoiMesh, AdvanceLandsExactlyOnTheStopTime) {
  auto res = run_voronoi("gresho", 16, {}, {"t_end=0.0123", "outputs=[0.01,0.0123]"});
  ASSERT_EQ(res.results["outputs"].size(), 2u);
  EXPECT_EQ(res.results["outputs"][0]["time"].get<double>(), 0.01);
  EXPECT_EQ(res.results["outputs"][1]["time"].get<double>(), 0.0123);
}

using testing_support::expect_identical;

void restart_case(const std::string& scene, int n, std::vector<std::string> sets, int max_steps = 7) {
  SCOPED_TRACE(scene);
  testing_support::expect_restart_bit_identical(testing_support::request("voronoi", scene, n, {}, std::move(sets)),
                                                max_steps, "vor_" + scene);
}

TEST(VoronoiRestart, BitIdenticalAfterInterruption) {
  restart_case("gresho", 24, {"t_end=0.05", "outputs=[0.031,0.05]"});
  restart_case("sod_arepo", 64, {"t_end=0.77", "outputs=[0.77]"});
  // 3D, across steps taken again with first-order faces (first_order_cells, first_order_retries).
  restart_case("sedov", 8, {"t_end=0.05", "outputs=[0.05]"}, 3);
}

// 2D, where two threads build the mesh in two slabs (tess2d_local.hpp) and one builds it whole, and sum
// the face fluxes by cell (at 64^2: more than 8192 faces); and 3D across second-pass repairs and
// retried steps (sedov), where two threads also build the triangulation in parallel (TBB).
TEST(VoronoiMesh, ResultDoesNotDependOnTheThreadCount) {
  for (auto [name, n, dim] :
       {std::tuple{"gresho_boost", 64, 2}, std::tuple{"sedov_2d", 48, 2}, std::tuple{"sedov", 12, 3}}) {
    SceneRequest sr{name, problems_dir(), "quick", n, {}};
    const Scene scene = load_scene(sr);
    Snapshot out[2];
    for (int t = 1; t <= 2; ++t) {
      omp_set_num_threads(t);
      auto s = voronoi::make_solver(dim);
      s->init_elements(scene, voronoi::Settings{}, build_cells(scene));
      for (int k = 0; k < 20; ++k) s->advance(1);
      out[t - 1] = s->view();
    }
    omp_set_num_threads(1);
    expect_identical(out[0], out[1]);
  }
}

}  // namespace
}  // namespace hb
