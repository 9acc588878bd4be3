// yt (Debian's python3-yt, run by /usr/bin/python3, not whatever python3 is first on PATH) opens our
// snapshots with its gadget_hdf5 frontend and sees the particle count and total mass we wrote.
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

#include "harness/snapshot_io.hpp"
#include "io_test_util.hpp"

namespace hb {
namespace {

using hb::testing::ScratchDir;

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
          "m = ad['PartType0', 'Masses'].to_value('code_mass')\n"
          "h = ad['PartType0', 'SmoothingLength'].to_value('code_length')\n"
          "ids = ad['PartType0', 'ParticleIDs']\n"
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

TEST(SnapshotYt, YtOpensSnapshotWithGadgetFrontend) {
  ScratchDir dir;
  // yt is a required dependency (scripts/install-deps.sh installs python3-yt): missing is a failure.
  if (!yt_available(dir)) FAIL() << kPython << " with yt not available (apt-get install python3-yt)";
  const Snapshot s = lattice_snapshot(32, 24, 2.5);
  const std::string path = dir.file("snapshot_000.hdf5");
  nlohmann::json params = {{"scene", "gresho"},
                           {"gamma", 1.4},
                           {"box", {{"lo", {0, 0}}, {"hi", {1, 1}}}},
                           {"description", "Gresho–Chan vortex, γ = 1.4"}};
  write_snapshot(path, s, 1.0, params);
  const YtView v = load_with_yt(dir, path);
  const double mass = std::accumulate(s.mass.begin(), s.mass.end(), 0.0);
  EXPECT_EQ(v.frontend, "GadgetHDF5Dataset");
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
  write_snapshot(dir.file("sod.hdf5"), s, 20.0, {{"scene", "sod"}});
  const YtView v = load_with_yt(dir, dir.file("sod.hdf5"), ", bounding_box=[[-10, 10], [-10, 10], [-10, 10]]");
  EXPECT_EQ(v.frontend, "GadgetHDF5Dataset");
  EXPECT_EQ(v.count, 320);
  EXPECT_NEAR(v.mass, 12.5, 1e-12);
}

}  // namespace
}  // namespace hb
