// Score your own code (harness/export_ics.hpp, harness/external_read.hpp, harness/score.hpp):
//  - round trip: `export` then `score` of the exported ICs at t = 0 gives the harness's own t = 0
//    metrics, for SWIFT, GIZMO and Athena++, on a box at 0 (gresho) and a shifted one (noh_2d);
//  - the `exact` solver's outputs rewritten in each format (SWIFT's plural names and h, GADGET's
//    singular names and support radius, Athena++ prim / cons, 1, 4 or 16 meshblocks in gid order,
//    float32, ghost zones) score as the exact run itself did, and the split .athdf files score
//    bit-identically to one block;
//  - bad files end in exit 2 naming the file and the field: wrong box, wrong dimension, a missing
//    field, a time that is not an output, a truncated file; refused boundaries name code and side.
#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "harness/athdf_blocks.hpp"
#include "harness/export_ics.hpp"
#include "harness/metrics.hpp"
#include "harness/runner.hpp"
#include "harness/score.hpp"
#include "harness/swift_kernels.hpp"
#include "io_test_util.hpp"
#include "problems/vocabulary/errors.hpp"
#include "tests/support/command.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

using hb::Snapshot;

// Every number of `a` equals `b`'s to `rel` (0: bit for bit); the same keys.
void expect_metrics_equal(const json& a, const json& b, double rel, const std::string& what) {
  ASSERT_TRUE(a.is_object() && b.is_object()) << what;
  for (auto& [k, v] : b.items()) {
    ASSERT_TRUE(a.contains(k)) << what << ": " << k << " missing";
    if (!v.is_number()) continue;
    ASSERT_TRUE(a[k].is_number()) << what << ": " << k << " = " << a[k].dump();
    const double x = a[k].get<double>(), y = v.get<double>();
    if (std::isnan(x) && std::isnan(y)) continue;
    if (rel == 0)
      EXPECT_EQ(x, y) << what << ": " << k;
    else
      EXPECT_LE(std::abs(x - y), std::max(rel * std::max(std::abs(x), std::abs(y)), 1e-15))
          << what << ": " << k << " " << x << " vs " << y;
  }
}

json harness_t0_metrics(const std::string& scene, int n, const std::string& solver) {
  const hb::HarnessStart st = hb::harness_start(scene, "quick", n, {}, solver, {});
  const auto exact = st.scene.initial->exact(st.scene);
  return hb::evaluate_metrics({st.scene, st.snap, st.snap, exact.get(), 0.0});
}

json score(const std::vector<std::string>& files, const std::string& scene, int n, const fs::path& out,
           const std::string& label) {
  hb::ScoreRequest r;
  r.snapshots = files;
  r.scene = scene;
  r.n = n;
  r.label = label;
  r.out = out.string();
  return hb::score_snapshots(r);
}

