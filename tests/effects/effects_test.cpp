// Effects (issue 9) through the harness: the registry and its errors, the results listing, a
// hydro-only run bit-identical to the committed regression baseline (made before effects existed),
// uniform gravity (free fall exact, hydrostatic box at rest within the bound at 64x128, Rayleigh-Taylor
// mixing layer growing), viscosity (shear wave decays as exp(-nu k^2 t) within 1% at 128 cells per
// wavelength) and conduction (energy conserved to round-off).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "harness/paths.hpp"
#include "harness/registry.hpp"
#include "harness/runner.hpp"
#include "problems/vocabulary/errors.hpp"
#include "problems/ic_builders.hpp"
#include "problems/scene_loader.hpp"
#include "solvers/cartesian/effects.hpp"
#include "solvers/effects/effects.hpp"
#include "solvers/sph/interactions.hpp"
#include "tests/support/individual_checks.hpp"
#include "tests/support/snapshot_checks.hpp"
#include "tests/support/solvers.hpp"

namespace hb {
namespace {

RunResult run_scene(const std::string& scene, const std::string& solver, int n, std::vector<std::string> sets = {},
                    std::vector<std::string> opts = {}, bool keep = false) {
  RunRequest r = testing_support::request(solver, scene, n, std::move(opts), std::move(sets));
  r.keep_snapshots_in_memory = keep;
  RunResult res = run(r);
  EXPECT_EQ(res.status, "completed") << scene << " " << solver << " " << n << ": " << res.results.value("error", "");
  return res;
}

std::string config_error(const std::string& scene, const std::string& solver, std::vector<std::string> sets) {
  RunRequest r;
  r.scene = scene;
  r.solver = solver;
  r.sets = std::move(sets);
  r.dry_run = true;
  try {
    run(r);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(EffectRegistry, UnknownUnlistedAndUnsupportedEffectsAreConfigErrors) {
  EXPECT_NE(config_error("sod", "cartesian", {"effects=[\"hydro\",\"magnetism\"]"}).find("unknown effect 'magnetism'"),
            std::string::npos);
  EXPECT_NE(config_error("sod", "cartesian", {"effects=[\"gravity.uniform\"]"}).find("must contain \"hydro\""),
            std::string::npos);
  // Parameters of an effect the scene does not list.
  EXPECT_NE(config_error("sod", "cartesian", {"effect_parameters={\"viscosity\":{\"nu\":1}}"}).find("does not list"),
            std::string::npos);
  EXPECT_NE(config_error("shear_wave", "cartesian", {"effect_parameters.viscosity.mu=1"}).find("viscosity.mu"),
            std::string::npos);
  // A solver without the effect refuses it instead of dropping it silently (every solver now has every
  // effect, so the check is exercised with a solver that declares hydro only).
  Scene sc;
  sc.file = "shear_wave.json";
  sc.effects = {"hydro", "viscosity"};
  SolverInfo hydro_only;
  hydro_only.name = "hydro_only";
  hydro_only.effects = {"hydro"};
  try {
    check_effects_supported(sc, hydro_only);
    ADD_FAILURE() << "an effect of a solver that does not implement it was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "not implemented by solver 'hydro_only' (implemented by: cartesian, exact, mfm, mfv, voronoi, sph)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(check_effects_supported(sc, find_solver("sph")));
  // Each solver declares the effects it implements, and every declared name is one a scene may list.
  for (auto& s : solver_registry()) {
    EXPECT_FALSE(s.effects.empty()) << s.name;
    for (auto& e : s.effects) EXPECT_NE(find_effect(e), nullptr) << s.name << ": " << e;
  }
}

TEST(EffectRegistry, ResultsListTheEffectsRunWithTheirSeconds) {
  const RunResult h = run_scene("sod_toro1", "cartesian", 64);
  ASSERT_EQ(h.results["effects"].size(), 1u);
  EXPECT_EQ(h.results["effects"][0]["name"], "hydro");
  EXPECT_DOUBLE_EQ(h.results["effects"][0]["cpu_seconds"].get<double>(), h.results["cpu_seconds"].get<double>());
  const RunResult s = run_scene("shear_wave", "cartesian", 64);
  ASSERT_EQ(s.results["effects"].size(), 2u);
  EXPECT_EQ(s.results["effects"][1]["name"], "viscosity");
  EXPECT_GT(s.results["effects"][1]["cpu_seconds"].get<double>(), 0);
  EXPECT_GT(s.results["effects"][0]["cpu_seconds"].get<double>(), 0);
}

// A hydro-only run with the effect code compiled in matches, bit for bit, the committed regression
// baseline, which was written by builds before the effects existed (reports/baselines/quick.json,
// commit 7f329f5). Every accuracy metric must be equal; the conservation round-off figures
// (mass_rel_err, energy_rel_err, momentum_err) are left out because the harness sums them in long
// double since commit b016ba3, after the baseline was written: they measure the sums, not the solver.
TEST(EffectRegistry, HydroOnlyRunMatchesThePreEffectsBaselineBitForBit) {
  std::ifstream in(source_dir() + "/reports/baselines/quick.json");
  ASSERT_TRUE(in);
  const nlohmann::json base = nlohmann::json::parse(in);
  int compared = 0;
  for (auto& e : base["entries"]) {
    if (e["label"] != "cartesian") continue;
    const std::string scene = e["scene"];
    if (scene != "sod_toro1" && scene != "gresho" && scene != "sedov_2d") continue;
    const RunResult r = run_scene(scene, "cartesian", e["n"].get<int>());
    for (auto& [k, v] : e["metrics"].items()) {
      if (!v.is_number() || !r.results["summary"].contains(k)) continue;
      if (k == "mass_rel_err" || k == "energy_rel_err" || k == "momentum_err") continue;
      EXPECT_EQ(r.results["summary"][k].get<double>(), v.get<double>()) << scene << " " << k;
      ++compared;
    }
  }
  EXPECT_GT(compared, 10);
}

// Listing gravity with g = 0 runs the effect's code path and must change nothing.
TEST(Gravity, ZeroGravityIsBitIdenticalToHydroOnly) {
  const std::vector<std::string> fx = {"effects=[\"hydro\",\"gravity.uniform\"]",
                                       "effect_parameters={\"gravity.uniform\":{\"g\":[0,0]}}", "t_end=0.3"};
  const RunResult a = run_scene("kelvin_helmholtz", "cartesian", 32, {"t_end=0.3"}, {}, true);
  const RunResult b = run_scene("kelvin_helmholtz", "cartesian", 32, fx, {}, true);
  const Snapshot &sa = a.snapshots.back(), &sb = b.snapshots.back();
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) {
    ASSERT_EQ(sa.rho[i], sb.rho[i]) << i;
    ASSERT_EQ(sa.P[i], sb.P[i]) << i;
    ASSERT_EQ(sa.v[i][0], sb.v[i][0]) << i;
    ASSERT_EQ(sa.v[i][1], sb.v[i][1]) << i;
  }
}

// Uniform gas in a periodic box falls freely: v = g t in every cell, density and pressure unchanged.
TEST(Gravity, FreeFallIsExactOnTheMesh) {
  for (const std::string integ : {"vl2", "muscl_hancock"}) {
    const RunResult r = run_scene(
        "kelvin_helmholtz", "cartesian", 16,
        {"effects=[\"hydro\",\"gravity.uniform\"]", "effect_parameters={\"gravity.uniform\":{\"g\":[0.3,-0.5]}}",
         "initial.rho2=1", "initial.U1=0", "initial.U2=0", "initial.vy_amplitude=0", "t_end=0.5"},
        {"integrator=" + integ}, true);
    const Snapshot& s = r.snapshots.back();
    for (std::size_t i = 0; i < s.size(); ++i) {
      ASSERT_NEAR(s.v[i][0], 0.3 * 0.5, 1e-13) << integ;
      ASSERT_NEAR(s.v[i][1], -0.5 * 0.5, 1e-13) << integ;
      ASSERT_NEAR(s.rho[i], 1, 1e-13) << integ;
      ASSERT_NEAR(s.P[i], 2.5, 1e-11) << integ;
    }
  }
}

// The hydrostatic_box IC (problems/ic_effects.cpp, isothermal layers) is convectively stable and in
// exact hydrostatic balance: on a fine sampling of the box the entropy K = P/rho^gamma rises strictly
// upward and the Brunt-Vaisala frequency N^2 = (|g|/gamma) d ln K/dy is positive (>= its isothermal
// value (1 - 1/gamma) g^2/T2 = 0.05 everywhere, larger at the interface); dP/dy = g rho to the
// round-off of a fourth-order difference; rho jumps 2 : 1 across the interface at P(0.5) = 10/7. The
// rayleigh_taylor form of the layers (uniform density, hydrostatic pressure), made heavy below, fails
// the same check: its entropy falls upward within each layer (the case the isothermal layers replace).
Scene box_scene(std::vector<std::string> sets = {}) {
  return load_scene({"hydrostatic_box", problems_dir(), "quick", 64, std::move(sets)});
}
TEST(Gravity, HydrostaticBoxIsConvectivelyStableAndInBalance) {
  const Scene sc = box_scene();
  const InitialCondition& ic = *sc.initial;
  const double gam = sc.gamma, g = -0.5, h = 2e-4;
  auto at = [&](double y) { return ic.at(Vec3{0.1, y, 0}); };
  auto lnK = [&](double y) {
    const Primitive w = at(y);
    return std::log(w.P) - gam * std::log(w.rho);
  };
  double n2_min = 1e300, balance = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double y = k / 2000.0;
    // d/dy by the fourth-order central difference (truncation ~ h^4 g/(30 Delta^4) ~ 1e-10 g at the
    // interface, round-off ~ 1e-12)
    auto d = [&](auto f) { return (8 * (f(y + h) - f(y - h)) - (f(y + 2 * h) - f(y - 2 * h))) / (12 * h); };
    const double n2 = -g / gam * d(lnK);
    n2_min = std::min(n2_min, n2);
    const double dP = d([&](double z) { return at(z).P; });
    balance = std::max(balance, std::abs(dP - g * at(y).rho) / std::abs(g * at(y).rho));
  }
  ::testing::Test::RecordProperty("hydrostatic_box_ic_N2_min", std::to_string(n2_min));
  ::testing::Test::RecordProperty("hydrostatic_box_ic_balance_rel", std::to_string(balance));
  EXPECT_GT(n2_min, 0.0499);  // (1 - 1/1.4) 0.25 / (10/7) = 0.05 in the upper layer
  EXPECT_LT(balance, 1e-9);
  EXPECT_NEAR(at(0.5).P, 10.0 / 7.0, 1e-15);
  // isothermal layers, T = P0/2 below and P0 above (rho 2 : 1 at equal P; the step is e^-20 off at the walls)
  EXPECT_NEAR(at(0).P / at(0).rho, 5.0 / 7.0, 1e-8);
  EXPECT_NEAR(at(1).P / at(1).rho, 10.0 / 7.0, 1e-8);
  // The old, Schwarzschild-unstable layers: N^2 = -g^2 rho/(gamma P) < 0 away from the interface.
  const Scene old = box_scene({"initial.layers=uniform_density"});
  const Primitive a = old.initial->at(Vec3{0.1, 0.2, 0}), b = old.initial->at(Vec3{0.1, 0.3, 0});
  EXPECT_LT(std::log(b.P / std::pow(b.rho, gam)), std::log(a.P / std::pow(a.rho, gam)));
}

// The Cartesian well-balanced ghosts reproduce the IC: ghost cells filled by hydrostatic_ghosts from
// the interior cell averages equal the IC's own cell averages at the ghost positions, for the
// isothermal layers of hydrostatic_box and for the uniform-density layers of rayleigh_taylor (the
// density scale and the exact pressure step of cartesian/effects.hpp). The former ghosts (mirrored
// density, trapezoidal pressure) missed the isothermal ghost density by g dy/T per cell: 0.55% below,
// 0.27% above at 64x128.
TEST(Gravity, CartesianHydrostaticGhostsReproduceTheStratifiedIcs) {
  for (const std::string form : {"isothermal", "uniform_density"}) {
    SCOPED_TRACE(form);
    const Scene sc = box_scene({"initial.layers=" + form});
    GhostBlock<2> b;
    b.n = {1, 128, 1};
    b.ng = 3;
    b.stride = {1, 1 + 2 * b.ng, 0};
    const std::size_t size = std::size_t(b.stride[1]) * (b.n[1] + 2 * b.ng);
    std::vector<std::vector<double>> w(4, std::vector<double>(size, 0.0));
    const double dy = 1.0 / 128;
    auto average = [&](int j) {
      return to_primitive(cell_average(sc, Vec3{0, j * dy, 0}, Vec3{0.5 / 64, (j + 1) * dy, 0}), sc.gamma);
    };
    for (int j = 0; j < 128; ++j) {
      const Primitive p = average(j);
      w[0][b.index(0, j, 0)] = p.rho;
      w[3][b.index(0, j, 0)] = p.P;
    }
    double* ptr[4] = {w[0].data(), w[1].data(), w[2].data(), w[3].data()};
    AxisBoundary bc;
    bc.lo.kind = bc.hi.kind = BoundaryKind::reflective;
    cartesian::hydrostatic_ghosts<2>(ptr, b, 1, bc, -0.5, dy);
    for (int j : {-3, -2, -1, 128, 129, 130}) {
      const Primitive p = average(j);
      EXPECT_NEAR(w[0][b.index(0, j, 0)] / p.rho, 1.0, 1e-8) << j;
      EXPECT_NEAR(w[3][b.index(0, j, 0)] / p.P, 1.0, 1e-11) << j;
    }
  }
}

// The stability check can fail: the same box with the uniform-density layers (entropy falling upward)
// and a small seed, v_y = 1e-4 [1 + cos(8 pi (x + 1/4))] [1 + cos(5 pi (y - 1/2))], convects on the mesh
// while the same seed in the isothermal layers only rings as gravity waves (N^2 > 0). Measured by the
// horizontal velocity, rms over the mass: the seed has none, and the sound waves it launches (its
// horizontally uniform part sloshes vertically) carry little, so v_x measures the overturning flow.
// Measured at 32x64: uniform density 1.3e-5 at t = 5 -> 4.6e-5 at t = 10 (growing); isothermal
// 1.3e-5 -> 4e-6 (ringing between 4e-6 and 1e-5).
double rms_vx(const Snapshot& s) {
  double mv = 0, m = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    mv += s.mass[i] * s.v[i][0] * s.v[i][0];
    m += s.mass[i];
  }
  return std::sqrt(mv / m);
}
TEST(Gravity, UnstableLayersConvectStableOnesDoNot) {
  // rms v_x at t = 5 (the seed's sound waves have crossed the box a few times) and at t = 10
  auto run = [&](const std::string& form) {
    const RunResult r = run_scene("hydrostatic_box", "cartesian", 32,
                                  {"initial.layers=" + form, "initial.seed_amplitude=1e-4", "t_end=10",
                                   "outputs=[5,6,7,8,9,10]", "metrics=[\"velocity_max_over_cs\"]"},
                                  {}, true);
    std::array<double, 2> v{0, 0};
    for (const Snapshot& s : r.snapshots) {
      ::testing::Test::RecordProperty("seeded_rms_vx_" + form + "_t" + std::to_string(int(std::lround(s.time))),
                                      std::to_string(rms_vx(s)));
      if (s.time == 5) v[0] = rms_vx(s);
      if (s.time == 10) v[1] = rms_vx(s);
    }
    return v;
  };
  const auto unstable = run("uniform_density"), stable = run("isothermal");
  EXPECT_GT(unstable[1], 2.5 * unstable[0]);  // e^{0.4 x 5} = 7.4 for the fastest mode
  EXPECT_LT(stable[1], unstable[1] / 4);
  EXPECT_LT(stable[1], 2 * stable[0]);
}

// PROBLEMS.md `hydrostatic_box`: max |v|/c_s at t = 5 <= 1e-3 for a mesh, at the stated 64x128 (2.5 CPU
// s per integrator). Measured at t = 5 with the isothermal layers and the local hydrostatic ghosts:
// vl2 2.4e-5 (3.9e-5 at most over t = 1..5); the residual is the O(dy^2) truncation error of the
// interior balance (P exponential, reconstructed linearly), not the walls (their ghosts are exact).
TEST(Gravity, HydrostaticBoxStaysAtRestOnTheMesh) {
  for (const std::string integ : {"vl2", "muscl_hancock"}) {
    const RunResult r = run_scene("hydrostatic_box", "cartesian", 64, {}, {"integrator=" + integ});
    const double m = metric(r, "velocity_max_over_cs");
    ::testing::Test::RecordProperty("hydrostatic_box_64_" + integ + "_vmax_over_cs", std::to_string(m));
    EXPECT_LE(m, 1e-3) << integ;
    EXPECT_LT(metric(r, "l1_density"), 1e-3) << integ;
    EXPECT_LT(metric(r, "mass_rel_err"), 1e-14) << integ;  // closed walls: no mass through them
  }
}

// Without the well-balanced wall ghosts (mirrored pressure), the same box would move: the bound can
// catch a broken treatment. Emulated by a box whose walls are outflow (no hydrostatic ghost states).
TEST(Gravity, BoxWithoutBalancedWallsFailsTheBound) {
  const RunResult r = run_scene("hydrostatic_box", "cartesian", 32, {"boundary.1=outflow", "t_end=1"});
  EXPECT_GT(metric(r, "velocity_max_over_cs"), 1e-3);
}

// The particle codes: a uniform periodic box falls freely (v = g t exactly: uniform gas has no net
// flux), and the hydrostatic box with its frozen wall layers stays at rest within the particle bound
// 1e-2 (stated at 64x128, t = 5).
TEST(Gravity, ParticleCodesFreeFallExactly) {
  for (const std::string solver : {"mfm", "mfv"}) {
    const RunResult r = run_scene(
        "kelvin_helmholtz", solver, 16,
        {"effects=[\"hydro\",\"gravity.uniform\"]", "effect_parameters={\"gravity.uniform\":{\"g\":[0.3,-0.5]}}",
         "initial.rho2=1", "initial.U1=0", "initial.U2=0", "initial.vy_amplitude=0", "particles=lattice", "t_end=0.5"},
        {}, true);
    const Snapshot& s = r.snapshots.back();
    for (std::size_t i = 0; i < s.size(); ++i) {
      ASSERT_NEAR(s.v[i][0], 0.3 * 0.5, 1e-12) << solver;
      ASSERT_NEAR(s.v[i][1], -0.5 * 0.5, 1e-12) << solver;
    }
  }
}

// The moving Voronoi mesh: free fall exact on the (moving, uniformly translating) mesh.
TEST(Gravity, VoronoiFreeFallIsExact) {
  const RunResult r = run_scene(
      "kelvin_helmholtz", "voronoi", 16,
      {"effects=[\"hydro\",\"gravity.uniform\"]", "effect_parameters={\"gravity.uniform\":{\"g\":[0.3,-0.5]}}",
       "initial.rho2=1", "initial.U1=0", "initial.U2=0", "initial.vy_amplitude=0", "t_end=0.5"},
      {}, true);
  const Snapshot& s = r.snapshots.back();
  for (std::size_t i = 0; i < s.size(); ++i) {
    // Round-off of the moving mesh (face velocities and volumes recomputed every step): 1e-10.
    ASSERT_NEAR(s.v[i][0], 0.3 * 0.5, 1e-9);
    ASSERT_NEAR(s.v[i][1], -0.5 * 0.5, 1e-9);
    ASSERT_NEAR(s.P[i], 2.5, 1e-8);
  }
}

// The moving mesh keeps the hydrostatic box at rest: the mesh bound 1e-3, stated at 64x128 and t = 5,
// where it measures 5.2e-6 (69 CPU s, too slow for ctest). ctest runs 32x64 to the same t = 5 with
// the same bound: the residual is the discretisation error of the balance (O(dx^2) in the interior,
// none at the walls, whose images continue the local hydrostatic state exactly), larger on the
// coarser mesh, so the coarse check is the stricter one.
TEST(Gravity, HydrostaticBoxStaysAtRestOnTheMovingMesh) {
  const RunResult r = run_scene("hydrostatic_box", "voronoi", 32);
  const double m = metric(r, "velocity_max_over_cs");
  ::testing::Test::RecordProperty("hydrostatic_box_32_voronoi_vmax_over_cs", std::to_string(m));
  EXPECT_LE(m, 1e-3);
  EXPECT_LT(metric(r, "mass_rel_err"), 1e-14);
}

// MFM and MFV hold the hydrostatic box within the particle bound with the Wendland C4 kernel (60
// neighbours). The scene starts particle codes on the mesh's square lattice with masses rho V
// (particles: equal_volume). Measured at 64x128, t = 5: MFM 1.0e-5, MFV 1.0e-5 (from the lattice
// stretched to equal masses: 2.2e-3 / 1.8e-3, its anisotropic, varying spacing gives the kernel sums an
// E0-type error that drives vertical standing waves). With the default cubic spline (20 neighbours)
// the lattice is unstable to horizontal rearrangement, growing from round-off: 1.6e-2 / 1.2e-2 at t =
// 5 (stretched: 1.2e-2 / 1.1e-2), over the bound; with Wendland C4 it stays at round-off. ctest runs
// 32x64 to the same t = 5 (measured 2.5e-5 MFM, 3.7e-5 MFV; max over t 3.7e-5 / 5.9e-5).
TEST(Gravity, HydrostaticBoxStaysAtRestWithParticles) {
  for (const std::string solver : {"mfm", "mfv"}) {
    const RunResult r = run_scene("hydrostatic_box", solver, 32, {}, {"kernel=wendland_c4"});
    const double m = metric(r, "velocity_max_over_cs");
    ::testing::Test::RecordProperty("hydrostatic_box_32_" + solver + "_wendland_c4_vmax_over_cs", std::to_string(m));
    EXPECT_LE(m, 1e-2) << solver;
  }
}

// Rayleigh-Taylor: the mixing layer grows from its initial ~0.15 (5%..95% of the tanh profile).
TEST(Gravity, RayleighTaylorMixingLayerGrows) {
  const RunResult r = run_scene("rayleigh_taylor", "cartesian", 32);
  const double h0 = metric(r, "mixing_layer_height", 0.4), h1 = metric(r, "mixing_layer_height", 3.6);
  ::testing::Test::RecordProperty("rt_32_h_0.4", std::to_string(h0));
  ::testing::Test::RecordProperty("rt_32_h_3.6", std::to_string(h1));
  EXPECT_GT(h0, 0.1);
  EXPECT_GT(h1, 2 * h0);
  EXPECT_LT(metric(r, "mass_rel_err", 3.6), 1e-14);
}

// A uniform tracer stays uniform to round-off in a non-uniform flow: the scalar flux is the mass flux
// times c (both integrators).
TEST(Scalar, UniformTracerStaysExact) {
  for (const std::string integ : {"vl2", "muscl_hancock", "voronoi", "mfv"}) {
    const bool vor = integ == "voronoi" || integ == "mfv";
    const RunResult r =
        run_scene("kelvin_helmholtz", vor ? integ : "cartesian", vor ? 16 : 32,
                  {"effects=[\"hydro\",\"scalar\"]", "effect_parameters={\"scalar\":{\"uniform\":0.3}}", "t_end=0.5"},
                  vor ? std::vector<std::string>{} : std::vector<std::string>{"integrator=" + integ}, true);
    const Snapshot& s = r.snapshots.back();
    ASSERT_EQ(s.scalar.size(), s.size());
    for (std::size_t i = 0; i < s.size(); ++i) ASSERT_NEAR(s.scalar[i], 0.3, 1e-14) << integ << " " << i;
  }
}

// The KHI tracer: total tracer mass sum rho c V conserved to round-off, c stays within [0, 1], and the
// mixed volume (0.1 < c < 0.9) grows as the billows roll up.
TEST(Scalar, KelvinHelmholtzTracerConservesAndMixes) {
  for (const std::string solver : {"cartesian", "voronoi", "mfv"}) {
    SCOPED_TRACE(solver);
    const RunResult r =
        run_scene("kelvin_helmholtz", solver, 32,
                  {"effects=[\"hydro\",\"scalar\"]", "metrics=[\"mixed_volume_fraction\"]", "t_end=2.1"}, {}, true);
    testing_support::expect_tracer_conserved(r.snapshots.front(), r.snapshots.back());
    EXPECT_GT(metric(r, "mixed_volume_fraction", 2.1), metric(r, "mixed_volume_fraction", 0.5));
  }
}

// MFM particles carry their tracer exactly: between outputs every particle moved and kept its c bit
// for bit (ids are stable).
TEST(Scalar, MfmParticlesCarryTheirTracerExactly) {
  const RunResult r = run_scene("kelvin_helmholtz_mixing", "mfm", 16, {"t_end=1"}, {}, true);
  ASSERT_EQ(r.snapshots.size(), 2u);
  const Snapshot &a = r.snapshots.front(), &b = r.snapshots.back();
  ASSERT_EQ(b.scalar.size(), b.size());
  int moved = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]);
    ASSERT_EQ(a.scalar[i], b.scalar[i]) << i;
    moved += a.x[i][1] != b.x[i][1];
  }
  EXPECT_GT(moved, int(b.size()) / 2);
}

