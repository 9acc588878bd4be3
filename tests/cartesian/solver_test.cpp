// The Cartesian solver driven directly: conservation to round-off on periodic boxes, exact mirror
// symmetry of Sedov blasts, bit-identical restarts, thread-count independence, the same Sod tube
// along x, y and z of a 3D mesh, and the health check's errors.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "problems/ic_builders.hpp"
#include "problems/scene_loader.hpp"
#include "solvers/cartesian/cartesian.hpp"
#include "solvers/cartesian/godunov.hpp"

namespace hb {
namespace {

Scene scene(const std::string& name, int n, std::vector<std::string> sets = {}) {
  SceneRequest r;
  r.name_or_path = name;
  r.problems_dir = HB_SOURCE_DIR "/problems";
  r.n = n;
  r.sets = std::move(sets);
  return load_scene(r);
}

SolverOptions options(nlohmann::json given = nlohmann::json::object()) {
  return SolverOptions::resolve(cartesian_info().options, given);
}

std::unique_ptr<cartesian::CartesianSolver> started(const Scene& s, const SolverOptions& o) {
  auto solver = cartesian::make_solver(s.dim);
  solver->init(s, o);
  return solver;
}

// Conserved totals, summed in long double so the sum itself adds no error at the 1e-16 level.
struct Sums {
  long double mass = 0, energy = 0;
  long double mom[3] = {0, 0, 0};
};
Sums sums(const Snapshot& v, double gamma) {
  Sums s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const long double V = v.volume[i];
    s.mass += V * v.rho[i];
    s.energy += V * (v.P[i] / (gamma - 1) + 0.5L * v.rho[i] * dot(v.v[i], v.v[i]));
    for (int d = 0; d < 3; ++d) s.mom[d] += V * v.rho[i] * v.v[i][d];
  }
  return s;
}

void expect_conserved_over_500_steps(const std::string& name, int n, const nlohmann::json& opts) {
  const Scene s = scene(name, n);
  auto solver = started(s, options(opts));
  const Snapshot v0 = solver->view();
  const Sums a = sums(v0, s.gamma);
  double vmax = 0;
  for (auto& v : v0.v) vmax = std::max(vmax, norm(v));
  for (int k = 0; k < 500; ++k) solver->advance(1e30);
  const Sums b = sums(solver->view(), s.gamma);
  EXPECT_LE(std::fabs(double((b.mass - a.mass) / a.mass)), 1e-12) << name;
  EXPECT_LE(std::fabs(double((b.energy - a.energy) / a.energy)), 1e-12) << name;
  for (int d = 0; d < 3; ++d)
    EXPECT_LE(std::fabs(double((b.mom[d] - a.mom[d]) / (a.mass * vmax))), 1e-12) << name << " momentum " << d;
  EXPECT_EQ(solver->stats().steps, 500);
}

TEST(CartesianConservation, GreshoAndKelvinHelmholtz500Steps) {
  expect_conserved_over_500_steps("gresho", 32, nlohmann::json::object());
  expect_conserved_over_500_steps("kelvin_helmholtz", 32, nlohmann::json::object());
  expect_conserved_over_500_steps("kelvin_helmholtz", 32, {{"integrator", "muscl_hancock"}, {"limiter", "mc"}});
  expect_conserved_over_500_steps("gresho", 32, {{"riemann", "hlle"}, {"order", 1}});
}

// rho(i,j,k) against its mirror images. Mirror planes x = 1/2 etc. are exact symmetries of the
// scheme (bit for bit); the diagonal swap x <-> y is one only to round-off (the sweeps add their
// flux differences in the fixed order x, y, z).
void expect_mirror_symmetric(const Snapshot& v, std::array<int, 3> n, int dim) {
  auto at = [&](int i, int j, int k) { return std::size_t(i + n[0] * (j + n[1] * k)); };
  double worst_swap = 0;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const std::size_t c = at(i, j, k);
        ASSERT_EQ(v.rho[c], v.rho[at(n[0] - 1 - i, j, k)]) << i << " " << j << " " << k;
        ASSERT_EQ(v.P[c], v.P[at(n[0] - 1 - i, j, k)]);
        ASSERT_EQ(v.v[c][0], -v.v[at(n[0] - 1 - i, j, k)][0]);
        ASSERT_EQ(v.rho[c], v.rho[at(i, n[1] - 1 - j, k)]);
        ASSERT_EQ(v.v[c][1], -v.v[at(i, n[1] - 1 - j, k)][1]);
        if (dim == 3) {
          ASSERT_EQ(v.rho[c], v.rho[at(i, j, n[2] - 1 - k)]);
          ASSERT_EQ(v.v[c][2], -v.v[at(i, j, n[2] - 1 - k)][2]);
        }
        worst_swap = std::max(worst_swap, std::fabs(v.rho[c] - v.rho[at(j, i, k)]) / v.rho[c]);
        if (dim == 3) worst_swap = std::max(worst_swap, std::fabs(v.rho[c] - v.rho[at(k, j, i)]) / v.rho[c]);
      }
  EXPECT_LE(worst_swap, 1e-12);
}

