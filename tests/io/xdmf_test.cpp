// Every snapshot opens in ParaView / VisIt through its XDMF sidecar (issue 24, item 2), checked with
// real readers: ParaView's pvpython (Debian's python3-paraview) reads the Cartesian mesh in 1D, 2D
// and 3D as a structured grid whose cell data and cell centres equal the snapshot's Density and
// Coordinates cell by cell, and the run's snapshots.xdmf as a time series with the output times;
// python3-meshio reads the particle and moving-mesh point sets (explicit Polyvertex topology) with
// every field equal to its HDF5 dataset. A reader missing is a failure: scripts/install-deps.sh
// installs both, so CI runs these rather than skipping them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <tuple>
#include <nlohmann/json.hpp>

#include "harness/snapshot_io.hpp"
#include "io_test_util.hpp"

namespace hb {
namespace {

using hb::testing::ScratchDir;
using json = nlohmann::json;

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string script(const char* name) { return std::string(HB_SOURCE_DIR) + "/tests/io/scripts/" + name; }

json read_json(const std::string& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// hydrobench run SCENE --solver S --n N --out DIR; returns DIR.
std::string run(const ScratchDir& dir, const std::string& scene, const std::string& solver, int n,
                const std::string& extra = "") {
  const std::string out = dir.file(scene + "_" + solver);
  const std::string cmd = std::string(HB_BINARY_DIR) + "/hydrobench run " + scene + " --solver " + solver + " --n " +
                          std::to_string(n) + " --quiet " + extra + " --out " + out + " > " + dir.file("run.log") +
                          " 2>&1";
  EXPECT_EQ(sh(cmd), 0) << cmd;
  return out;
}

bool have_pvpython() { return sh("command -v pvpython > /dev/null 2>&1") == 0; }
bool have_meshio() { return sh("/usr/bin/python3 -c 'import meshio, h5py' > /dev/null 2>&1") == 0; }

void check_mesh(const ScratchDir& dir, const std::string& scene, int n, int dim) {
  const std::string out = run(dir, scene, "cartesian", n);
  const json R = read_json(out + "/results.json");
  const std::string res = dir.file(scene + "_pv.json");
  const std::string last = out + "/" + R["outputs"].back()["xdmf"].get<std::string>();
  const std::string cmd = "pvpython " + script("xdmf_mesh_check.py") + " " + last + " " + out + "/snapshots.xdmf " +
                          res + " > " + dir.file("pv.log") + " 2>&1";
  ASSERT_EQ(sh(cmd), 0) << cmd;
  const json pv = read_json(res);
  const Snapshot s = read_snapshot(out + "/" + R["outputs"].back()["snapshot"].get<std::string>());
  ASSERT_EQ(pv["cells"].get<std::size_t>(), s.size()) << scene;
  EXPECT_EQ(pv["class"], "vtkUniformGrid") << scene;
  for (std::size_t i = 0; i < s.size(); ++i) {
    ASSERT_EQ(pv["density"][i].get<double>(), s.rho[i]) << scene << " cell " << i;
    ASSERT_EQ(pv["velocity_x"][i].get<double>(), s.v[i][0]) << scene << " cell " << i;
    for (int a = 0; a < dim; ++a)
      ASSERT_NEAR(pv["centres"][i][a].get<double>(), s.x[i][a], 1e-9) << scene << " cell " << i << " axis " << a;
  }
  // the domain is the scene's box, lower corner included
  const json box = R["scene_effective"]["box"];
  for (int a = 0; a < dim; ++a) {
    EXPECT_NEAR(pv["bounds"][2 * a].get<double>(), box["lo"][a].get<double>(), 1e-12) << scene;
    EXPECT_NEAR(pv["bounds"][2 * a + 1].get<double>(), box["hi"][a].get<double>(), 1e-12) << scene;
  }
  // the series: one time per output, the outputs' times
  ASSERT_EQ(pv["times"].size(), R["outputs"].size()) << scene;
  for (std::size_t k = 0; k < R["outputs"].size(); ++k)
    EXPECT_DOUBLE_EQ(pv["times"][k].get<double>(), R["outputs"][k]["time"].get<double>()) << scene;
}

void check_points(const ScratchDir& dir, const std::string& scene, const std::string& solver, int n) {
  const std::string out = run(dir, scene, solver, n);
  const std::string res = dir.file(scene + "_" + solver + "_meshio.json");
  const json R = read_json(out + "/results.json");
  const std::string h5 = out + "/" + R["outputs"].back()["snapshot"].get<std::string>();
  const std::string cmd = "/usr/bin/python3 " + script("xdmf_points_check.py") + " " + out + "/" +
                          R["outputs"].back()["xdmf"].get<std::string>() + " " + h5 + " " + res + " > " +
                          dir.file("meshio.log") + " 2>&1";
  ASSERT_EQ(sh(cmd), 0) << cmd;
  const json m = read_json(res);
  const SnapshotHeader hd = read_snapshot_header(h5);
  EXPECT_EQ(m["points"].get<std::uint64_t>(), hd.num_particles) << solver;
  ASSERT_EQ(m["cell_blocks"].size(), 1u) << solver;
  EXPECT_EQ(m["cell_blocks"][0][0], "vertex") << solver;
  EXPECT_TRUE(m["topology_is_identity"].get<bool>()) << solver;
  EXPECT_TRUE(m["coordinates_equal"].get<bool>()) << solver;
  for (const char* f :
       {"Density", "Pressure", "InternalEnergy", "Masses", "Volume", "SmoothingLength", "Velocities", "ParticleIDs"}) {
    ASSERT_TRUE(m["fields_equal"].contains(f)) << solver << " " << f;
    EXPECT_TRUE(m["fields_equal"][f].get<bool>()) << solver << " " << f;
  }
}

TEST(Xdmf, ParaViewReadsTheCartesianMeshIn1D2D3D) {
  if (!have_pvpython()) FAIL() << "pvpython not installed (scripts/install-deps.sh installs python3-paraview)";
  ScratchDir dir;
  check_mesh(dir, "sod", 32, 1);
  check_mesh(dir, "gresho", 16, 2);
  check_mesh(dir, "sedov", 8, 3);
}

// The .athdf's own sidecar (Athena++ writes one beside each file): ParaView's XDMF Reader gives the
// scene's box and the cells of the snapshot, cell by cell.
TEST(Xdmf, ParaViewReadsTheAthdfSidecar) {
  if (!have_pvpython()) FAIL() << "pvpython not installed (scripts/install-deps.sh installs python3-paraview)";
  ScratchDir dir;
  for (auto [scene, n, dim] : {std::tuple{"sod", 32, 1}, std::tuple{"gresho", 16, 2}, std::tuple{"sedov", 8, 3}}) {
    const std::string out = run(dir, scene, "cartesian", n);
    const json R = read_json(out + "/results.json");
    const json& last = R["outputs"].back();
    const std::string res = dir.file(std::string(scene) + "_athdf.json");
    const std::string cmd = "pvpython " + script("athdf_xdmf_check.py") + " " + out + "/" +
                            last["athdf"].get<std::string>() + ".xdmf " + res + " > " + dir.file("pv.log") + " 2>&1";
    ASSERT_EQ(sh(cmd), 0) << cmd;
    const json pv = read_json(res);
    const Snapshot s = read_snapshot(out + "/" + last["snapshot"].get<std::string>());
    ASSERT_EQ(pv["cells"].get<std::size_t>(), s.size()) << scene;
    for (std::size_t i = 0; i < s.size(); ++i) {
      ASSERT_EQ(pv["rho"][i].get<double>(), s.rho[i]) << scene << " cell " << i;
      for (int a = 0; a < dim; ++a) ASSERT_NEAR(pv["centres"][i][a].get<double>(), s.x[i][a], 1e-9) << scene;
    }
    const json box = R["scene_effective"]["box"];
    for (int a = 0; a < dim; ++a) {
      EXPECT_NEAR(pv["bounds"][2 * a].get<double>(), box["lo"][a].get<double>(), 1e-12) << scene;
      EXPECT_NEAR(pv["bounds"][2 * a + 1].get<double>(), box["hi"][a].get<double>(), 1e-12) << scene;
    }
  }
}

TEST(Xdmf, MeshioReadsParticlesAndGenerators) {
  if (!have_meshio()) FAIL() << "python3-meshio not installed (scripts/install-deps.sh installs it)";
  ScratchDir dir;
  check_points(dir, "gresho", "mfm", 16);
  check_points(dir, "gresho", "sph", 16);
  check_points(dir, "gresho", "voronoi", 16);
  check_points(dir, "sedov", "mfv", 8);
}

TEST(Xdmf, SidecarNamesItsOwnSnapshotAndCarriesNoTime) {
  ScratchDir dir;
  const std::string out = run(dir, "gresho", "mfm", 8);
  std::ifstream in(out + "/snapshot_002.xdmf");
  std::stringstream t;
  t << in.rdbuf();
  const std::string x = t.str();
  EXPECT_NE(x.find("snapshot_002.h5:/PartType0/Density"), std::string::npos) << x;
  EXPECT_EQ(x.find("snapshot_001.h5"), std::string::npos) << x;
  EXPECT_EQ(x.find("<Time"), std::string::npos) << x;  // meshio refuses a Time element in a grid
  std::ifstream sin(out + "/snapshots.xdmf");
  std::stringstream st;
  st << sin.rdbuf();
  EXPECT_NE(st.str().find("CollectionType=\"Temporal\""), std::string::npos);
}

}  // namespace
}  // namespace hb
