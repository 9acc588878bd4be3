// The hard cases of PROBLEMS.md (issue 8) through the moving Voronoi mesh, at resolutions ctest can
// afford: each must run to its end time with rho, P > 0 and score within a bound against the exact
// solution. Bounds are the measured values with some headroom, chosen so that the first-order scheme
// (or the mesh motion before the open-wall fix) fails them.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "harness/runner.hpp"
#include "tests/support/solvers.hpp"

namespace hb {
namespace {

[[maybe_unused]] const int kSingleThread = [] {
  omp_set_num_threads(1);
  return 1;
}();

RunResult run_hard(const std::string& scene, int n, std::vector<std::string> opts = {},
                   std::vector<std::string> sets = {}) {
  RunRequest r = testing_support::request("voronoi", scene, n, std::move(opts), std::move(sets));
  r.keep_snapshots_in_memory = true;
  return run(r);
}

double m(const RunResult& r, const std::string& name) {
  const double v = metric(r, name);
  EXPECT_TRUE(std::isfinite(v)) << "no metric " << name;
  return v;
}

struct Extremes {
  double rho_min = INFINITY, P_min = INFINITY;
};

Extremes extremes(const Snapshot& s) {
  Extremes e;
  for (std::size_t i = 0; i < s.size(); ++i) {
    e.rho_min = std::min(e.rho_min, s.rho[i]);
    e.P_min = std::min(e.P_min, s.P[i]);
  }
  return e;
}

// Toro test 2: two rarefactions leaving a near vacuum, gas streaming out through both open walls at
// |v| = 2 (Mach 2.7). Before the open-wall mesh frame (moving_mesh.cpp, open_wall_frame) the
// Lagrangian generators piled up against the walls and the step fell below the floor at t = 0.0064.
TEST(VoronoiHardCases, Einfeldt123CompletesPositiveAndAccurate) {
  const RunResult r = run_hard("einfeldt_123", 128);
  ASSERT_EQ(r.status, "completed") << r.results["error"];
  ASSERT_FALSE(r.snapshots.empty());
  const Extremes e = extremes(r.snapshots.back());
  EXPECT_GT(e.P_min, 0);
  // Star region of the exact solution (Toro 2009 table 4.3): rho* = 0.021852, p* = 0.0018939. The
  // density minimum is resolved to within 5% (measured 0.0222); the pressure minimum is reported by
  // the suite (the cells that start on the diaphragm keep some entropy, measured p_min = 1.14 p*).
  EXPECT_NEAR(e.rho_min, 0.021852, 0.05 * 0.021852);
  EXPECT_LT(e.P_min, 2 * 0.0018939);
  // Measured at 128 cells: l1_density 0.0086, l1_pressure 0.0038, l1_velocity 0.016, l1_rel_density
  // 0.028 (the Cartesian solver: 0.0063, 0.0030, 0.017, 0.069; first order: l1_density 0.028).
  EXPECT_LE(m(r, "l1_density"), 0.012);
  EXPECT_LE(m(r, "l1_pressure"), 0.006);
  EXPECT_LE(m(r, "l1_velocity"), 0.025);
  EXPECT_LE(m(r, "l1_rel_density"), 0.04);
  // No wave reaches the walls by t = 0.15: exactly 2 x rho |v| t = 0.6 of the mass and
  // 2 x (E + P) |v| t / E0 = 0.68 of the energy leave through them, which the upwind wall fluxes of
  // the undisturbed wall cells carry to round-off.
  EXPECT_NEAR(m(r, "mass_rel_err"), 0.6, 1e-12);
  EXPECT_NEAR(m(r, "energy_rel_err"), 0.68, 1e-12);
  EXPECT_EQ(r.results["counters"]["first_order_retries"].get<std::int64_t>(), 0);
}

TEST(VoronoiHardCases, Einfeldt123FirstOrderFailsTheBound) {
  const RunResult r = run_hard("einfeldt_123", 128, {"order=1"});
  ASSERT_EQ(r.status, "completed") << r.results["error"];
  EXPECT_GT(m(r, "l1_density"), 0.012);
}

// A uniform flow through an open box (gas enters at one wall, leaves at the other): the mesh moves
// with the gas relative to the walls' flow, i.e. it stays at rest, and the state stays uniform to
// round-off; a Lagrangian mesh would pile its generators against the downstream wall.
TEST(VoronoiHardCases, UniformFlowThroughOpenWallsStaysUniform) {
  const RunResult r =
      run_hard("einfeldt_123", 64, {}, {"initial.left.v=[1.5]", "initial.right.v=[1.5]", "t_end=0.5", "outputs=[0.5]"});
  ASSERT_EQ(r.status, "completed") << r.results["error"];
  const Snapshot& s = r.snapshots.back();
  double dev = 0, vmin = INFINITY, vmax = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    dev = std::max({dev, std::abs(s.rho[i] - 1), std::abs(s.P[i] - 0.4) / 0.4, std::abs(s.v[i][0] - 1.5) / 1.5});
    vmin = std::min(vmin, s.volume[i]);
    vmax = std::max(vmax, s.volume[i]);
  }
  EXPECT_LE(dev, 1e-12);
  EXPECT_LE(vmax / vmin - 1, 1e-9);
}

}  // namespace
}  // namespace hb

