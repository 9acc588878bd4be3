// `hydrobench report` on a tiny sweep: report.md and index.html with the machine / compiler /
// commit / tier lines first, the thesis table, accuracy against cost, the stability matrix and the
// figures (PNG + .dat + .gp) when gnuplot is there; and, with gnuplot made unavailable through
// HYDROBENCH_GNUPLOT=/nonexistent, the same tables with the missing figures listed and why.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "harness/plots.hpp"
#include "harness/report.hpp"
#include "harness/sweep.hpp"
#include "harness/sweep_results.hpp"
#include "test_util.hpp"

using namespace hb;
namespace fs = std::filesystem;

namespace {

// One tiny sweep (N = 16 / 24, a few seconds) shared by the tests of this file.
SweepSummary tiny_sweep(const fs::path& out) {
  SweepOptions o;
  o.tier = "quick";
  o.scenes = {"sod", "gresho", "sedov_2d", "noh_2d", "kelvin_helmholtz", "blob_2d"};
  o.solvers = {"exact", "voronoi"};  // voronoi: a "not available" column until it is built
  if (test::have_solver("cartesian")) o.solvers.insert(o.solvers.begin(), "cartesian");
  o.n = 16;
  o.ladder_override = true;
  o.ladder = {16, 24};
  o.out = out.string();
  o.exe = test::hydrobench();
  o.quiet = true;
  std::ostringstream log;
  return run_sweep(o, log);
}

std::string first_label() { return test::have_solver("cartesian") ? "cartesian" : "exact"; }

bool is_png(const fs::path& p) {
  const std::string s = test::slurp(p);
  return s.size() > 8 && s.compare(1, 3, "PNG") == 0;
}

}  // namespace