// A snapshot in SWIFT's output layout (plural names, SWIFT's h, coordinates from the box corner) or
// GADGET's (singular names, support radius, scalar BoxSize, no Dimension), in float or double.
// Particles [begin, end) of s (all by default), as one of `nfiles` parts of the snapshot.
void write_particles(const std::string& path, const Snapshot& s, const hb::Scene& sc, bool swift, bool single,
                     std::size_t begin = 0, std::size_t end = std::size_t(-1), int nfiles = 1) {
  end = std::min(end, s.size());
  H5::H5File f(path, H5F_ACC_TRUNC);
  H5::Group h = f.createGroup("Header");
  auto attr = [](H5::Group& g, const char* name, std::vector<double> v) {
    const hsize_t n = v.size();
    g.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n))
        .write(H5::PredType::NATIVE_DOUBLE, v.data());
  };
  double largest = 0;
  for (int a = 0; a < sc.dim; ++a) largest = std::max(largest, sc.box.length(a));
  const double n = double(end - begin), total = double(s.size());
  if (swift) {
    attr(h, "BoxSize",
         {sc.box.length(0), sc.dim > 1 ? sc.box.length(1) : largest, sc.dim > 2 ? sc.box.length(2) : largest});
    attr(h, "Dimension", {double(sc.dim)});
    H5::StrType t(H5::PredType::C_S1, 5);
    h.createAttribute("Code", t, H5::DataSpace(H5S_SCALAR)).write(t, std::string("SWIFT"));
    H5::Group hs = f.createGroup("HydroScheme");
    attr(hs, "Kernel gamma", {hb::swift_kernel_gamma("cubic", sc.dim)});
  } else {
    attr(h, "BoxSize", {largest});
  }
  attr(h, "Time", {s.time});
  attr(h, "NumPart_ThisFile", {n, 0, 0, 0, 0, 0});
  attr(h, "NumPart_Total", {total, 0, 0, 0, 0, 0});
  attr(h, "NumFilesPerSnapshot", {double(nfiles)});
  H5::Group p = f.createGroup("PartType0");
  const auto type = single ? H5::PredType::IEEE_F32LE : H5::PredType::IEEE_F64LE;
  auto col = [&](const char* name, std::vector<double> v, hsize_t cols) {
    const hsize_t d[2] = {v.size() / cols, cols};
    p.createDataSet(name, type, H5::DataSpace(cols > 1 ? 2 : 1, d)).write(v.data(), H5::PredType::NATIVE_DOUBLE);
  };
  std::vector<double> x, v, m, rho, u, hh, P;
  const double kg = swift ? hb::swift_kernel_gamma("cubic", sc.dim) : 1.0;
  // Reverse order: SWIFT writes particles in no particular order; the reader sorts by ID.
  for (std::size_t k = end; k-- > begin;) {
    for (int a = 0; a < 3; ++a) {
      x.push_back(a < sc.dim ? s.x[k][a] - sc.box.lo[a] : 0.0);
      v.push_back(s.v[k][a]);
    }
    m.push_back(s.mass[k]);
    rho.push_back(s.rho[k]);
    u.push_back(s.u[k]);
    hh.push_back(s.h[k] / kg);
    P.push_back(s.P[k]);
  }
  col("Coordinates", x, 3);
  col("Velocities", v, 3);
  col("Masses", m, 1);
  col(swift ? "Densities" : "Density", rho, 1);
  col(swift ? "InternalEnergies" : "InternalEnergy", u, 1);
  col(swift ? "SmoothingLengths" : "SmoothingLength", hh, 1);
  if (swift) col("Pressures", P, 1);
  std::vector<std::uint64_t> ids;
  for (std::size_t k = end; k-- > begin;) ids.push_back(s.id[k]);
  const hsize_t dn = ids.size();
  p.createDataSet("ParticleIDs", H5::PredType::STD_U64LE, H5::DataSpace(1, &dn))
      .write(ids.data(), H5::PredType::NATIVE_UINT64);
}

hb::XdmfMesh mesh_of(const hb::Scene& sc) {
  hb::XdmfMesh m;
  const auto shape = sc.grid_shape();
  for (int a = 0; a < 3; ++a) {
    m.n[a] = a < sc.dim ? shape[a] : 1;
    m.lo[a] = a < sc.dim ? sc.box.lo[a] : 0.0;
    m.dx[a] = a < sc.dim ? sc.box.length(a) / shape[a] : 1.0;
  }
  return m;
}

struct ExactRun {
  hb::Scene scene;
  Snapshot initial;
  std::vector<Snapshot> outputs;
  json results;
};

ExactRun exact_run(const std::string& scene, int n, const std::string& layout) {
  hb::RunRequest rq;
  rq.scene = scene;
  rq.solver = "exact";
  rq.n = n;
  rq.opts = {"layout=" + layout};
  rq.keep_snapshots_in_memory = true;
  hb::RunResult r = hb::run(rq);
  ExactRun e;
  const hb::HarnessStart st = hb::harness_start(scene, "quick", n, {}, "exact", {"layout=" + layout});
  e.scene = st.scene;
  e.initial = st.snap;
  e.outputs = std::move(r.snapshots);
  e.results = r.results;
  return e;
}

}  // namespace