namespace hb {
namespace {

// LeBlanc's shock tube: a 1e3 density and 1e9 pressure jump; the shock runs into gas with P/rho^gamma
// 1e-6 of the left state's, where a second-order update of the cold cell ahead of the shock can go
// negative in P. positivity=cells takes those steps again with first-order faces around the offending
// cells only (MOOD); positivity=step takes the whole step at first order (273 of 4318 steps at 450
// cells), which smears the shock: 0.078 from the exact 7.97 against 0.023.
// (Before pass 2 predicted in the cells' frame, 1590 of 3997 steps failed and step put it 0.25 off.)
TEST(VoronoiHardCases, LeblancShockPositionWithCellwisePositivity) {
  const RunResult r = run_hard("leblanc", 450);
  ASSERT_EQ(r.status, "completed") << r.results["error"];
  const Extremes e = extremes(r.snapshots.back());
  EXPECT_GT(e.rho_min, 0);
  EXPECT_GT(e.P_min, 0);
  // Issue 8: within 5% of exact; measured 0.023 = 0.5% of the 4.97 the shock travels (Cartesian 0.157).
  const double err = m(r, "shock_position_err");
  EXPECT_LE(err, 0.05);
  EXPECT_LE(m(r, "l1_density"), 0.0012);  // measured 0.00089 (Cartesian 0.0010)
  EXPECT_EQ(r.results["counters"]["first_order_retries"].get<std::int64_t>(), 0);
  EXPECT_GT(r.results["counters"]["first_order_cells"].get<std::int64_t>(), 0);

  const RunResult step = run_hard("leblanc", 450, {"positivity=step"});
  ASSERT_EQ(step.status, "completed") << step.results["error"];
  EXPECT_GT(m(step, "shock_position_err"), 2 * err);
  EXPECT_GT(m(step, "l1_density"), 0.0012);  // measured 0.00133
  EXPECT_GT(step.results["counters"]["first_order_retries"].get<std::int64_t>(), 0);
}

// Without a positivity fix the same run stops with the clear error of DESIGN.md (exit 3: step, time,
// element, position, quantity) instead of carrying on with P < 0.
TEST(VoronoiHardCases, PositivityNoneFailsClearly) {
  const RunResult r = run_hard("leblanc", 450, {"positivity=none"});
  EXPECT_EQ(r.status, "failed");
  EXPECT_EQ(r.exit_code(), 3);
  const auto& f = r.results["failure"];
  EXPECT_GE(f["element"].get<std::int64_t>(), 0);
  const std::string q = f["quantity"].get<std::string>();
  EXPECT_TRUE(q == "density" || q == "pressure") << q;
}

// Toro test 3: P 1000 | 0.01. Measured at 128 cells: shock 0.58 local spacings from exact, contact
// 0.13, l1_density 0.028.
TEST(VoronoiHardCases, Toro3StrongShock) {
  const RunResult r = run_hard("toro3", 128);
  ASSERT_EQ(r.status, "completed") << r.results["error"];
  const Extremes e = extremes(r.snapshots.back());
  EXPECT_GT(e.rho_min, 0);
  EXPECT_GT(e.P_min, 0);
  EXPECT_LE(m(r, "shock_position_err_spacings"), 1.5);
  EXPECT_LE(m(r, "contact_position_err_spacings"), 1.0);
  EXPECT_LE(m(r, "l1_density"), 0.04);
}

// Noh 2D at 50^2 (issue 8 wants postshock_density within 10% of 16; AREPO's l1 bound 0.05 t holds at
// 150^2, report tier). Measured: postshock 15.13, l1_rel_density (r < 0.8) 0.141, central 3.0.
TEST(VoronoiHardCases, Noh2dPostshockDensity) {
  const RunResult r = run_hard("noh_2d", 50);
  ASSERT_EQ(r.status, "completed") << r.results["error"];
  const Extremes e = extremes(r.snapshots.back());
  EXPECT_GT(e.rho_min, 0);
  EXPECT_GT(e.P_min, 0);
  EXPECT_NEAR(m(r, "postshock_density"), 16.0, 1.6);
  EXPECT_LE(m(r, "l1_rel_density"), 0.2);
  EXPECT_LE(m(r, "mass_rel_err"), 1e-12);
  EXPECT_LE(m(r, "energy_rel_err"), 1e-12);
}

// Mach 100 cold flow: the mesh moves with the gas, so the pressure stays uniform to round-off
// (PROBLEMS.md wants max|P/P0 - 1| <= 1e-3; measured 3.5e-12) and no internal energy is made.
TEST(VoronoiHardCases, ColdFlowKeepsItsPressure) {
  const RunResult r = run_hard("cold_flow", 32);
  ASSERT_EQ(r.status, "completed") << r.results["error"];
  EXPECT_LE(m(r, "pressure_deviation_max"), 1e-9);
  EXPECT_LE(std::abs(m(r, "internal_energy_drift")), 1e-9);
}

// The square in pressure equilibrium carried at |v| = 146 (GIZMO's set-up): the moving mesh goes
// with it, so it must stay the square to round-off, as the slow copy does (Galilean invariance). A bulk
// flow carries the generators more than half the box per step here (0.74 at 16^2): the centroid
// velocity of pass 2 once came from the nearest periodic image of the displacement and emptied cells
// at the corners to 1% of their density; and pass 2 must predict in the cells' frame.
TEST(VoronoiHardCases, SquareAtMach70IsGalileanInvariant) {
  const RunResult fast = run_hard("square", 16, {}, {"t_end=1", "outputs=[1]"});
  const RunResult slow = run_hard("square_slow", 16, {}, {"t_end=1", "outputs=[1]"});
  ASSERT_EQ(fast.status, "completed") << fast.results["error"];
  ASSERT_EQ(slow.status, "completed") << slow.results["error"];
  // Measured 3.8e-11 and 2.5e-11.
  EXPECT_LE(m(fast, "l1_density"), 1e-9);
  EXPECT_LE(m(slow, "l1_density"), 1e-9);
  const Extremes e = extremes(fast.snapshots.back());
  EXPECT_GT(e.rho_min, 1 - 1e-9);
  // The lab-frame prediction of pass 2 is not (measured 0.13).
  const RunResult lab = run_hard("square", 16, {"predict_frame=lab"}, {"t_end=1", "outputs=[1]"});
  ASSERT_EQ(lab.status, "completed") << lab.results["error"];
  EXPECT_GT(m(lab, "l1_density"), 1e-3);
}

}  // namespace
}  // namespace hb
