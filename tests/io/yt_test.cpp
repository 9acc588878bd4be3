// yt (Debian's python3-yt, run by /usr/bin/python3, not whatever python3 is first on PATH) opens our
// snapshots with a bare yt.load(path) (issue 24 item 1): its SWIFT frontend, the particle count and
// total mass we wrote, densities in g/cm^3 equal to ours (code units declared as cgs), the scene's
// box as the domain [0, L] with every particle inside, and a 2D run's default slice with data in
// every pixel.
// Skipped only when /usr/bin/python3 or its yt module is absent (scripts/install-deps.sh installs
// python3-yt).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "harness/snapshot_io.hpp"
#include "io_test_util.hpp"

namespace hb {
namespace {

using hb::testing::ScratchDir;
using json = nlohmann::json;

constexpr const char* kPython = "/usr/bin/python3";

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

bool yt_available(const ScratchDir& dir) {
  if (::access(kPython, X_OK) != 0) return false;
  return run(std::string(kPython) + " -c 'import yt' >" + dir.file("probe.log") + " 2>&1") == 0;
}

struct YtView {
  std::string frontend;
  long long count = -1;
  double mass = NAN, mass_max = NAN, time = NAN, hsml_sum = NAN;
  long long id_max = -1;
};

YtView load_with_yt(const ScratchDir& dir, const std::string& snapshot, const std::string& load_args = "") {
  const std::string script = dir.file("check.py"), out = dir.file("yt.out"), log = dir.file("yt.log");
  {
    std::ofstream py(script);
    py << "import sys\n"
          "import yt\n"
          "yt.set_log_level(40)\n"
          "ds = yt.load(sys.argv[1]"
       << load_args
       << ")\n"
          "ad = ds.all_data()\n"
          "m = ad['PartType0', 'particle_mass'].to_value('code_mass')\n"
          "h = ad['PartType0', 'smoothing_length'].to_value('code_length')\n"
          "ids = ad['PartType0', 'particle_index']\n"
          "with open(sys.argv[2], 'w') as f:\n"
          "    f.write('%s\\n%d\\n%.17g\\n%.17g\\n%.17g\\n%.17g\\n%d\\n' % (type(ds).__name__, len(m), m.sum(),\n"
          "            m.max(), float(ds.current_time.to_value('code_time')), h.sum(), int(ids.max())))\n";
  }
  const int rc = run(std::string(kPython) + " " + script + " " + snapshot + " " + out + " >" + log + " 2>&1");
  EXPECT_EQ(rc, 0) << "yt failed:\n" << hb::testing::slurp(log);
  YtView v;
  std::ifstream in(out);
  in >> v.frontend >> v.count >> v.mass >> v.mass_max >> v.time >> v.hsml_sum >> v.id_max;
  return v;
}

// What yt makes of a snapshot's domain: edges, every particle inside, densities and their unit and
// (slice) the default z slice's pixels holding a finite, positive density.
json domain_with_yt(const ScratchDir& dir, const std::string& snapshot, bool slice) {
  const std::string script = dir.file("domain.py"), out = dir.file("domain.json"), log = dir.file("domain.log");
  {
    std::ofstream py(script);
    py << "import json, sys\n"
          "import numpy as np\n"
          "import yt\n"
          "yt.set_log_level(40)\n"
          "ds = yt.load(sys.argv[1])\n"
          "ad = ds.all_data()\n"
          "p = ad['PartType0', 'Coordinates'].to_value('code_length')\n"
          "le = ds.domain_left_edge.to_value('code_length')\n"
          "re = ds.domain_right_edge.to_value('code_length')\n"
          "rho = ad['gas', 'density']\n"
          "r = {'frontend': type(ds).__name__, 'left': [float(x) for x in le],\n"
          "     'width': [float(x) for x in ds.domain_width.to_value('code_length')],\n"
          "     'inside': bool(((p >= le) & (p <= re)).all()), 'density_unit': str(rho.units),\n"
          "     'density': [float(x) for x in rho.to_value('g/cm**3')]}\n"
          "if sys.argv[3] == '1':\n"
          "    a = np.array(yt.SlicePlot(ds, 'z', ('gas', 'density')).frb[('gas', 'density')])\n"
          "    r['slice_pixels'] = int(a.size)\n"
          "    r['slice_filled'] = int((np.isfinite(a) & (a > 0)).sum())\n"
          "json.dump(r, open(sys.argv[2], 'w'))\n";
  }
  const int rc = run(std::string(kPython) + " " + script + " " + snapshot + " " + out + " " + (slice ? "1" : "0") +
                     " >" + log + " 2>&1");
  EXPECT_EQ(rc, 0) << "yt failed:\n" << hb::testing::slurp(log);
  std::ifstream in(out);
  return rc == 0 ? json::parse(in) : json::object();
}

Snapshot lattice_snapshot(int nx, int ny, double t) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.5, 1.5);
  Snapshot s;
  s.dim = 2;
  s.time = t;
  s.resize(std::size_t(nx) * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t k = std::size_t(j) * nx + i;
      s.x[k] = {(i + 0.5) / nx, (j + 0.5) / ny, 0};
      s.v[k] = {0.1, -0.2, 0};
      s.mass[k] = U(rng) / (nx * ny);
      s.rho[k] = 1;
      s.P[k] = 2.5;
      s.u[k] = 3.75;
      s.h[k] = 1.5 / nx;
      s.volume[k] = s.mass[k];
      s.id[k] = k + 1;
    }
  return s;
}