TEST(Report, TinySweepWritesReportWithFiguresAndWithoutGnuplot) {
  const fs::path dir = test::fresh_dir("tiny") / "sweep";
  const SweepSummary s = tiny_sweep(dir);
  ASSERT_GT(s.total, 10);
  EXPECT_EQ(s.completed + s.failed + s.interrupted, s.total);
  // Layout: DIR/<scene>/<label>/n<N>/results.json and the merged DIR/results.json.
  EXPECT_TRUE(fs::exists(dir / "sod" / first_label() / "n16" / "results.json"));
  EXPECT_TRUE(fs::exists(dir / "sod" / first_label() / "n24" / "results.json"));
  EXPECT_TRUE(fs::exists(dir / "sod" / first_label() / "n16" / "snapshot_000.h5"));   // the tier run keeps snapshots
  EXPECT_FALSE(fs::exists(dir / "sod" / first_label() / "n24" / "snapshot_000.h5"));  // ladder runs do not
  const SweepData d = load_sweep_data(dir.string());
  EXPECT_EQ((int)d.runs.size(), s.total);

  // ---- with gnuplot (when this machine has it) ----
  const ReportOutcome r = write_report(dir.string());
  const std::string md = test::slurp(r.markdown), html = test::slurp(r.html);
  ASSERT_FALSE(md.empty());
  ASSERT_FALSE(html.empty());
  // Machine, compiler, commit and tier on the first lines.
  std::istringstream lines(md);
  std::string l1, l2, l3, l4, l5;
  std::getline(lines, l1);
  std::getline(lines, l2);
  std::getline(lines, l3);
  std::getline(lines, l4);
  std::getline(lines, l5);
  EXPECT_NE(l3.find("machine:"), std::string::npos) << l3;
  EXPECT_NE(l4.find("compiler:"), std::string::npos) << l4;
  EXPECT_NE(l5.find("commit:"), std::string::npos) << l5;
  EXPECT_NE(md.find("tier: quick"), std::string::npos);
  for (const char* sec :
       {"## Thesis comparison", "## What accuracy costs", "## Stability matrix", "## Thesis figures", "## Every run"})
    EXPECT_NE(md.find(sec), std::string::npos) << sec;
  EXPECT_NE(md.find("| voronoi |"), std::string::npos);  // a visible column, available or not
  EXPECT_NE(md.find("thesis MFM"), std::string::npos);   // the published values beside ours
  EXPECT_TRUE(fs::exists(dir / "report.json"));
  const std::string sod_fig = "sod_" + file_safe(first_label());
  EXPECT_TRUE(fs::exists(dir / "figures" / (sod_fig + ".dat")));
  EXPECT_TRUE(fs::exists(dir / "figures" / (sod_fig + ".gp")));
  EXPECT_TRUE(fs::exists(dir / "figures" / (sod_fig + "_exact.dat")));
  if (find_gnuplot().available) {
    EXPECT_TRUE(is_png(dir / "figures" / (sod_fig + ".png")));
    EXPECT_TRUE(is_png(dir / "figures" / ("gresho_" + file_safe(first_label()) + ".png")));
    EXPECT_TRUE(is_png(dir / "figures" / ("sedov_2d_rho_" + file_safe(first_label()) + ".png")));
    EXPECT_TRUE(is_png(dir / "figures" / "cost_sod.png"));
    if (test::have_solver("cartesian")) {
      EXPECT_TRUE(is_png(dir / "figures" / "khi_rho_cartesian.png"));
      EXPECT_TRUE(is_png(dir / "figures" / "blob_2d_surviving_fraction.png"));
    }
    EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);  // self-contained
    EXPECT_NE(md.find("](figures/" + sod_fig + ".png)"), std::string::npos);
    EXPECT_GT(r.figures_drawn, 5);
  } else {
    GTEST_LOG_(INFO) << "gnuplot not installed: PNG checks skipped";
  }

  // ---- without gnuplot ----
  const fs::path dir2 = dir.parent_path() / "sweep_nognuplot";
  fs::copy(dir, dir2, fs::copy_options::recursive);
  fs::remove_all(dir2 / "figures");
  ::setenv("HYDROBENCH_GNUPLOT", "/nonexistent", 1);
  const ReportOutcome r2 = write_report(dir2.string());
  ::unsetenv("HYDROBENCH_GNUPLOT");
  const std::string md2 = test::slurp(r2.markdown);
  EXPECT_EQ(r2.figures_drawn, 0);
  EXPECT_FALSE(r2.missing.empty());
  EXPECT_NE(md2.find("## Figures not drawn"), std::string::npos);
  EXPECT_NE(md2.find("gnuplot not found (HYDROBENCH_GNUPLOT=/nonexistent)"), std::string::npos);
  EXPECT_NE(md2.find("figures/" + sod_fig + ".png"), std::string::npos);  // named in the missing list
  EXPECT_NE(md2.find("## Thesis comparison"), std::string::npos);
  EXPECT_NE(md2.find("| scene | metric |"), std::string::npos);
  EXPECT_NE(md2.find("## Stability matrix"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir2 / "index.html"));
  EXPECT_TRUE(fs::exists(dir2 / "report.json"));
  EXPECT_EQ(test::slurp(dir2 / "index.html").find("data:image/png"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir2 / "figures" / (sod_fig + ".dat")));  // data and scripts regardless
  EXPECT_TRUE(fs::exists(dir2 / "figures" / (sod_fig + ".gp")));
  for (auto& e : fs::directory_iterator(dir2 / "figures")) EXPECT_NE(e.path().extension(), ".png") << e.path();

  fs::remove_all(dir.parent_path());
}

TEST(Report, CommandLineRejectsADirectoryWithoutASweep) {
  const fs::path dir = test::fresh_dir("empty");
  std::string out;
  EXPECT_EQ(test::run_hydrobench({"report", dir.string()}, &out), 2) << out;
  EXPECT_NE(out.find("not a sweep directory"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(ReportDoc, Base64AndEscaping) {
  EXPECT_EQ(base64_encode("Man"), "TWFu");
  EXPECT_EQ(base64_encode("Ma"), "TWE=");
  EXPECT_EQ(base64_encode("M"), "TQ==");
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(html_escape("a<b>&\"c\""), "a&lt;b&gt;&amp;&quot;c&quot;");
  Doc doc;
  doc.title = "t";
  DocSection s;
  s.title = "S";
  s.table({{"a", "b"}, {{"x|y", "2"}}, ""});
  doc.sections.push_back(s);
  const std::string md = render_markdown(doc);
  EXPECT_NE(md.find("| x\\|y | 2 |"), std::string::npos) << md;  // a '|' in a cell does not split it
}
