// Real outputs of SWIFT and Athena++ (tests/fixtures/external/, each with its PROVENANCE.md: the
// code's commit, configure line and commands), run here from `hydrobench export`ed ICs, scored by
// `hydrobench score`:
//  - Athena++ (VL2, PLM, HLLC) on sod (one and two meshblocks... 1D, 2 blocks) and gresho (2x2 blocks
//    in Z-order): its metrics agree with the harness's cartesian solver on the same scene and N to
//    1e-4 — the cartesian family follows Athena++'s method, and a reader that put a block in the
//    wrong place, dropped ghosts wrongly or misread a variable would not agree;
//  - the same Athena++ run's float32 output with ghost zones scores as its double output, to float;
//  - SWIFT GIZMO-MFM (float32 fields, SWIFT's h, particles out of order) on sound_wave 1D and
//    gresho_g53 2D: mass exactly conserved (MFM), energy to SWIFT's float precision, the times on
//    the scene's outputs, every particle read.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "harness/export_ics.hpp"
#include "harness/external_read.hpp"
#include "harness/paths.hpp"
#include "harness/runner.hpp"
#include "harness/score.hpp"
#include "io_test_util.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

fs::path fixtures() { return fs::path(hb::source_dir()) / "tests" / "fixtures" / "external"; }

// Scores the case's snapshots with the scene, N and --set its export.json records.
json score_case(const std::string& name, const std::vector<std::string>& files, const fs::path& out) {
  const json e = json::parse(std::ifstream(fixtures() / name / "export.json"));
  hb::ScoreRequest r;
  for (auto& f : files) r.snapshots.push_back((fixtures() / name / f).string());
  r.scene = e["scene"];
  r.n = e["n"];
  r.sets = e["sets"].get<std::vector<std::string>>();
  r.label = name;
  r.out = (out / name).string();
  return hb::score_snapshots(r);
}

json cartesian_summary(const std::string& name) {
  const json e = json::parse(std::ifstream(fixtures() / name / "export.json"));
  hb::RunRequest rq;
  rq.scene = e["scene"];
  rq.solver = "cartesian";
  rq.n = e["n"];
  rq.sets = e["sets"].get<std::vector<std::string>>();
  return hb::run(rq).results["summary"];
}

void expect_close(const json& a, const json& b, const std::vector<std::string>& keys, double rel,
                  const std::string& what) {
  for (auto& k : keys) {
    ASSERT_TRUE(a.contains(k) && b.contains(k)) << what << ": " << k;
    const double x = a[k].get<double>(), y = b[k].get<double>();
    EXPECT_LE(std::abs(x - y), rel * std::abs(y)) << what << ": " << k << " " << x << " (external) vs " << y;
  }
}

}  // namespace

TEST(ExternalFixtures, AthenaPlusPlusAgreesWithTheCartesianSolver) {
  hb::testing::ScratchDir d;
  const json sod = score_case("athena_sod_1d", {"sod.out1.00000.athdf", "sod.out1.00001.athdf"}, d.path());
  EXPECT_EQ(sod["external"][1]["meshblocks"], 2);
  expect_close(sod["summary"], cartesian_summary("athena_sod_1d"),
               {"l1_density", "l1_pressure", "l1_velocity", "shock_position_err", "contact_position_err"}, 1e-4, "sod");
  EXPECT_EQ(sod["summary"]["mass_rel_err"].get<double>(), 0.0);

  const json gresho = score_case("athena_gresho_2d", {"gresho.out1.00000.athdf", "gresho.out1.00001.athdf"}, d.path());
  EXPECT_EQ(gresho["external"][1]["meshblocks"], 4);
  expect_close(gresho["summary"], cartesian_summary("athena_gresho_2d"),
               {"l1_density", "l1_vphi", "l1_internal_energy", "vphi_peak_retention"}, 1e-4, "gresho");

  // The same run written as float32 with two ghost zones a side.
  const json fg = score_case("athena_sod_1d_float_ghosts", {"sod.out1.00001.athdf"}, d.path());
  EXPECT_EQ(fg["external"][0]["precision"], "float");
  EXPECT_EQ(fg["external"][0]["ghost_zones"], 2);
  EXPECT_EQ(fg["external"][0]["elements"], 64);
  expect_close(fg["summary"], sod["summary"], {"l1_density", "l1_pressure", "l1_velocity"}, 1e-5, "float + ghosts");
}

TEST(ExternalFixtures, SwiftSnapshotsReadWithTheirConventions) {
  hb::testing::ScratchDir d;
  for (const std::string name : {"swift_sound_wave_1d", "swift_gresho_g53_2d"}) {
    const json e = json::parse(std::ifstream(fixtures() / name / "export.json"));
    const json R = score_case(name, {"snapshot_0000.hdf5", "snapshot_0001.hdf5"}, d.path());
    ASSERT_EQ(R["outputs"].size(), 2u) << name;
    EXPECT_EQ(R["external"][1]["format"], "swift");
    EXPECT_EQ(R["external"][1]["precision"], "float");
    EXPECT_EQ(R["external"][1]["elements"], e["elements"]) << name;
    EXPECT_EQ(R["outputs"][0]["time"], 0.0);
    EXPECT_NEAR(R["outputs"][1]["time_offset"].get<double>(), 0.0, 1e-12) << name;
    EXPECT_EQ(R["summary"]["mass_rel_err"].get<double>(), 0.0) << name;  // MFM: fixed particle masses
    EXPECT_LT(std::abs(R["summary"]["energy_rel_err"].get<double>()), 1e-4) << name;
  }
  // SWIFT's smoothing lengths become support radii: at t = 0, after SWIFT's own density loop with
  // resolution_eta set to the harness's neighbour number, they are the harness's H (read as SWIFT's
  // h they would be 1/1.778 of it).
  for (const std::string name : {"swift_sound_wave_1d", "swift_gresho_g53_2d"}) {
    const json e = json::parse(std::ifstream(fixtures() / name / "export.json"));
    const hb::HarnessStart st = hb::harness_start(e["scene"], "quick", e["n"], e["sets"], "mfm", {});
    const hb::ExternalSnapshot x =
        hb::read_external_snapshot((fixtures() / name / "snapshot_0000.hdf5").string(), st.scene);
    ASSERT_EQ(x.snap.size(), st.snap.size());
    double ratio = 0;
    for (std::size_t i = 0; i < x.snap.size(); ++i) ratio += x.snap.h[i] / st.snap.h[i];  // both sorted by ID
    ratio /= double(x.snap.size());
    EXPECT_NEAR(ratio, 1.0, 0.05) << name;
  }
}