// PROBLEMS.md `shear_wave`: decays as exp(-nu k^2 t) within 1% at 128 elements per wavelength
// (against the exact solution projected alike at the element positions; `exact` scores 0).
TEST(Viscosity, ShearWaveDecaysAtTheViscousRate) {
  for (const std::string solver : {"cartesian", "voronoi", "mfm", "mfv"}) {
    const RunResult r = run_scene("shear_wave", solver, 128);
    const double e = metric(r, "shear_wave_decay_rel_err");
    ::testing::Test::RecordProperty("shear_wave_128_rel_err_" + solver, std::to_string(e));
    EXPECT_LE(std::abs(e), 0.01) << solver;
    // Without viscosity the wave would not decay at all (the bound is not trivially met).
    EXPECT_LT(metric(r, "shear_wave_amplitude"), 0.5e-3) << solver;
    EXPECT_LT(metric(r, "energy_rel_err"), 1e-13) << solver;
  }
}

// Viscosity and conduction are fluxes: mass, momentum and energy conserved to round-off.
TEST(Viscosity, ViscosityAndConductionConserve) {
  for (const std::string solver : {"cartesian", "voronoi", "mfm", "mfv"}) {
    SCOPED_TRACE(solver);
    const RunResult r = run_scene("kelvin_helmholtz_lecoanet", solver, solver == "cartesian" ? 32 : 16,
                                  {"effect_parameters={\"viscosity\":{\"nu\":1e-3},\"conduction\":{\"chi\":1e-3}}",
                                   "initial.delta_rho=1", "t_end=0.5"});
    EXPECT_LT(metric(r, "mass_rel_err"), 1e-13);
    EXPECT_LT(metric(r, "energy_rel_err"), 1e-13);
    EXPECT_LT(metric(r, "momentum_err"), 1e-13);
    ASSERT_EQ(r.results["effects"].size(), 4u);  // hydro, scalar, viscosity, conduction
  }
}

