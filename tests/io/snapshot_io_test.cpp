// HDF5 snapshots: bit-identical round trip of every field, the SWIFT layout yt needs, /Parameters
// flattening, atomic writes, and clear errors for bad files.
#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "harness/snapshot_io.hpp"
#include "io_test_util.hpp"
#include "problems/vocabulary/errors.hpp"
#include "tests/support/snapshot_checks.hpp"

namespace hb {
namespace {

using hb::testing::ScratchDir;

Snapshot random_snapshot(std::size_t n, int dim, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  Snapshot s;
  s.time = 0.1 + 1e-3 * U(rng);  // an "ugly" double
  s.dim = dim;
  s.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      s.x[i][a] = a < dim ? 10 * U(rng) : 0.0;
      s.v[i][a] = a < dim ? U(rng) / 3 : 0.0;
    }
    s.mass[i] = std::exp(U(rng));
    s.rho[i] = std::exp(3 * U(rng));
    s.P[i] = std::exp(5 * U(rng));
    s.u[i] = s.P[i] / (s.rho[i] * (5.0 / 3 - 1));
    s.h[i] = 0.01 * std::exp(U(rng));
    s.volume[i] = s.mass[i] / s.rho[i];
    s.id[i] = (std::uint64_t(1) << 40) + i * 7919;  // beyond 32 bits
  }
  if (n >= 4) {  // special values must survive bit for bit
    s.v[0][0] = -0.0;
    s.P[1] = std::numeric_limits<double>::denorm_min();
    s.u[2] = std::numeric_limits<double>::infinity();
    s.h[3] = std::numeric_limits<double>::quiet_NaN();
    s.id[3] = std::numeric_limits<std::uint64_t>::max();
  }
  return s;
}

using hb::testing_support::expect_identical;

// A cubic box of side L from the origin (SnapshotBox: Coordinates are stored relative to lo).
SnapshotBox cube(double L) {
  SnapshotBox b;
  b.length = {L, L, L};
  return b;
}

nlohmann::json sample_parameters() {
  return nlohmann::json::parse(R"({
    "scene": "gresho", "dimension": 2, "gamma": 1.4, "t_end": 3, "seed": 12345678901,
    "box": {"lo": [0, 0], "hi": [1, 1]}, "outputs": [1, 2.5, 3],
    "effects": ["hydro", "gravity.uniform"], "periodic": true, "parent": null, "empty": {}, "none": [],
    "tiers": {"quick": {"n": 32}}, "source": "Kimmig 2018 \u2014 thesis, \u03b3 = 1.4, path C:\\dir",
    "options": {"cfl": 0.3, "limiter": "van_leer"}
  })");
}

TEST(SnapshotIo, RoundTripEveryFieldBitIdentical) {
  ScratchDir dir;
  for (int dim = 1; dim <= 3; ++dim) {
    const Snapshot s = random_snapshot(257, dim, 42 + dim);
    const std::string path = dir.file("snap_" + std::to_string(dim) + ".hdf5");
    write_snapshot(path, s, cube(20.0), sample_parameters());
    const Snapshot r = read_snapshot(path);
    ASSERT_EQ(r.size(), s.size());
    expect_identical(s, r);
    const auto h = read_snapshot_header(path);
    EXPECT_EQ(h.box_size, 20.0);
    EXPECT_EQ(h.dim, dim);
    EXPECT_EQ(h.num_particles, 257u);
  }
}

TEST(SnapshotIo, EmptySnapshotRoundTrips) {
  ScratchDir dir;
  Snapshot s;
  s.dim = 2;
  s.time = 1.5;
  write_snapshot(dir.file("empty.hdf5"), s, cube(1.0), nlohmann::json::object());
  const Snapshot r = read_snapshot(dir.file("empty.hdf5"));
  EXPECT_EQ(r.size(), 0u);
  EXPECT_EQ(r.dim, 2);
  EXPECT_EQ(r.time, 1.5);
}