TEST(ExportScore, ExportedInitialConditionsScoreAsTheHarnessStarts) {
  hb::testing::ScratchDir d;
  for (const std::string scene : {"gresho_g53", "noh_2d"}) {
    for (const std::string code : {"swift", "gizmo"}) {
      const fs::path out = d.path() / (scene + "_" + code);
      hb::ExportRequest rq;
      rq.scene = scene;
      rq.code = code;
      rq.n = 16;
      rq.out = out.string();
      std::ostringstream log;
      hb::export_scene(rq, log);
      ASSERT_TRUE(fs::exists(out / "ics.hdf5")) << log.str();
      EXPECT_TRUE(fs::exists(out / (code == "swift" ? "params.yml" : "params.txt")));
      const json R = score({(out / "ics.hdf5").string()}, scene, 16, out / "score", code + "-ic");
      // Coordinates go through x - lo + lo: exact for gresho's box at 0, to round-off for noh_2d's.
      expect_metrics_equal(R["outputs"][0]["metrics"], harness_t0_metrics(scene, 16, "mfm"),
                           scene == "noh_2d" ? 1e-12 : 0.0, scene + " " + code);
      EXPECT_EQ(R["label"], "external[" + code + "-ic]");
    }
  }
  for (const std::string scene : {"sod", "gresho"}) {
    const int n = scene == "sod" ? 64 : 16;
    const fs::path out = d.path() / (scene + "_athena");
    hb::ExportRequest rq;
    rq.scene = scene;
    rq.code = "athena++";
    rq.n = n;
    rq.out = out.string();
    std::ostringstream log;
    hb::export_scene(rq, log);
    ASSERT_TRUE(fs::exists(out / ("athinput." + scene)));
    const json R = score({(out / "ics.athdf").string()}, scene, n, out / "score", "athena-ic");
    expect_metrics_equal(R["outputs"][0]["metrics"], harness_t0_metrics(scene, n, "cartesian"), 0.0, scene);
  }
}