TEST(SnapshotYt, YtOpensSnapshotWithSwiftFrontend) {
  ScratchDir dir;
  // yt is a required dependency (scripts/install-deps.sh installs python3-yt): missing is a failure.
  if (!yt_available(dir)) FAIL() << kPython << " with yt not available (apt-get install python3-yt)";
  const Snapshot s = lattice_snapshot(32, 24, 2.5);
  const std::string path = dir.file("snapshot_000.hdf5");
  nlohmann::json params = {{"scene", "gresho"},
                           {"gamma", 1.4},
                           {"box", {{"lo", {0, 0}}, {"hi", {1, 1}}}},
                           {"description", "Gresho–Chan vortex, γ = 1.4"}};
  SnapshotBox box;
  box.length = {1, 1, 0};
  box.periodic = true;
  write_snapshot(path, s, box, params);
  const YtView v = load_with_yt(dir, path);
  const double mass = std::accumulate(s.mass.begin(), s.mass.end(), 0.0);
  EXPECT_EQ(v.frontend, "SwiftDataset");
  EXPECT_EQ(v.count, (long long)s.size());
  EXPECT_NEAR(v.mass, mass, 1e-12 * mass);
  EXPECT_EQ(v.mass_max, *std::max_element(s.mass.begin(), s.mass.end()));
  EXPECT_NEAR(v.time, 2.5, 1e-12);
  EXPECT_NEAR(v.hsml_sum, 1.5 / 32 * s.size(), 1e-9);
  EXPECT_EQ(v.id_max, (long long)s.size());
}

TEST(SnapshotYt, YtOpens1DBoxAwayFromOrigin) {
  // sod: x in [-10, 10], 320 particles, Coordinates N x 3 with y = z = 0.
  ScratchDir dir;
  // yt is a required dependency (scripts/install-deps.sh installs python3-yt): missing is a failure.
  if (!yt_available(dir)) FAIL() << kPython << " with yt not available (apt-get install python3-yt)";
  Snapshot s;
  s.dim = 1;
  s.resize(320);
  for (int i = 0; i < 320; ++i) {
    s.x[i] = {i < 256 ? -10 + (i + 0.5) * 10.0 / 256 : (i - 256 + 0.5) * 10.0 / 64, 0, 0};
    s.mass[i] = 12.5 / 320;
    s.rho[i] = i < 256 ? 1 : 0.25;
    s.P[i] = i < 256 ? 1 : 0.1795;
    s.u[i] = s.P[i] / (0.4 * s.rho[i]);
    s.h[i] = 2 * s.mass[i] / s.rho[i];
    s.volume[i] = s.mass[i] / s.rho[i];
    s.id[i] = i;
  }
  SnapshotBox box;
  box.lo = {-10, 0, 0};
  box.length = {20, 0, 0};
  write_snapshot(dir.file("sod.hdf5"), s, box, {{"scene", "sod"}});
  const YtView v = load_with_yt(dir, dir.file("sod.hdf5"));  // no bounding_box: the file's own domain
  EXPECT_EQ(v.frontend, "SwiftDataset");
  EXPECT_EQ(v.count, 320);
  EXPECT_NEAR(v.mass, 12.5, 1e-12);
  const json d = domain_with_yt(dir, dir.file("sod.hdf5"), false);
  EXPECT_EQ(d["left"], json({0.0, 0.0, 0.0}));
  EXPECT_EQ(d["width"], json({20.0, 20.0, 20.0}));
  EXPECT_TRUE(d["inside"].get<bool>());
  EXPECT_EQ(d["density_unit"], "g/cm**3");
  for (int i = 0; i < 320; i += 37) EXPECT_EQ(d["density"][i].get<double>(), s.rho[i]) << i;
}

