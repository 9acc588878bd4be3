// The SPH solver through the Solver interface: momentum conserved to round-off (pairwise-symmetric
// forces) and total energy to 1e-4 over the periodic Gresho vortex to t = 1 (PROBLEMS.md definitions)
// for both formulations; results independent of the thread count; bit-identical restarts through
// hb::run; advance() lands on t_stop.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "harness/paths.hpp"
#include "harness/registry.hpp"
#include "harness/runner.hpp"
#include "problems/scene_loader.hpp"
#include "tests/support/snapshot_checks.hpp"
#include "tests/support/solvers.hpp"
#include "tests/support/threads_check.hpp"

namespace hb {
namespace {

namespace fs = std::filesystem;
using testing_support::expect_identical;

using testing_support::load;
std::unique_ptr<Solver> make(const Scene& sc, std::vector<std::string> opts) {
  return testing_support::make("sph", sc, opts);
}

struct Totals {
  double M = 0, E = 0;
  Vec3 P{0, 0, 0};
  double vmax = 0;
};

Totals totals(const Snapshot& s) {
  Totals t;
  long double E = 0, P[3] = {0, 0, 0};
  for (std::size_t i = 0; i < s.size(); ++i) {
    t.M += s.mass[i];
    double v2 = 0;
    for (int a = 0; a < 3; ++a) {
      P[a] += (long double)s.mass[i] * s.v[i][a];
      v2 += s.v[i][a] * s.v[i][a];
    }
    E += (long double)s.mass[i] * (s.u[i] + 0.5 * v2);
    t.vmax = std::max(t.vmax, std::sqrt(v2));
  }
  t.E = double(E);
  for (int a = 0; a < 3; ++a) t.P[a] = double(P[a]);
  return t;
}

// Gresho to t = 1: |dP| / (M max|v0|) <= 1e-12 and |dE| / E <= 1e-4 (issue 5).
void expect_conserved(const std::string& formulation, const std::string& scene, int n, double energy_bound) {
  const Scene sc = load(scene, n);
  auto s = make(sc, {"formulation=" + formulation});
  const Totals a = totals(s->view());
  while (s->time() < 1.0) s->advance(1.0);
  const Totals b = totals(s->view());
  EXPECT_EQ(a.M, b.M);
  for (int d = 0; d < 3; ++d)
    EXPECT_LE(std::abs(b.P[d] - a.P[d]) / (a.M * a.vmax), 1e-12) << formulation << " " << scene << " axis " << d;
  const double de = std::abs(b.E - a.E) / a.E;
  EXPECT_LE(de, energy_bound) << formulation << " " << scene;
  ::testing::Test::RecordProperty(formulation + "_" + scene + "_energy_rel_err", std::to_string(de));
  ::testing::Test::RecordProperty(formulation + "_" + scene + "_steps", std::to_string(s->stats().steps));
}

TEST(SphConservation, GreshoToTimeOnePsph) { expect_conserved("psph", "gresho", 32, 1e-4); }
TEST(SphConservation, GreshoToTimeOneTsph) { expect_conserved("tsph", "gresho", 32, 1e-4); }

// Momentum with boosted shear flows and density contrasts (Kelvin-Helmholtz, 100 steps).
TEST(SphConservation, KelvinHelmholtzMomentum) {
  for (const char* f : {"psph", "tsph"}) {
    const Scene sc = load("kelvin_helmholtz", 32);
    auto s = make(sc, {std::string("formulation=") + f});
    const Totals a = totals(s->view());
    for (int k = 0; k < 100; ++k) s->advance(1e9);
    const Totals b = totals(s->view());
    for (int d = 0; d < 3; ++d) EXPECT_LE(std::abs(b.P[d] - a.P[d]) / (a.M * a.vmax), 1e-12) << f << " axis " << d;
  }
}

// 48^2 = 2304 particles: above the size at which the solver goes parallel.
TEST(SphDeterminism, ThreadCountDoesNotChangeTheResult) {
  const Scene sc = load("gresho", 48);
  for (const char* f : {"psph", "tsph"})
    testing_support::expect_thread_independent("sph", sc, {std::string("formulation=") + f}, [](Solver& s) {
      for (int k = 0; k < 8; ++k) s.advance(1e9);
    });
}

class SphRestart : public ::testing::TestWithParam<std::string> {};

TEST_P(SphRestart, InterruptedAndRestartedIsBitIdentical) {
  RunRequest base;
  base.scene = "sedov_2d";
  base.solver = "sph";
  base.n = 24;
  base.opts = {"formulation=" + GetParam()};
  base.sets = {"t_end=0.02", "outputs=[0.01, 0.02]"};
  testing_support::expect_restart_bit_identical(base, 9, "sph_" + GetParam());
}

// The KHI's glass is settled before t = 0 (option `settle`); a restart takes the settled positions
// from the checkpoint instead of settling again (init_for_restart), and still ends bit-identical,
// with the same settle_sweeps counter.
TEST_P(SphRestart, SettledGlassRestartsWithoutSettlingAgain) {
  RunRequest base;
  base.scene = "kelvin_helmholtz";
  base.solver = "sph";
  base.n = 16;
  base.opts = {"formulation=" + GetParam(), "settle=40"};
  base.sets = {"t_end=0.05", "outputs=[0.02, 0.05]"};
  testing_support::expect_restart_bit_identical(base, 7, "sph_khi_" + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Formulations, SphRestart, ::testing::Values("psph", "tsph"));

TEST(SphSolver, AdvanceStopsAtTheRequestedTime) {
  const Scene sc = load("sod", 80);
  auto s = make(sc, {});
  double t = 0;
  while (t < 0.37) t = s->advance(0.37);
  EXPECT_EQ(t, 0.37);
  EXPECT_EQ(s->time(), 0.37);
  EXPECT_EQ(s->advance(0.37), 0.37);
  const StepStats st = s->stats();
  EXPECT_GT(st.steps, 0);
  EXPECT_EQ(st.element_updates, st.steps * 80);
  EXPECT_GT(st.bytes, 0u);
}

TEST(SphSolver, BadOptionsAreConfigErrors) {
  const SolverInfo& info = find_solver("sph");
  EXPECT_THROW(SolverOptions::resolve(info.options, {{"formulation", "xsph"}}), ConfigError);
  EXPECT_THROW(SolverOptions::resolve(info.options, {{"cfl", 0}}), ConfigError);
  const Scene sc = load("sod", 80);
  EXPECT_THROW(make(sc, {"alpha_min=3", "alpha_max=1"}), ConfigError);
}

}  // namespace
}  // namespace hb
