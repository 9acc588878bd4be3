// `hydrobench score` reads files other programs wrote (harness/external_read.cpp): every field that
// sizes an array or indexes one is checked before it is used. Each case below is a valid HDF5 file
// with one hostile field (sizes that do not match, negative or out-of-range block locations, huge
// counts, non-finite values); each must end in exit 2 naming the file and the field, never in a
// crash, a hang or a silently wrong score. Under `make test-asan` (label robustness) AddressSanitizer
// and UBSan watch the same runs.
#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "tests/robustness/proc.hpp"

namespace fs = std::filesystem;
using namespace hb::test;

namespace {

void set_attr(H5::H5Object& o, const char* name, const std::vector<double>& v, const H5::PredType& t) {
  if (o.attrExists(name)) o.removeAttr(name);
  const hsize_t n = v.size();
  o.createAttribute(name, t, H5::DataSpace(1, &n)).write(H5::PredType::NATIVE_DOUBLE, v.data());
}

void replace_dataset(H5::H5File& f, const std::string& name, const std::vector<double>& v, std::vector<hsize_t> dims) {
  if (f.nameExists(name)) f.unlink(name);
  f.createDataSet(name, H5::PredType::IEEE_F64LE, H5::DataSpace(int(dims.size()), dims.data()))
      .write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

struct Case {
  std::string name, field;
  std::function<void(H5::H5File&)> spoil;
};

void expect_refused(const fs::path& good, const std::string& scene, const std::string& n, const Case& c,
                    const fs::path& dir) {
  const fs::path bad = dir / (c.name + good.extension().string());
  fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
  {
    H5::H5File f(bad.string(), H5F_ACC_RDWR);
    c.spoil(f);
  }
  const ProcResult r =
      hydrobench({"score", bad.string(), "--scene", scene, "--n", n, "--out", (dir / c.name).string()});
  ASSERT_FALSE(r.crashed()) << c.name << ": " << r.describe();
  EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
  EXPECT_NE(r.output.find(bad.filename().string() + ": " + c.field), std::string::npos) << c.name << ": " << r.output;
  EXPECT_FALSE(fs::exists(dir / c.name / "results.json")) << c.name;
}

}  // namespace

TEST(HostileSnapshots, AthdfFieldsAreCheckedBeforeUse) {
  const fs::path d = scratch("hostile_athdf");
  ASSERT_EQ(hydrobench({"export", "gresho", "--code", "athena++", "--n", "16", "--meshblocks", "2,2", "--out",
                        (d / "ex").string()})
                .exit_code,
            0);
  const fs::path good = d / "ex" / "ics.athdf";
  ASSERT_EQ(
      hydrobench({"score", good.string(), "--scene", "gresho", "--n", "16", "--out", (d / "ok").string()}).exit_code,
      0);
  const std::vector<Case> cases = {
      {"zero_root", "RootGridSize",
       [](H5::H5File& f) {
         set_attr(f, "RootGridSize", {0, 16, 1}, H5::PredType::NATIVE_INT32);
       }},
      {"huge_block", "MeshBlockSize",
       [](H5::H5File& f) {
         set_attr(f, "MeshBlockSize", {1e9, 8, 1}, H5::PredType::NATIVE_DOUBLE);
       }},
      {"negative_location", "LogicalLocations",
       [](H5::H5File& f) {
         replace_dataset(f, "LogicalLocations", {0, 0, 0, -1, 0, 0, 0, 1, 0, 1, 1, 0}, {4, 3});
       }},
      {"location_beyond", "LogicalLocations",
       [](H5::H5File& f) {
         replace_dataset(f, "LogicalLocations", {0, 0, 0, 9, 0, 0, 0, 1, 0, 1, 1, 0}, {4, 3});
       }},
      {"block_count", "LogicalLocations",
       [](H5::H5File& f) { set_attr(f, "NumMeshBlocks", {100}, H5::PredType::NATIVE_INT32); }},
      {"short_prim", "prim",
       [](H5::H5File& f) {
         replace_dataset(f, "prim", std::vector<double>(5 * 4 * 8 * 7, 1.0), {5, 4, 1, 8, 7});
       }},
      {"nan_time", "Time",
       [](H5::H5File& f) {
         f.removeAttr("Time");
         const double t = std::nan("");
         f.createAttribute("Time", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
             .write(H5::PredType::NATIVE_DOUBLE, &t);
       }},
      {"nan_density", "prim",
       [](H5::H5File& f) {
         std::vector<double> v(5 * 4 * 8 * 8, 1.0);
         v[3] = std::nan("");
         replace_dataset(f, "prim", v, {5, 4, 1, 8, 8});
       }},
  };
  for (auto& c : cases) expect_refused(good, "gresho", "16", c, d);
  fs::remove_all(d);
}

TEST(HostileSnapshots, ParticleFieldsAreCheckedBeforeUse) {
  const fs::path d = scratch("hostile_particles");
  ASSERT_EQ(hydrobench({"export", "gresho", "--code", "swift", "--n", "16", "--out", (d / "ex").string()}).exit_code,
            0);
  const fs::path good = d / "ex" / "ics.hdf5";
  const std::vector<Case> cases = {
      {"huge_count", "PartType0/Coordinates",
       [](H5::H5File& f) {
         H5::Group h = f.openGroup("Header");
         set_attr(h, "NumPart_ThisFile", {4e9, 0, 0, 0, 0, 0}, H5::PredType::NATIVE_DOUBLE);
       }},
      {"two_columns", "PartType0/Coordinates",
       [](H5::H5File& f) {
         replace_dataset(f, "PartType0/Coordinates", std::vector<double>(2 * 256, 0.5), {256, 2});
       }},
      {"short_ids", "PartType0/ParticleIDs",
       [](H5::H5File& f) { replace_dataset(f, "PartType0/ParticleIDs", std::vector<double>(10, 1.0), {10}); }},
      {"negative_density", "PartType0/Density",
       [](H5::H5File& f) { replace_dataset(f, "PartType0/Density", std::vector<double>(256, -1.0), {256}); }},
      {"nan_position", "PartType0",
       [](H5::H5File& f) {
         std::vector<double> x(3 * 256, 0.5);
         x[7] = std::nan("");
         replace_dataset(f, "PartType0/Coordinates", x, {256, 3});
       }},
      {"two_box_sides", "Header/BoxSize",
       [](H5::H5File& f) {
         H5::Group h = f.openGroup("Header");
         set_attr(h, "BoxSize", {1, 1}, H5::PredType::NATIVE_DOUBLE);
       }},
      {"many_files", "Header/NumFilesPerSnapshot",
       [](H5::H5File& f) {
         H5::Group h = f.openGroup("Header");
         set_attr(h, "NumFilesPerSnapshot", {1e6}, H5::PredType::NATIVE_INT32);
       }},
      {"short_total", "Header/NumPart_Total",
       [](H5::H5File& f) {
         H5::Group h = f.openGroup("Header");
         set_attr(h, "NumPart_Total", {1000, 0, 0, 0, 0, 0}, H5::PredType::NATIVE_UINT32);
       }},
  };
  for (auto& c : cases) expect_refused(good, "gresho", "16", c, d);
  fs::remove_all(d);
}
