// The meshless solvers mfm and mfv through the Solver interface: conservation to round-off over 200
// steps of periodic Gresho and Kelvin-Helmholtz runs (switches off), results independent of the
// thread count and of the pair-flux storage mode, and bit-identical restarts through hb::run.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>

#include "harness/registry.hpp"
#include "harness/runner.hpp"
#include "problems/scene_loader.hpp"
#include "tests/support/snapshot_checks.hpp"
#include "tests/support/solvers.hpp"
#include "harness/paths.hpp"

namespace hb {
namespace {

namespace fs = std::filesystem;
using testing_support::expect_identical;

using testing_support::load;
using testing_support::make;

struct Totals {
  double M = 0, E = 0;
  Vec3 P{0, 0, 0};
  double vmax = 0, cmax = 0;
};

Totals totals(const Snapshot& s, double gamma) {
  Totals t;
  for (std::size_t i = 0; i < s.size(); ++i) {
    t.M += s.mass[i];
    double v2 = 0;
    for (int a = 0; a < 3; ++a) {
      t.P[a] += s.mass[i] * s.v[i][a];
      v2 += s.v[i][a] * s.v[i][a];
    }
    t.E += s.mass[i] * (s.u[i] + 0.5 * v2);
    t.vmax = std::max(t.vmax, std::sqrt(v2));
    t.cmax = std::max(t.cmax, std::sqrt(gamma * s.P[i] / s.rho[i]));
  }
  return t;
}

void expect_conserved(const std::string& solver, const std::string& scene, int n, int steps) {
  const Scene sc = load(scene, n);
  auto s = make(solver, sc, {"entropy_switch=false"});
  const Totals a = totals(s->view(), sc.gamma);
  for (int k = 0; k < steps; ++k) s->advance(1e9);
  ASSERT_EQ(s->stats().steps, steps);
  const Totals b = totals(s->view(), sc.gamma);
  if (solver == "mfm") {
    EXPECT_EQ(a.M, b.M) << scene;  // masses never change
  }
  EXPECT_LE(std::abs(b.M - a.M) / a.M, 1e-13) << solver << " " << scene;
  const double pscale = a.M * std::max(a.vmax, a.cmax);
  for (int d = 0; d < 3; ++d)
    EXPECT_LE(std::abs(b.P[d] - a.P[d]) / pscale, 1e-12) << solver << " " << scene << " axis " << d;
  EXPECT_LE(std::abs(b.E - a.E) / a.E, 1e-12) << solver << " " << scene;
  ::testing::Test::RecordProperty(solver + "_" + scene + "_energy_rel_err", std::to_string(std::abs(b.E - a.E) / a.E));
}

TEST(MeshlessConservation, GreshoAndKelvinHelmholtz200Steps) {
  for (const char* solver : {"mfm", "mfv"}) {
    expect_conserved(solver, "gresho", 24, 200);
    expect_conserved(solver, "kelvin_helmholtz", 24, 200);
  }
}

// 48^2 = 2304 particles: above the size at which the solver goes parallel.
TEST(MeshlessDeterminism, ThreadCountAndPairStorageDoNotChangeTheResult) {
  const Scene sc = load("gresho", 48);
  for (const char* solver : {"mfm", "mfv"}) {
    Snapshot ref;
    bool first = true;
    for (const char* mode : {"stored", "recomputed"})
      for (int threads : {1, 2}) {
        omp_set_num_threads(threads);
        auto s = make(solver, sc, {std::string("pair_fluxes=") + mode});
        for (int k = 0; k < 8; ++k) s->advance(1e9);
        const Snapshot v = s->view();
        if (first)
          ref = v;
        else
          expect_identical(ref, v);
        first = false;
      }
  }
  omp_set_num_threads(omp_get_num_procs());
}

class MeshlessRestart : public ::testing::TestWithParam<std::string> {};

TEST_P(MeshlessRestart, InterruptedAndRestartedIsBitIdentical) {
  RunRequest base;
  base.scene = "gresho";
  base.solver = GetParam();
  base.n = 24;
  base.sets = {"t_end=0.3", "outputs=[0.1, 0.3]"};
  testing_support::expect_restart_bit_identical(base, 9, "mfm_" + GetParam());
}

INSTANTIATE_TEST_SUITE_P(Solvers, MeshlessRestart, ::testing::Values("mfm", "mfv"));

// Lands exactly on t_stop, never beyond it.
TEST(MeshlessSolver, AdvanceStopsAtTheRequestedTime) {
  const Scene sc = load("sod", 80);
  auto s = make("mfm", sc, {});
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

}  // namespace
}  // namespace hb