TEST(SnapshotIo, SwiftLayoutAsYtExpects) {
  ScratchDir dir;
  const Snapshot s = random_snapshot(100, 2, 7);
  const std::string path = dir.file("layout.hdf5");
  SnapshotBox box;
  box.lo = {-10, -20, 0};
  box.length = {20, 40, 0};
  box.periodic = true;
  write_snapshot(path, s, box, sample_parameters());
  H5::H5File f(path, H5F_ACC_RDONLY);
  for (const char* g : {"Header", "PartType0", "Parameters", "Units", "RuntimePars", "Policy", "Cosmology",
                        "HydroScheme", "SubgridScheme"})
    EXPECT_TRUE(f.nameExists(g)) << g << ": yt's SWIFT frontend opens it";
  H5::Group h = f.openGroup("Header");
  {
    auto a = h.openAttribute("Code");
    EXPECT_EQ(a.getTypeClass(), H5T_STRING);
    EXPECT_FALSE(a.getStrType().isVariableStr()) << "yt decodes Code as bytes";
    std::string v;
    a.read(a.getStrType(), v);
    EXPECT_EQ(std::string(v.c_str()), "SWIFT");
  }
  auto values = [&](H5::Group& g, const char* name, std::size_t n) {
    auto a = g.openAttribute(name);
    EXPECT_EQ((std::size_t)a.getSpace().getSimpleExtentNpoints(), n) << name;
    std::vector<double> v(n);
    a.read(H5::PredType::NATIVE_DOUBLE, v.data());
    return v;
  };
  EXPECT_EQ(values(h, "BoxSize", 3), (std::vector<double>{20, 40, 40}));  // the unused axis: the largest side
  EXPECT_EQ(values(h, "HydrobenchOrigin", 3), (std::vector<double>{-10, -20, 0}));
  EXPECT_EQ(values(h, "Time", 1)[0], s.time);
  EXPECT_EQ(values(h, "Redshift", 1)[0], 0.0);
  EXPECT_EQ(values(h, "Dimension", 1)[0], 3.0);
  EXPECT_EQ(values(h, "HydrobenchDimension", 1)[0], 2.0);
  EXPECT_EQ(values(h, "NumFilesPerSnapshot", 1)[0], 1.0);
  H5::Group u = f.openGroup("Units");
  for (const char* k : {"Unit length in cgs (U_L)", "Unit mass in cgs (U_M)", "Unit time in cgs (U_t)",
                        "Unit temperature in cgs (U_T)"})
    EXPECT_EQ(values(u, k, 1)[0], 1.0) << k;
  H5::Group rp = f.openGroup("RuntimePars");
  EXPECT_EQ(values(rp, "PeriodicBoundariesOn", 1)[0], 1.0);
  for (const char* name : {"NumPart_ThisFile", "NumPart_Total", "NumPart_Total_HighWord", "MassTable"}) {
    auto a = h.openAttribute(name);
    ASSERT_EQ(a.getSpace().getSimpleExtentNpoints(), 6) << name;
    double v[6];
    a.read(H5::PredType::NATIVE_DOUBLE, v);
    const bool count = std::strncmp(name, "NumPart_T", 9) == 0 && std::strcmp(name, "NumPart_Total_HighWord") != 0;
    EXPECT_EQ(v[0], count ? 100.0 : 0.0) << name;
    for (int k = 1; k < 6; ++k) EXPECT_EQ(v[k], 0.0) << name;
  }
  // Coordinates relative to the origin; the unused axis at its mid-plane.
  {
    std::vector<double> x(300);
    f.openGroup("PartType0").openDataSet("Coordinates").read(x.data(), H5::PredType::NATIVE_DOUBLE);
    for (std::size_t i = 0; i < 100; ++i) {
      EXPECT_EQ(x[3 * i], s.x[i][0] + 10) << i;
      EXPECT_EQ(x[3 * i + 1], s.x[i][1] + 20) << i;
      EXPECT_EQ(x[3 * i + 2], 20.0) << i;
    }
  }
  // read back in the scene's coordinates: within an ulp of the corner
  const Snapshot r = read_snapshot(path);
  EXPECT_EQ(r.dim, 2);
  for (std::size_t i = 0; i < 100; ++i) {
    EXPECT_NEAR(r.x[i][0], s.x[i][0], 4e-15) << i;
    EXPECT_NEAR(r.x[i][1], s.x[i][1], 8e-15) << i;
    EXPECT_EQ(r.x[i][2], 0.0) << i;
  }
  H5::Group p0 = f.openGroup("PartType0");
  for (const char* name : {"Coordinates", "Velocities"}) {
    hsize_t dims[2];
    auto sp = p0.openDataSet(name).getSpace();
    ASSERT_EQ(sp.getSimpleExtentNdims(), 2);
    sp.getSimpleExtentDims(dims);
    EXPECT_EQ(dims[0], 100u);
    EXPECT_EQ(dims[1], 3u) << name << " is N x 3 in every dimension";
  }
  for (const char* name : {"Masses", "Density", "InternalEnergy", "Pressure", "SmoothingLength", "Volume"}) {
    auto ds = p0.openDataSet(name);
    EXPECT_EQ(ds.getSpace().getSimpleExtentNpoints(), 100) << name;
    EXPECT_EQ(ds.getTypeClass(), H5T_FLOAT) << name;
  }
  auto ids = p0.openDataSet("ParticleIDs");
  EXPECT_EQ(ids.getTypeClass(), H5T_INTEGER);
  EXPECT_EQ(ids.getIntType().getSize(), 8u);
  EXPECT_EQ(ids.getIntType().getSign(), H5T_SGN_NONE);
  // Strings in /Parameters: fixed-length ASCII.
  H5::Group par = f.openGroup("Parameters");
  int strings = 0;
  for (int i = 0; i < par.getNumAttrs(); ++i) {
    auto a = par.openAttribute((unsigned)i);
    if (a.getTypeClass() != H5T_STRING) continue;
    ++strings;
    auto t = a.getStrType();
    EXPECT_FALSE(t.isVariableStr()) << a.getName();
    EXPECT_EQ(t.getCset(), H5T_CSET_ASCII) << a.getName();
    std::string v;
    a.read(t, v);
    for (unsigned char c : v) EXPECT_LT(c, 0x80) << a.getName();
  }
  EXPECT_GE(strings, 5);
}