// A run with effects interrupted and restarted from its checkpoint ends bit-identical to one straight
// through: the effect state (tracer) is checkpointed, the effect set comes back from the scene.
TEST(EffectRegistry, RestartWithEffectsIsBitIdentical) {
  namespace fs = std::filesystem;
  for (const std::string solver : {"cartesian", "voronoi", "mfv", "sph"}) {
    SCOPED_TRACE(solver);
    const std::vector<std::string> sets = {"effects=[\"hydro\",\"gravity.uniform\",\"scalar\"]", "t_end=0.8"};
    const RunResult a = run_scene("rayleigh_taylor", solver, 16, sets, {}, true);
    const fs::path dir = fs::temp_directory_path() / ("hb_fx_restart_" + std::to_string(::getpid()) + solver);
    fs::remove_all(dir);
    RunRequest r;
    r.scene = "rayleigh_taylor";
    r.solver = solver;
    r.n = 16;
    r.sets = sets;
    r.out_dir = dir.string();
    r.snapshots = false;
    r.checkpoint_every = 0.1;
    r.max_steps = 40;
    ASSERT_EQ(run(r).status, "interrupted");
    RunRequest q;
    q.restart = (dir / "checkpoint.h5").string();
    q.out_dir = dir.string();
    q.snapshots = false;
    q.keep_snapshots_in_memory = true;
    const RunResult b = run(q);
    ASSERT_EQ(b.status, "completed");
    const Snapshot &sa = a.snapshots.back(), &sb = b.snapshots.back();
    ASSERT_EQ(sa.size(), sb.size());
    ASSERT_EQ(sb.scalar.size(), sb.size());
    for (std::size_t i = 0; i < sa.size(); ++i) {
      ASSERT_EQ(sa.rho[i], sb.rho[i]) << i;
      ASSERT_EQ(sa.v[i][1], sb.v[i][1]) << i;
      ASSERT_EQ(sa.scalar[i], sb.scalar[i]) << i;
    }
    fs::remove_all(dir);
  }
}

