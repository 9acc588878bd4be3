// Scene files: every scene in problems/ loads; malformed scenes and options are rejected with the
// file, the key path and the expectation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "harness/paths.hpp"
#include "harness/registry.hpp"
#include "problems/ic_builders.hpp"
#include "problems/scene_loader.hpp"
#include "problems/vocabulary/errors.hpp"

using namespace hb;

namespace {

Scene load(const std::string& name, std::vector<std::string> sets = {}, const std::string& tier = "quick", int n = 0) {
  return load_scene({name, problems_dir(), tier, n, std::move(sets)});
}

std::string error_of(const std::string& name, std::vector<std::string> sets) {
  try {
    load(name, std::move(sets));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Scenes, EverySceneLoadsInEveryTier) {
  const auto names = list_scenes(problems_dir());
  ASSERT_GE(names.size(), 25u);
  for (auto& n : names)
    for (auto tier : {"quick", "standard", "thesis"}) {
      SCOPED_TRACE(n + " " + tier);
      Scene s;
      ASSERT_NO_THROW(s = load(n, {}, tier));
      EXPECT_GT(s.n, 0);
      EXPECT_GT(s.gamma, 1);
      ASSERT_TRUE(s.initial);
      EXPECT_DOUBLE_EQ(s.outputs.back(), s.t_end);
    }
}

TEST(Scenes, DerivedSceneMergesParent) {
  const Scene s = load("gresho_boost");
  EXPECT_EQ(s.parent, "gresho");
  EXPECT_NEAR(s.gamma, 5.0 / 3.0, 1e-15);
  EXPECT_EQ(s.dim, 2);
  EXPECT_DOUBLE_EQ(s.t_end, 3);
  // The bulk flow is in the initial state.
  const Primitive w = s.initial->at({0.9, 0.9, 0});
  EXPECT_DOUBLE_EQ(w.v[0], 3);
}

// AREPO's Gresho start (examples/gresho_2d/create.py): a centre point and rings of radius i/N holding
// floor(2 pi i) points each, clipped to the box, states as point values.
TEST(Scenes, PolarMeshPointsAreArepoRings) {
  const Scene s = load("gresho_boost", {}, "quick", 40);
  ASSERT_EQ(s.mesh_points, "polar");
  const ElementSet e = build_mesh_points(s);
  ASSERT_GT(e.size(), 1500u);
  EXPECT_LT(e.size(), 1700u);  // about N^2 points: the rings' density is 1/d^2
  EXPECT_DOUBLE_EQ(e.x[0][0], 0.5);
  EXPECT_DOUBLE_EQ(e.x[0][1], 0.5);
  std::size_t inner = 0;  // points on the rings wholly inside the box (r < 0.5): sum floor(2 pi i)
  for (std::size_t k = 0; k < e.size(); ++k) {
    const double x = e.x[k][0], y = e.x[k][1];
    EXPECT_TRUE(x >= 0 && x < 1 && y >= 0 && y < 1);
    const double r = std::hypot(x - 0.5, y - 0.5);
    const double ring = r * 40;
    EXPECT_NEAR(ring, std::round(ring), 1e-9);
    if (r < 0.5 - 1e-9) ++inner;
    const Primitive w = s.initial->at(e.x[k]);
    EXPECT_EQ(e.w[k].P, w.P);
    EXPECT_EQ(e.w[k].v[0], w.v[0]);
  }
  std::size_t expect_inner = 1;
  for (int i = 1; i < 20; ++i) expect_inner += std::size_t(2 * std::numbers::pi * i);
  EXPECT_EQ(inner, expect_inner);
  // The random ring phases come from the scene's seed.
  Scene s2 = s;
  EXPECT_EQ(build_mesh_points(s2).x, e.x);
  s2.seed = 2;
  EXPECT_NE(build_mesh_points(s2).x, e.x);
  // Other meshes keep the Cartesian cells; polar points are 2D only.
  const Scene lat = load("gresho", {}, "quick", 16);
  EXPECT_EQ(build_mesh_points(lat).size(), 256u);
  Scene s3 = load("sedov");
  s3.mesh_points = "polar";
  EXPECT_THROW(build_mesh_points(s3), ConfigError);
}

TEST(Scenes, OverridesReadNaturally) {
  const Scene s = load("sod", {"t_end=1", "gamma=1.6", "initial.left.rho=2"});
  EXPECT_DOUBLE_EQ(s.t_end, 1);
  EXPECT_DOUBLE_EQ(s.gamma, 1.6);
  EXPECT_DOUBLE_EQ(s.initial->at({-5, 0, 0}).rho, 2);
  EXPECT_EQ(load("sod", {}, "quick", 100).n, 100);
}

TEST(Scenes, BadValuesNameTheKey) {
  EXPECT_NE(error_of("sod", {"gamma=1"}).find("gamma"), std::string::npos);
  EXPECT_NE(error_of("sod", {"gamma=0.5"}).find("gamma"), std::string::npos);
  EXPECT_NE(error_of("sod", {"initial.left.rho=-1"}).find("initial.left.rho"), std::string::npos);
  EXPECT_NE(error_of("sod", {"initial.right.P=-1"}).find("initial.right.P"), std::string::npos);
  EXPECT_NE(error_of("sod", {"tiers.quick.n=0"}).find("tiers.quick.n"), std::string::npos);
  EXPECT_NE(error_of("sod", {"t_end=\"late\""}).find("t_end"), std::string::npos);
  EXPECT_NE(error_of("sod", {"gama=1.4"}).find("gama: unknown key"), std::string::npos);
  EXPECT_NE(error_of("sod", {"initial.lft={}"}).find("initial.lft"), std::string::npos);
  EXPECT_NE(error_of("sod", {"boundary.0=sticky"}).find("boundary.0"), std::string::npos);
  EXPECT_NE(error_of("sod", {"metrics.0=l1_nonsense"}), "x");  // unknown metrics are checked by the runner
  EXPECT_NE(error_of("gresho", {"box.hi=[1]"}).find("box.hi"), std::string::npos);
  EXPECT_NE(error_of("no_such_scene", {}).find("no such scene"), std::string::npos);
  // The message names the file.
  EXPECT_NE(error_of("sod", {"gamma=1"}).find("sod.json"), std::string::npos);
}

TEST(Scenes, GridShapeFollowsTheBox) {
  const Scene s = load("blob_2d", {}, "quick", 20);
  const auto g = s.grid_shape();
  EXPECT_EQ(g[0], 20);
  EXPECT_EQ(g[1], 60);
  EXPECT_EQ(g[2], 1);
}

TEST(Options, ValidatedLikeSceneKeys) {
  const auto& info = find_solver("cartesian");
  EXPECT_NO_THROW(SolverOptions::resolve(info.options, {{"cfl", 0.3}}));
  EXPECT_THROW(SolverOptions::resolve(info.options, {{"cfl", 1.5}}), ConfigError);
  EXPECT_THROW(SolverOptions::resolve(info.options, {{"cfl", 0.0}}), ConfigError);
  EXPECT_THROW(SolverOptions::resolve(info.options, {{"cfl", "fast"}}), ConfigError);
  EXPECT_THROW(SolverOptions::resolve(info.options, {{"limiter", "superbee!"}}), ConfigError);
  try {
    SolverOptions::resolve(info.options, {{"kernal", "cubic"}});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("opt.kernal"), std::string::npos);
  }
  const auto o = SolverOptions::resolve(info.options, {{"limiter", "mc"}});
  EXPECT_EQ(o.label("cartesian"), "cartesian[limiter=mc]");
}

TEST(Options, UnknownSolverListsTheAvailableOnes) {
  try {
    find_solver("voronoi_typo");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cartesian"), std::string::npos);
  }
}

TEST(Cells, AveragesAreConservative) {
  // A cut cell of Sod gets the exact mass of its two parts.
  const Scene s = load("sod_toro1", {}, "quick", 3);  // cells [0,1/3), [1/3,2/3), [2/3,1]
  const ElementSet e = build_cells(s);
  ASSERT_EQ(e.size(), 3u);
  const double third = 1.0 / 3.0;
  EXPECT_NEAR(e.mass[1], (0.5 - third) * 1.0 + (2 * third - 0.5) * 0.125, 1e-14);
  EXPECT_NEAR(e.mass[0], third, 1e-14);
}

TEST(Cells, SedovEnergyGoesIntoTheCentralCells) {
  const Scene s = load("sedov_2d", {}, "quick", 16);
  const ElementSet e = build_cells(s);
  double E = 0;
  int hot = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double u = e.w[i].P / ((s.gamma - 1) * e.w[i].rho);
    E += e.mass[i] * u;
    if (e.w[i].P > 1) ++hot;
  }
  EXPECT_EQ(hot, 16);  // 4^2
  EXPECT_NEAR(E, 1.0 + 1e-6 / (s.gamma - 1), 1e-12);
}