// A real 2D run (gresho, mfm) and a 2D mesh (cartesian): bare yt.load, values, domain, a default
// slice with data everywhere.
TEST(SnapshotYt, YtSlicesA2DRunWithDataInEveryPixel) {
  ScratchDir dir;
  if (!yt_available(dir)) FAIL() << kPython << " with yt not available (apt-get install python3-yt)";
  for (const char* solver : {"mfm", "cartesian"}) {
    const std::string out = dir.file(std::string("run_") + solver);
    ASSERT_EQ(
        run(std::string(HB_BINARY_DIR) + "/hydrobench run blob_2d --solver " + solver +
            " --n 16 --set t_end=0.1 --set outputs=[0.1] --quiet --out " + out + " > " + dir.file("run.log") + " 2>&1"),
        0);
    const std::string snap = out + "/snapshot_000.h5";
    const Snapshot s = read_snapshot(snap);
    const json d = domain_with_yt(dir, snap, true);
    EXPECT_EQ(d["frontend"], "SwiftDataset") << solver;
    EXPECT_EQ(d["left"], json({0.0, 0.0, 0.0})) << solver;
    EXPECT_EQ(d["width"], json({10.0, 30.0, 30.0})) << solver;  // blob_2d: [0, 10] x [0, 30]
    EXPECT_TRUE(d["inside"].get<bool>()) << solver;
    EXPECT_EQ(d["density_unit"], "g/cm**3") << solver;
    ASSERT_EQ(d["density"].size(), s.size()) << solver;
    for (std::size_t i = 0; i < s.size(); i += 97) EXPECT_EQ(d["density"][i].get<double>(), s.rho[i]) << solver;
    EXPECT_EQ(d["slice_pixels"].get<long long>(), 800 * 800) << solver;
    EXPECT_EQ(d["slice_filled"].get<long long>(), d["slice_pixels"].get<long long>()) << solver;
  }
}

// The Cartesian mesh also as Athena++'s .athdf: yt's athena_pp frontend takes the true domain
// (sod's [-10, 10]) and the cells, which equal the snapshot's cell by cell, in 1D, 2D and 3D.
TEST(SnapshotYt, YtOpensTheMeshAsAthenaPlusPlusWritesIt) {
  ScratchDir dir;
  if (!yt_available(dir)) FAIL() << kPython << " with yt not available (apt-get install python3-yt)";
  struct Case {
    const char* scene;
    int n;
    std::vector<double> lo, hi;
    std::vector<int> dims;
  };
  for (const Case& c : {Case{"sod", 32, {-10}, {10}, {32, 1, 1}}, Case{"gresho", 16, {0, 0}, {1, 1}, {16, 16, 1}},
                        Case{"sedov", 8, {0, 0, 0}, {1, 1, 1}, {8, 8, 8}}}) {
    const std::string out = dir.file(std::string("mesh_") + c.scene);
    ASSERT_EQ(run(std::string(HB_BINARY_DIR) + "/hydrobench run " + c.scene + " --solver cartesian --n " +
                  std::to_string(c.n) + " --quiet --out " + out + " > " + dir.file("run.log") + " 2>&1"),
              0);
    const std::string script = dir.file("athdf.py"), res = dir.file("athdf.json"), log = dir.file("athdf.log");
    {
      std::ofstream py(script);
      py << "import json, sys\n"
            "import numpy as np\n"
            "import yt\n"
            "yt.set_log_level(40)\n"
            "ds = yt.load(sys.argv[1])\n"
            "cg = ds.covering_grid(0, ds.domain_left_edge, ds.domain_dimensions)\n"
            "rho = np.array(cg['athena_pp', 'rho']).transpose(2, 1, 0).ravel()\n"
            "json.dump({'frontend': type(ds).__name__, 'dimensionality': int(ds.dimensionality),\n"
            "           'left': [float(x) for x in ds.domain_left_edge.to_value('code_length')],\n"
            "           'right': [float(x) for x in ds.domain_right_edge.to_value('code_length')],\n"
            "           'dims': [int(x) for x in ds.domain_dimensions], 'rho': [float(x) for x in rho],\n"
            "           'time': float(ds.current_time.to_value('code_time'))}, open(sys.argv[2], 'w'))\n";
    }
    const json R = [&] {
      std::ifstream in(out + "/results.json");
      return json::parse(in);
    }();
    const json& last = R["outputs"].back();
    ASSERT_TRUE(last.contains("athdf")) << c.scene;
    ASSERT_EQ(run(std::string(kPython) + " " + script + " " + out + "/" + last["athdf"].get<std::string>() + " " + res +
                  " > " + log + " 2>&1"),
              0)
        << hb::testing::slurp(log);
    std::ifstream in(res);
    const json d = json::parse(in);
    const Snapshot s = read_snapshot(out + "/" + last["snapshot"].get<std::string>());
    EXPECT_EQ(d["frontend"], "AthenaPPDataset") << c.scene;
    EXPECT_EQ(d["dimensionality"].get<std::size_t>(), c.lo.size()) << c.scene;
    for (std::size_t a = 0; a < c.lo.size(); ++a) {
      EXPECT_DOUBLE_EQ(d["left"][a].get<double>(), c.lo[a]) << c.scene;
      EXPECT_DOUBLE_EQ(d["right"][a].get<double>(), c.hi[a]) << c.scene;
    }
    EXPECT_EQ(d["dims"], json(c.dims)) << c.scene;
    EXPECT_DOUBLE_EQ(d["time"].get<double>(), s.time) << c.scene;
    ASSERT_EQ(d["rho"].size(), s.size()) << c.scene;
    for (std::size_t i = 0; i < s.size(); ++i) ASSERT_EQ(d["rho"][i].get<double>(), s.rho[i]) << c.scene << " " << i;
  }
}

}  // namespace
}  // namespace hb