// ------------------------------------------------------------------------------------------------ SPH
// SPH (solvers/sph, both formulations) with every effect: docs/sph.md and docs/effects.md give the
// numbers measured at the bound resolutions.

const std::vector<std::string> kFormulations = {"formulation=psph", "formulation=tsph"};

// A hydro-only SPH run with the effect code compiled in matches, bit for bit, the same runs made by the
// build before SPH had effects (commit 11504b6; tests/effects/sph_pre_effects_baseline.json, written
// from its results.json files by hand-run `hydrobench run`, see the file's "made_from").
TEST(EffectRegistry, SphHydroOnlyRunMatchesThePreEffectsBuildBitForBit) {
  std::ifstream in(source_dir() + "/tests/effects/sph_pre_effects_baseline.json");
  ASSERT_TRUE(in);
  const nlohmann::json base = nlohmann::json::parse(in);
  int compared = 0;
  for (auto& e : base["entries"]) {
    std::vector<std::string> sets, opts;
    for (auto& x : e["sets"]) sets.push_back(x);
    for (auto& x : e["opts"]) opts.push_back(x);
    const RunResult r = run_scene(e["scene"], "sph", e["n"].get<int>(), sets, opts);
    ASSERT_EQ(r.results["effects"].size(), 1u);
    EXPECT_EQ(r.results["effects"][0]["name"], "hydro");
    for (auto& [k, v] : e["summary"].items()) {
      if (!v.is_number() || !r.results["summary"].contains(k)) continue;
      EXPECT_EQ(r.results["summary"][k].get<double>(), v.get<double>()) << e["scene"] << " " << k;
      ++compared;
    }
    EXPECT_EQ(r.results["steps"], e["steps"]) << e["scene"];
  }
  EXPECT_GT(compared, 10);
}