// The exact solution in every format scores as the exact run: a perfect score survives each reader.
TEST(ExportScore, TheExactSolverRewrittenInEveryFormatScoresPerfectly) {
  hb::testing::ScratchDir d;
  {
    const ExactRun e = exact_run("noh_2d", 16, "particles");  // a box from -3: the shift quirk
    for (const bool swift : {true, false}) {
      std::vector<std::string> files;
      const std::string tag = swift ? "swift" : "gadget";
      write_particles((d.path() / (tag + "_0.hdf5")).string(), e.initial, e.scene, swift, false);
      files.push_back((d.path() / (tag + "_0.hdf5")).string());
      for (std::size_t k = 0; k < e.outputs.size(); ++k) {
        files.push_back((d.path() / (tag + "_" + std::to_string(k + 1) + ".hdf5")).string());
        write_particles(files.back(), e.outputs[k], e.scene, swift, false);
      }
      const json R = score(files, "noh_2d", 16, d.path() / ("score_" + tag), tag);
      ASSERT_EQ(R["outputs"].size(), e.outputs.size() + 1);
      for (std::size_t k = 0; k < e.outputs.size(); ++k)
        expect_metrics_equal(R["outputs"][k + 1]["metrics"], e.results["outputs"][k]["metrics"], 1e-12, tag);
      // Float fields (SWIFT's default output precision) read too, to float's precision.
      write_particles((d.path() / (tag + "_f.hdf5")).string(), e.outputs.back(), e.scene, swift, true);
      const json F =
          score({files[0], (d.path() / (tag + "_f.hdf5")).string()}, "noh_2d", 16, d.path() / ("f_" + tag), tag);
      EXPECT_EQ(F["external"][1]["precision"], "float");
      EXPECT_NEAR(F["summary"]["l1_rel_density"].get<double>(), e.results["summary"]["l1_rel_density"].get<double>(),
                  1e-5);
      if (!swift) {
        // GADGET / GIZMO with MPI: the last output split over 3 files scores as the whole one.
        const std::size_t N = e.outputs.back().size();
        for (int part = 0; part < 3; ++part)
          write_particles((d.path() / ("split." + std::to_string(part) + ".hdf5")).string(), e.outputs.back(), e.scene,
                          false, false, part * N / 3, (part + 1) * N / 3, 3);
        const json S = score({files[0], (d.path() / "split.0.hdf5").string()}, "noh_2d", 16, d.path() / "split", tag);
        EXPECT_EQ(S["external"][1]["files"], 3);
        expect_metrics_equal(S["outputs"][1]["metrics"], R["outputs"].back()["metrics"], 0.0, "split");
        // a part missing: exit 2 naming it
        fs::remove(d.path() / "split.2.hdf5");
        try {
          score({(d.path() / "split.0.hdf5").string()}, "noh_2d", 16, d.path() / "split2", tag);
          ADD_FAILURE() << "a snapshot with a part missing was scored";
        } catch (const hb::ConfigError& x) {
          EXPECT_NE(x.file().find("split.2.hdf5"), std::string::npos) << x.what();
        }
        // one file that says it is not the whole snapshot
        write_particles((d.path() / "partial.hdf5").string(), e.outputs.back(), e.scene, false, false, 0, N / 2, 1);
        try {
          score({(d.path() / "partial.hdf5").string()}, "noh_2d", 16, d.path() / "partial", tag);
          ADD_FAILURE() << "a partial snapshot was scored";
        } catch (const hb::ConfigError& x) {
          EXPECT_EQ(x.key(), "Header/NumPart_Total") << x.what();
        }
      }
    }
  }
  const ExactRun e = exact_run("gresho", 16, "cells");
  const hb::XdmfMesh m = mesh_of(e.scene);
  std::vector<json> by_layout;
  struct Case {
    std::string name;
    hb::AthdfLayout L;
  };
  std::vector<Case> cases(6);
  cases[0].name = "one block";
  cases[1].name = "4 blocks";
  cases[1].L.blocks = {2, 2, 1};
  cases[2].name = "16 blocks";
  cases[2].L.blocks = {4, 4, 1};
  cases[3].name = "16 blocks with ghost zones";
  cases[3].L.blocks = {4, 4, 1};
  cases[3].L.ghost_zones = 2;
  cases[4].name = "cons";
  cases[4].L.prim = false;
  cases[4].L.cons = true;
  cases[4].L.gamma = e.scene.gamma;
  cases[5].name = "float";
  cases[5].L.single = true;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    std::vector<std::string> files;
    for (std::size_t k = 0; k <= e.outputs.size(); ++k) {
      files.push_back((d.path() / ("ath" + std::to_string(c) + "_" + std::to_string(k) + ".athdf")).string());
      hb::write_athdf_blocks(files.back(), k == 0 ? e.initial : e.outputs[k - 1], m, long(k), cases[c].L);
    }
    const json R = score(files, "gresho", 16, d.path() / ("score_ath" + std::to_string(c)), "athena");
    by_layout.push_back(R);
    if (c < 4) {
      // The global array is assembled first: 4 or 16 blocks, with or without ghosts, as one block.
      if (c > 0)
        for (std::size_t k = 0; k < R["outputs"].size(); ++k)
          expect_metrics_equal(R["outputs"][k]["metrics"], by_layout[0]["outputs"][k]["metrics"], 0.0, cases[c].name);
      for (std::size_t k = 0; k < e.outputs.size(); ++k)
        expect_metrics_equal(R["outputs"][k + 1]["metrics"], e.results["outputs"][k]["metrics"], 1e-12, cases[c].name);
    }
  }
  EXPECT_EQ(by_layout[3]["external"][0]["ghost_zones"], 2);
  EXPECT_EQ(by_layout[2]["external"][0]["meshblocks"], 16);
  expect_metrics_equal(by_layout[4]["summary"], e.results["summary"], 1e-10, "cons");
  EXPECT_NEAR(by_layout[5]["summary"]["l1_vphi"].get<double>(), e.results["summary"]["l1_vphi"].get<double>(), 1e-6);
  // The sweep directory `score` made is one the report and the guard read.
  const json merged = json::parse(std::ifstream(d.path() / "score_ath0" / "results.json"));
  ASSERT_EQ(merged["runs"].size(), 1u);
  EXPECT_EQ(merged["runs"][0]["status"], "completed");
  EXPECT_EQ(merged["runs"][0]["label"], "external[athena]");
}