// The Sedov scene's cells with the blast energy in the central 4^d block of cells. (The scene's own
// "4^d nearest cells" rule has a 32-way tie in 3D at distance^2 = 6.75 dx^2 that it breaks by index,
// which is not mirror-symmetric; the block is the symmetric choice.)
ElementSet central_block_blast(const Scene& s) {
  ElementSet cells = build_cells(s);
  const auto n = s.grid_shape();
  const double dx = s.box.length(0) / n[0];
  const double E = 1, P0 = 1e-6;
  double vhot = 1;
  for (int d = 0; d < s.dim; ++d) vhot *= 4 * dx;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    bool hot = true;
    for (int d = 0; d < s.dim; ++d) hot = hot && std::fabs(cells.x[i][d] - 0.5) < 2 * dx;
    cells.w[i] = Primitive{1.0, {0, 0, 0}, hot ? P0 + (s.gamma - 1) * E / vhot : P0};
  }
  return cells;
}

TEST(CartesianSymmetry, SedovMirrorSymmetric2D3D) {
  for (const nlohmann::json& o : {nlohmann::json::object(), nlohmann::json{{"integrator", "muscl_hancock"}}}) {
    for (const auto& [name, n] : {std::pair{"sedov_2d", 48}, std::pair{"sedov", 24}}) {
      const Scene s = scene(name, n);
      auto solver = cartesian::make_solver(s.dim);
      solver->init_cells(s, cartesian::Settings::from(options(o)), central_block_blast(s));
      while (solver->time() < s.t_end) solver->advance(s.t_end);
      SCOPED_TRACE(std::string(name) + " " + o.dump());
      expect_mirror_symmetric(solver->view(), solver->shape(), s.dim);
    }
  }
}

void expect_same_bits(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.time, b.time);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.rho[i], b.rho[i]) << i;
    ASSERT_EQ(a.P[i], b.P[i]) << i;
    for (int d = 0; d < 3; ++d) ASSERT_EQ(a.v[i][d], b.v[i][d]) << i;
  }
}

TEST(CartesianRestart, ContinuesBitIdentically) {
  for (const nlohmann::json& o : {nlohmann::json::object(), nlohmann::json{{"integrator", "muscl_hancock"}}}) {
    const Scene s = scene("kelvin_helmholtz", 32);
    const SolverOptions opts = options(o);
    auto whole = started(s, opts);
    for (int k = 0; k < 40; ++k) whole->advance(0.3);
    auto first = started(s, opts);
    for (int k = 0; k < 15; ++k) first->advance(0.3);
    Checkpoint cp;
    first->save(cp);
    auto second = cartesian::make_solver(2);
    second->init(s, opts);
    second->load(cp);
    for (int k = 0; k < 25; ++k) second->advance(0.3);
    expect_same_bits(whole->view(), second->view());
    EXPECT_EQ(whole->stats().steps, second->stats().steps);
    EXPECT_EQ(whole->stats().element_updates, second->stats().element_updates);
  }
}

TEST(CartesianRestart, ThroughTheRegisteredSolver) {
  const Scene s = scene("sedov", 16);
  const SolverInfo info = cartesian_info();
  auto whole = info.make();
  whole->init(s, options());
  for (int k = 0; k < 12; ++k) whole->advance(s.t_end);
  auto first = info.make();
  first->init(s, options());
  for (int k = 0; k < 5; ++k) first->advance(s.t_end);
  Checkpoint cp;
  first->save(cp);
  auto second = info.make();
  second->init(s, options());
  second->load(cp);
  for (int k = 0; k < 7; ++k) second->advance(s.t_end);
  expect_same_bits(whole->view(), second->view());
}

TEST(CartesianThreads, ResultsDoNotDependOnThreadCount) {
  const int saved = omp_get_max_threads();
  for (const std::string name : {"sedov", "kelvin_helmholtz", "sod_toro1"}) {
    const Scene s = scene(name, name == "sedov" ? 24 : name == "sod_toro1" ? 4096 : 96);
    Snapshot v[2];
    for (int t = 0; t < 2; ++t) {
      omp_set_num_threads(t + 1);
      auto solver = started(s, options());
      for (int k = 0; k < 10; ++k) solver->advance(s.t_end);
      v[t] = solver->view();
    }
    expect_same_bits(v[0], v[1]);
  }
  omp_set_num_threads(saved);
}