// Listing gravity with g = 0 and a scalar runs the effects' code paths (rates pass, tracer) and must
// change nothing in the hydro state.
TEST(Gravity, SphZeroGravityAndScalarAreBitIdenticalToHydroOnly) {
  for (const std::string& f : kFormulations) {
    SCOPED_TRACE(f);
    const RunResult a = run_scene("kelvin_helmholtz", "sph", 16, {"t_end=0.3"}, {f}, true);
    const RunResult b = run_scene("kelvin_helmholtz", "sph", 16,
                                  {"effects=[\"hydro\",\"gravity.uniform\",\"scalar\"]",
                                   "effect_parameters={\"gravity.uniform\":{\"g\":[0,0]}}", "t_end=0.3"},
                                  {f}, true);
    const Snapshot &sa = a.snapshots.back(), &sb = b.snapshots.back();
    ASSERT_EQ(sa.size(), sb.size());
    for (std::size_t i = 0; i < sa.size(); ++i) {
      ASSERT_EQ(sa.x[i][0], sb.x[i][0]) << i;
      ASSERT_EQ(sa.rho[i], sb.rho[i]) << i;
      ASSERT_EQ(sa.u[i], sb.u[i]) << i;
      ASSERT_EQ(sa.v[i][0], sb.v[i][0]) << i;
      ASSERT_EQ(sa.v[i][1], sb.v[i][1]) << i;
    }
    ASSERT_EQ(b.results["effects"].size(), 3u);
  }
}