TEST(SnapshotIo, ParametersFlattenedAndReadBack) {
  ScratchDir dir;
  const auto params = sample_parameters();
  write_snapshot(dir.file("p.hdf5"), random_snapshot(4, 2, 1), cube(1.0), params);
  const auto flat = read_snapshot_parameters(dir.file("p.hdf5"));
  EXPECT_EQ(flat.at("scene"), "gresho");
  EXPECT_EQ(flat.at("dimension"), 2);
  EXPECT_EQ(flat.at("gamma"), 1.4);
  EXPECT_EQ(flat.at("seed"), 12345678901LL);
  EXPECT_EQ(flat.at("box.lo"), nlohmann::json::array({0, 0}));
  EXPECT_EQ(flat.at("outputs"), nlohmann::json::array({1.0, 2.5, 3.0}));
  EXPECT_EQ(flat.at("effects.0"), "hydro");
  EXPECT_EQ(flat.at("effects.1"), "gravity.uniform");
  EXPECT_EQ(flat.at("periodic"), true);
  EXPECT_EQ(flat.at("parent"), "null");
  EXPECT_EQ(flat.at("empty"), "{}");
  EXPECT_EQ(flat.at("none"), "[]");
  EXPECT_EQ(flat.at("tiers.quick.n"), 32);
  EXPECT_EQ(flat.at("options.limiter"), "van_leer");
  EXPECT_EQ(flat.at("source"), params.at("source").get<std::string>()) << "non-ASCII and '\\' survive the escaping";
  EXPECT_EQ(flat, flatten_parameters(params));
}

TEST(SnapshotIo, WriteIsAtomicAndLeavesNoTemporary) {
  ScratchDir dir;
  const std::string path = dir.file("snap.hdf5");
  write_snapshot(path, random_snapshot(10, 3, 3), cube(1.0), {});
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"snap.hdf5"});
  // Overwriting replaces the file as a whole.
  write_snapshot(path, random_snapshot(20, 3, 4), cube(1.0), {});
  EXPECT_EQ(read_snapshot(path).size(), 20u);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"snap.hdf5"});
  // A rejected snapshot leaves nothing behind and does not touch the old file.
  Snapshot bad = random_snapshot(5, 3, 5);
  bad.rho.pop_back();
  EXPECT_THROW(write_snapshot(path, bad, cube(1.0), {}), std::invalid_argument);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"snap.hdf5"});
  EXPECT_EQ(read_snapshot(path).size(), 20u);
  // An unwritable directory: an error, no file.
  EXPECT_THROW(write_snapshot(dir.file("no/such/dir/snap.hdf5"), random_snapshot(3, 1, 1), cube(1.0), {}),
               std::runtime_error);
}

TEST(SnapshotIo, BadFilesGiveConfigError) {
  ScratchDir dir;
  EXPECT_THROW(read_snapshot(dir.file("missing.hdf5")), ConfigError);
  hb::testing::spit(dir.file("text.hdf5"), "this is not HDF5\n");
  EXPECT_THROW(read_snapshot(dir.file("text.hdf5")), ConfigError);
  {  // HDF5, but without /PartType0/Density
    const std::string path = dir.file("partial.hdf5");
    write_snapshot(path, random_snapshot(8, 1, 2), cube(1.0), {});
    H5::H5File f(path, H5F_ACC_RDWR);
    f.openGroup("PartType0").unlink("Density");
    f.close();
    try {
      read_snapshot(path);
      FAIL() << "expected ConfigError";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), "PartType0/Density");
      EXPECT_EQ(e.file(), path);
    }
  }
  {  // truncated
    const std::string path = dir.file("trunc.hdf5");
    write_snapshot(path, random_snapshot(1000, 3, 2), cube(1.0), {});
    const std::string bytes = hb::testing::slurp(path);
    hb::testing::spit(path, bytes.substr(0, bytes.size() / 2));
    EXPECT_THROW(read_snapshot(path), ConfigError);
  }
}

}  // namespace
}  // namespace hb