// Sod (Toro test 1) along x, y and z of a 3D mesh of 128 x 4 x 4 cells (rotated): same profile, same steps.
TEST(CartesianSymmetry, SodAlongEachAxisOf3DMesh) {
  const nlohmann::json base = load_scene_json("sod_toro1", HB_SOURCE_DIR "/problems");
  std::vector<double> profile[3];
  std::int64_t steps[3];
  for (int axis = 0; axis < 3; ++axis) {
    nlohmann::json j = base;
    j["dimension"] = 3;
    std::vector<double> hi{1.0 / 32, 1.0 / 32, 1.0 / 32};
    hi[axis] = 1;
    j["box"] = {{"lo", {0, 0, 0}}, {"hi", hi}};
    j["boundary"] = {"outflow", "outflow", "outflow"};
    j["initial"]["axis"] = axis;
    j["initial"]["left"]["v"] = {0, 0, 0};
    j["initial"]["right"]["v"] = {0, 0, 0};
    const Scene s = parse_scene(j, "sod_toro1 (3D)", "quick", axis == 0 ? 128 : 4);
    auto solver = started(s, options());
    ASSERT_EQ(solver->shape()[axis], 128);
    while (solver->time() < s.t_end) solver->advance(s.t_end);
    steps[axis] = solver->stats().steps;
    const Snapshot v = solver->view();
    std::vector<std::pair<double, double>> xr;
    for (std::size_t i = 0; i < v.size(); ++i) xr.push_back({v.x[i][axis], v.rho[i]});
    std::sort(xr.begin(), xr.end());
    for (std::size_t i = 0; i < xr.size(); i += 16) profile[axis].push_back(xr[i].second);
    // Every cell of a slab across the tube agrees.
    for (std::size_t i = 0; i < xr.size(); ++i) ASSERT_EQ(xr[i].second, xr[i - i % 16].second);
  }
  EXPECT_EQ(steps[0], steps[1]);
  EXPECT_EQ(steps[0], steps[2]);
  for (std::size_t i = 0; i < profile[0].size(); ++i) {
    EXPECT_EQ(profile[0][i], profile[1][i]) << i;
    EXPECT_EQ(profile[0][i], profile[2][i]) << i;
  }
}

TEST(CartesianHealth, NegativePressureAndTinyStepAreReported) {
  const Scene s = scene("gresho", 16);
  ElementSet cells = build_cells(s);
  cells.w[37].P = -1;
  auto solver = cartesian::make_solver(2);
  try {
    solver->init_cells(s, cartesian::Settings{}, cells);
    FAIL() << "expected a NumericalFailure";
  } catch (const NumericalFailure& f) {
    EXPECT_EQ(f.info().element, 37);
    EXPECT_EQ(f.info().quantity, "pressure");
    EXPECT_DOUBLE_EQ(f.info().position[0], (37 % 16 + 0.5) / 16);
    EXPECT_DOUBLE_EQ(f.info().position[1], (37 / 16 + 0.5) / 16);
  }
  cells = build_cells(s);
  for (auto& w : cells.w) w.v = {1e13, 0, 0};
  EXPECT_THROW(solver->init_cells(s, cartesian::Settings{}, cells), NumericalFailure);
}

TEST(CartesianHealth, NeverStepsPastStopTime) {
  const Scene s = scene("sod_toro1", 64);
  auto solver = started(s, options());
  double t = 0;
  int n = 0;
  while (t < 0.05) {
    t = solver->advance(0.05);
    ++n;
  }
  EXPECT_EQ(t, 0.05);
  EXPECT_EQ(solver->advance(0.05), 0.05);  // at t_stop: no step
  EXPECT_EQ(solver->stats().steps, n);
}

TEST(CartesianView, SnapshotDescribesCells) {
  const Scene s = scene("kelvin_helmholtz", 16);
  auto solver = started(s, options());
  const Snapshot v = solver->view();
  ASSERT_EQ(v.size(), 256u);
  EXPECT_EQ(v.id[17], 17u);
  EXPECT_DOUBLE_EQ(v.x[17][0], 1.5 / 16);
  EXPECT_DOUBLE_EQ(v.x[17][1], 1.5 / 16);
  EXPECT_DOUBLE_EQ(v.volume[0], 1.0 / 256);
  EXPECT_DOUBLE_EQ(v.h[0], 1.0 / 16);
  EXPECT_DOUBLE_EQ(v.mass[5], v.rho[5] / 256);
  EXPECT_NEAR(v.u[5], v.P[5] / ((s.gamma - 1) * v.rho[5]), 1e-15);
  const StepStats st = solver->stats();
  EXPECT_GT(st.bytes, 0u);
  EXPECT_EQ(st.counters.at("hlle_fallbacks"), 0);
}

}  // namespace
}  // namespace hb