// A uniform periodic lattice falls freely: the pressure forces cancel by symmetry, so v = g t (the
// leapfrog integrates a constant acceleration exactly) and the thermal state does not change.
TEST(Gravity, SphFreeFallIsExact) {
  for (const std::string& f : kFormulations) {
    SCOPED_TRACE(f);
    const RunResult r = run_scene(
        "kelvin_helmholtz", "sph", 16,
        {"effects=[\"hydro\",\"gravity.uniform\"]", "effect_parameters={\"gravity.uniform\":{\"g\":[0.3,-0.5]}}",
         "initial.rho2=1", "initial.U1=0", "initial.U2=0", "initial.vy_amplitude=0", "particles=lattice", "t_end=0.5"},
        {f}, true);
    const Snapshot &s0 = r.snapshots.front(), &s = r.snapshots.back();
    for (std::size_t i = 0; i < s.size(); ++i) {
      ASSERT_NEAR(s.v[i][0], 0.3 * 0.5, 1e-12) << i;
      ASSERT_NEAR(s.v[i][1], -0.5 * 0.5, 1e-12) << i;
      // the SPH sums of the lattice (P = 2.4988 for the IC's 2.5: the kernel's lattice sum) do not change
      ASSERT_NEAR(s.P[i], s0.P[i], 1e-12) << i;
    }
  }
}