TEST(ExportScore, BadFilesAndRefusedBoundariesAreExit2NamingFileAndField) {
  using hydrobench_test::hydrobench_command;
  hb::testing::ScratchDir d;
  const std::string dir = d.path().string();
  auto r = hydrobench_command("export gresho --code swift --n 16 --out " + dir + "/g");
  ASSERT_EQ(r.code, 0) << r.text;
  const std::string ics = dir + "/g/ics.hdf5";
  // A box that is not the scene's: yee_vortex is 10 x 10.
  r = hydrobench_command("score " + ics + " --scene yee_vortex --n 16 --out " + dir + "/s1");
  EXPECT_EQ(r.code, 2) << r.text;
  EXPECT_NE(r.text.find("ics.hdf5: Header/BoxSize"), std::string::npos) << r.text;
  // A dimension that is not the scene's.
  r = hydrobench_command("score " + ics + " --scene sound_wave --n 16 --out " + dir + "/s2");
  EXPECT_EQ(r.code, 2) << r.text;
  EXPECT_NE(r.text.find("Header/Dimension"), std::string::npos) << r.text;
  // A time that is not one of the scene's outputs (gresho writes every 0.5).
  fs::copy_file(ics, dir + "/late.hdf5");
  {
    H5::H5File f(dir + "/late.hdf5", H5F_ACC_RDWR);
    const double t = 0.123;
    f.openGroup("Header").openAttribute("Time").write(H5::PredType::NATIVE_DOUBLE, &t);
  }
  r = hydrobench_command("score " + dir + "/late.hdf5 --scene gresho --n 16 --out " + dir + "/s3");
  EXPECT_EQ(r.code, 2) << r.text;
  EXPECT_NE(r.text.find("late.hdf5: Header/Time"), std::string::npos) << r.text;
  // A missing field.
  fs::copy_file(ics, dir + "/nofield.hdf5");
  {
    H5::H5File f(dir + "/nofield.hdf5", H5F_ACC_RDWR);
    f.unlink("PartType0/InternalEnergy");
  }
  r = hydrobench_command("score " + dir + "/nofield.hdf5 --scene gresho --n 16 --out " + dir + "/s4");
  EXPECT_EQ(r.code, 2) << r.text;
  EXPECT_NE(r.text.find("nofield.hdf5: PartType0/InternalEnergies"), std::string::npos) << r.text;
  // A truncated file.
  {
    std::ifstream in(ics, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir + "/cut.hdf5", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  r = hydrobench_command("score " + dir + "/cut.hdf5 --scene gresho --n 16 --out " + dir + "/s5");
  EXPECT_EQ(r.code, 2) << r.text;
  EXPECT_NE(r.text.find("cut.hdf5"), std::string::npos) << r.text;
  EXPECT_FALSE(fs::exists(dir + "/s5/results.json"));  // nothing half-written
  // An Athena++ file whose blocks overlap (a logical location twice): refused, not read out of place.
  r = hydrobench_command("export gresho --code athena++ --n 16 --meshblocks 2,2 --out " + dir + "/ab");
  ASSERT_EQ(r.code, 0) << r.text;
  {
    H5::H5File f(dir + "/ab/ics.athdf", H5F_ACC_RDWR);
    const std::int64_t twice[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0};
    f.openDataSet("LogicalLocations").write(twice, H5::PredType::NATIVE_INT64);
  }
  r = hydrobench_command("score " + dir + "/ab/ics.athdf --scene gresho --n 16 --out " + dir + "/s6");
  EXPECT_EQ(r.code, 2) << r.text;
  EXPECT_NE(r.text.find("ics.athdf: LogicalLocations"), std::string::npos) << r.text;
  // An Athena++ file with a block that does not tile the mesh.
  r = hydrobench_command("export sod --code athena++ --n 64 --meshblocks 3 --out " + dir + "/a");
  EXPECT_EQ(r.code, 2) << r.text;
  EXPECT_NE(r.text.find("meshblocks"), std::string::npos) << r.text;
  // Boundaries a code cannot express: SWIFT and GIZMO have no walls; Athena++'s inflow needs user code.
  for (const std::string code : {"swift", "gizmo"}) {
    r = hydrobench_command("export sod --code " + code + " --out " + dir + "/x" + code);
    EXPECT_EQ(r.code, 2) << r.text;
    EXPECT_NE(r.text.find("reflective boundary along x"), std::string::npos) << r.text;
    EXPECT_FALSE(fs::exists(dir + "/x" + code + "/ics.hdf5"));
  }
  r = hydrobench_command(
      "export sod_toro1 --code athena++ --set 'boundary=[{\"type\":\"inflow\",\"state\":{\"rho\":1,"
      "\"v\":[0],\"P\":1}}]' --out " +
      dir + "/xa");
  EXPECT_EQ(r.code, 2) << r.text;
  EXPECT_NE(r.text.find("inflow"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("Athena++"), std::string::npos) << r.text;
}