// PROBLEMS.md `hydrostatic_box` with SPH: the stratified box stays at rest within the particle bound
// 1e-2 (stated at 64x128, t = 5; ctest runs 32x64 to t = 5), with the Wendland C4 kernel and GADGET-2's
// constant viscosity (alpha = 1), from the scene's square lattice with masses rho V. Measured at
// 64x128, t = 5: psph 1.6e-3 (max over t 2.0e-3), tsph 6.4e-4; at 32x64 (max over t = 1..5) psph
// 4.9e-3, tsph 4.8e-3. The default options fail: the cubic spline lets the lattice rearrange (psph
// 4.2e-2, tsph 4.0e-2 at 64x128, t = 5), and the Cullen-Dehnen switch, which sees no shock, leaves
// lattice noise undamped. From the lattice stretched to equal masses (y spacing 2 times the x spacing
// at the top, 0.58 times at the bottom) this configuration burst to 2.1e-2 / 2.4e-2 after t ~ 3 in
// the top layer. The frozen wall layers are checked to be frozen: their particles end where they began.
TEST(Gravity, HydrostaticBoxStaysAtRestWithSph) {
  for (const std::string& f : kFormulations) {
    SCOPED_TRACE(f);
    const RunResult r = run_scene("hydrostatic_box", "sph", 32, {}, {f, "kernel=wendland_c4", "av_switch=none"}, true);
    double m = 0;
    for (double t : {1, 2, 3, 4, 5}) m = std::max(m, metric(r, "velocity_max_over_cs", t));
    ::testing::Test::RecordProperty("hydrostatic_box_32_sph_" + f + "_vmax_over_cs", std::to_string(m));
    EXPECT_LE(m, 1e-2);
    EXPECT_LT(metric(r, "mass_rel_err"), 1e-14);
    testing_support::expect_frozen_layer_held(r);
  }
}

// Rayleigh-Taylor with SPH: the mixing layer grows from its initial ~0.15.
TEST(Gravity, SphRayleighTaylorMixingLayerGrows) {
  const RunResult r = run_scene("rayleigh_taylor", "sph", 16);
  const double h0 = metric(r, "mixing_layer_height", 0.4), h1 = metric(r, "mixing_layer_height", 3.6);
  ::testing::Test::RecordProperty("rt_16_sph_h_0.4", std::to_string(h0));
  ::testing::Test::RecordProperty("rt_16_sph_h_3.6", std::to_string(h1));
  EXPECT_GT(h0, 0.1);
  EXPECT_GT(h1, 2 * h0);
  EXPECT_LT(metric(r, "mass_rel_err", 3.6), 1e-14);
}

// SPH particles carry their tracer exactly: a uniform tracer stays uniform bit for bit, and in the KHI
// every particle keeps its c while it moves.
TEST(Scalar, SphParticlesCarryTheirTracerExactly) {
  for (const std::string& f : kFormulations) {
    SCOPED_TRACE(f);
    const RunResult u = run_scene(
        "kelvin_helmholtz", "sph", 16,
        {"effects=[\"hydro\",\"scalar\"]", "effect_parameters={\"scalar\":{\"uniform\":0.3}}", "t_end=0.5"}, {f}, true);
    const Snapshot& su = u.snapshots.back();
    ASSERT_EQ(su.scalar.size(), su.size());
    for (std::size_t i = 0; i < su.size(); ++i) ASSERT_EQ(su.scalar[i], 0.3) << i;
    const RunResult r = run_scene("kelvin_helmholtz_mixing", "sph", 16, {"t_end=1"}, {f}, true);
    ASSERT_EQ(r.snapshots.size(), 2u);
    const Snapshot &a = r.snapshots.front(), &b = r.snapshots.back();
    ASSERT_EQ(b.scalar.size(), b.size());
    int moved = 0, marked = 0;
    for (std::size_t i = 0; i < b.size(); ++i) {
      ASSERT_EQ(a.id[i], b.id[i]);
      ASSERT_EQ(a.scalar[i], b.scalar[i]) << i;
      moved += a.x[i][1] != b.x[i][1];
      marked += a.scalar[i] > 0.5;
    }
    EXPECT_GT(moved, int(b.size()) / 2);
    EXPECT_GT(marked, int(b.size()) / 4);  // the tracer marks the dense band, not a constant
  }
}

// PROBLEMS.md `shear_wave` with SPH: decays as exp(-nu k^2 t) within 1% at 128 particles per wavelength.
// With the Wendland C4 kernel (60 neighbours): measured +0.30% (both formulations). The default cubic
// spline (20 neighbours) cannot hold the scene's lattice: a sheared square lattice feels a spurious
// restoring pressure force (the lattice sums of the SPH force are not the integrals; without viscosity
// the wave oscillates, its amplitude crossing zero near t = 0.9), and the measured error is -159%
// (quintic: -6% amplitude drift without viscosity; Wendland C4 +0.1%). docs/sph.md has the table.
void sph_shear_wave(const std::string& f) {
  {
    const RunResult r = run_scene("shear_wave", "sph", 128, {}, {f, "kernel=wendland_c4"});
    const double e = metric(r, "shear_wave_decay_rel_err");
    ::testing::Test::RecordProperty("shear_wave_128_rel_err_sph_" + f, std::to_string(e));
    EXPECT_LE(std::abs(e), 0.01);
    EXPECT_LT(metric(r, "shear_wave_amplitude"), 0.5e-3);  // it did decay (A = 1e-3 at t = 0)
    EXPECT_LT(metric(r, "momentum_err"), 1e-12);
    ASSERT_EQ(r.results["effects"].size(), 2u);
    EXPECT_EQ(r.results["effects"][1]["name"], "viscosity");
    EXPECT_GT(r.results["effects"][1]["cpu_seconds"].get<double>(), 0);
  }
}
TEST(Viscosity, SphShearWaveDecaysAtTheViscousRatePsph) { sph_shear_wave("formulation=psph"); }
TEST(Viscosity, SphShearWaveDecaysAtTheViscousRateTsph) { sph_shear_wave("formulation=tsph"); }

// The SPH diffusion operators themselves (interactions.hpp diffusion_pair) on a square lattice with the
// default cubic kernel and 20 neighbours, at 128 particles per wavelength: conduction of u = cos(kx)
// gives du/dt = -chi k^2 u, the viscous Laplacian of v_y = cos(kx) gives dv_y/dt = -nu k^2 v_y, and the
// compressional part of v_x = sin(kx) (div v = k cos(kx) given exactly) adds its third: dv_x/dt =
// -(4/3) nu k^2 v_x at the crest. Each within 1% (lattice sums, computed by hand: +0.37% for the Laplacian);
// each pair's momentum and conducted heat are antisymmetric (conservation to round-off).
TEST(Viscosity, SphDiffusionOperatorsOnALattice) {
  const Kernel K(KernelKind::cubic, 2);
  const double dx = 1.0 / 128, k = 2 * M_PI, m = dx * dx, nu = 0.01, chi = 0.02;
  std::vector<Vec3> off;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j) off.push_back(Vec3{i * dx, j * dx, 0});
  auto sum_f = [&](double H) {
    double s = 0;
    for (auto& d : off) s += K.f(std::sqrt(dot(d, d)) / H);
    return s;
  };
  // support radius from the effective neighbour number pi H^2 n = 20 (bisection), density from the sum
  double lo = 1.5 * dx, hi = 4.5 * dx;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (unit_ball_volume(2) * mid * mid * K.norm(mid) * sum_f(mid) > 20 ? hi : lo) = mid;
  }
  const double H = 0.5 * (lo + hi), rho = m * K.norm(H) * sum_f(H);
  auto part = [&](const Vec3& x, int field) {
    sph::DiffusionPart p;
    p.m = m;
    p.H = H;
    p.rho = rho;
    if (field == 0) p.u = std::cos(k * x[0]);
    if (field == 1) p.v = Vec3{0, std::cos(k * x[0]), 0};
    if (field == 2) {
      p.v = Vec3{std::sin(k * x[0]), 0, 0};
      p.divv = k * std::cos(k * x[0]);
    }
    return p;
  };
  // rates at the lattice point x0 (u and v_y at their crest x0 = 0, v_x at x0 = 1/4)
  auto rate = [&](int field, double x0, double nu_, double chi_) {
    const sph::DiffusionPart A = part(Vec3{x0, 0, 0}, field);
    double du = 0, dv[2] = {0, 0};
    for (auto& d : off) {
      if (dot(d, d) == 0) continue;
      const sph::DiffusionPart B = part(Vec3{x0 + d[0], d[1], 0}, field);
      const auto r = sph::diffusion_pair<2>(A, B, d, K, nu_, chi_);
      const Vec3 back{-d[0], -d[1], 0};
      const auto q = sph::diffusion_pair<2>(B, A, back, K, nu_, chi_);
      EXPECT_NEAR(r.F[0], -q.F[0], 1e-15 * (std::abs(r.F[0]) + 1e-300));
      EXPECT_NEAR(r.F[1], -q.F[1], 1e-15 * (std::abs(r.F[1]) + 1e-300));
      if (chi_ > 0) {
        EXPECT_EQ(r.eA + r.eB, 0.0);
      }
      du += r.eA / m;
      dv[0] += r.F[0] / m;
      dv[1] += r.F[1] / m;
    }
    return std::array<double, 3>{du, dv[0], dv[1]};
  };
  const double cond = rate(0, 0, 0, chi)[0] / (-chi * k * k);
  const double lap = rate(1, 0, nu, 0)[2] / (-nu * k * k);
  const double comp = rate(2, 0.25, nu, 0)[1] / (-4.0 / 3.0 * nu * k * k);
  ::testing::Test::RecordProperty("sph_conduction_rate_ratio", std::to_string(cond));
  ::testing::Test::RecordProperty("sph_viscous_laplacian_ratio", std::to_string(lap));
  ::testing::Test::RecordProperty("sph_viscous_compressional_ratio", std::to_string(comp));
  EXPECT_NEAR(cond, 1, 0.01);
  EXPECT_NEAR(lap, 1, 0.01);
  EXPECT_NEAR(comp, 1, 0.01);
}

// Viscosity and conduction with SPH: pair terms antisymmetric, so mass and momentum are conserved to
// round-off; the leapfrog conserves the total energy to its truncation error, which the diffusion terms
// must not raise above the hydro-only run's own (they conserve it exactly in continuous time).
TEST(Viscosity, SphViscosityAndConductionConserve) {
  for (const std::string& f : kFormulations) {
    SCOPED_TRACE(f);
    const std::vector<std::string> sets = {"initial.delta_rho=1", "t_end=0.5"};
    std::vector<std::string> fx = sets;
    fx.push_back("effect_parameters={\"viscosity\":{\"nu\":1e-3},\"conduction\":{\"chi\":1e-3}}");
    std::vector<std::string> hydro = sets;
    hydro.push_back("effects=[\"hydro\"]");
    hydro.push_back("effect_parameters={}");
    const RunResult r = run_scene("kelvin_helmholtz_lecoanet", "sph", 16, fx, {f});
    const RunResult h = run_scene("kelvin_helmholtz_lecoanet", "sph", 16, hydro, {f});
    EXPECT_LT(metric(r, "mass_rel_err"), 1e-14);
    EXPECT_LT(metric(r, "momentum_err"), 1e-12);
    EXPECT_LT(metric(r, "energy_rel_err"), 2 * metric(h, "energy_rel_err") + 1e-6);
    ASSERT_EQ(r.results["effects"].size(), 4u);  // hydro, scalar, viscosity, conduction
  }
}

}  // namespace
}  // namespace hb
