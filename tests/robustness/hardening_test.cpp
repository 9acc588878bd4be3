// Hardening (issue 20): hostile inputs and faults, tried as a user would, through the binary. Each
// test names the defect it guards; each failed on the build before the fix (shown by running this
// test with HYDROBENCH_EXE pointing at that build, see docs/hardening.md).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "harness/atomic_file.hpp"
#include "harness/checkpoint_io.hpp"
#include "harness/plots.hpp"
#include "harness/report_doc.hpp"
#include "tests/robustness/proc.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace hb::test;

namespace {

json read_json(const fs::path& p) { return json::parse(read_text(p)); }

// Every .gp script below `dir`: no backquote, no system(, no line that starts with '!'.
void expect_inert_scripts(const fs::path& dir, int* count = nullptr) {
  int n = 0;
  for (auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".gp") continue;
    ++n;
    const std::string s = read_text(e.path());
    EXPECT_EQ(s.find('`'), std::string::npos) << e.path();
    EXPECT_EQ(s.find("system("), std::string::npos) << e.path();
    std::istringstream in(s);
    std::string line;
    while (std::getline(in, line)) {
      const auto first = line.find_first_not_of(" \t");
      EXPECT_FALSE(first != std::string::npos && line[first] == '!') << e.path() << ": " << line;
    }
  }
  if (count) *count = n;
}

}  // namespace

// ---- 1. command execution through `hydrobench report` -------------------------------------------

TEST(Hardening, GnuplotStringsAreOneInertLine) {
  for (const std::string hostile : {"cartesian\n!touch pwned\n", "a'b", "x`touch y`", "\r!rm -rf /\r", "t\x1b[2J"}) {
    const std::string q = hb::gp_quote(hostile);
    EXPECT_EQ(q.front(), '\'');
    EXPECT_EQ(q.back(), '\'');
    EXPECT_EQ(q.find_first_of("\n\r`\x1b"), std::string::npos) << q;
    // inside, a quote only ever appears doubled
    const std::string inner = q.substr(1, q.size() - 2);
    EXPECT_EQ(std::regex_replace(inner, std::regex("''"), "").find('\''), std::string::npos) << q;
  }
}

TEST(Hardening, ReportRefusesALabelThatWouldRunACommand) {
  const fs::path d = scratch("inject");
  ASSERT_EQ(hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--out", (d / "run").string(), "--quiet"})
                .exit_code,
            0);
  const json good = read_json(d / "run/results.json");
  for (const std::string label : {"cartesian\n!touch pwned\n", "cartesian`touch pwned`",
                                  "cartesian' . system('touch pwned') . '", "<script>alert(1)</script>"}) {
    SCOPED_TRACE(label);
    json R = good;
    R["label"] = label;
    write_text(d / "run/results.json", R.dump());
    const ProcResult r = hydrobench({"report", (d / "run").string()}, in_dir(d.string()));
    EXPECT_FALSE(r.crashed()) << r.describe();
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.output.find("label"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "pwned"));
    EXPECT_FALSE(fs::exists(d / "run/pwned"));
    EXPECT_FALSE(fs::exists(d / "run/figures/pwned"));
    EXPECT_FALSE(fs::exists(d / "run/report.md")) << "nothing is written from a refused results file";
  }
  // The real label: the report is drawn and every script it wrote is inert.
  write_text(d / "run/results.json", good.dump());
  const ProcResult r = hydrobench({"report", (d / "run").string()}, in_dir(d.string()));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  int scripts = 0;
  expect_inert_scripts(d / "run", &scripts);
  EXPECT_GT(scripts, 0);
  fs::remove_all(d);
}

TEST(Hardening, MarkdownCarriesNoRawHtml) {
  hb::Doc doc;
  doc.title = "t <b>";
  hb::DocSection s;
  s.title = "<img src=x onerror=alert(1)>";
  s.paragraph("a run of `sod` · <script>alert(1)</script> & more\n# not a heading");
  s.table({{"label", "<i>x</i>"}, {{"<script>", "a|b"}}, "caption <iframe>"});
  s.figures({{"figures/x.png", "<svg onload=alert(1)>", false, ""}});
  doc.sections.push_back(s);
  const std::string md = hb::render_markdown(doc);
  for (const char* tag : {"<script", "<img", "<i>", "<iframe", "<svg", "<b>"})
    EXPECT_EQ(md.find(tag), std::string::npos) << tag << "\n" << md;
  EXPECT_EQ(md.find("\n# not a heading"), std::string::npos) << md;
  EXPECT_NE(md.find("&lt;script&gt;"), std::string::npos) << md;
}

// ---- 2. vacuum-forming Riemann problem in the particle solvers ----------------------------------

TEST(Hardening, VacuumRiemannProblemEndsWithItsMetricsRecordedAsUnavailable) {
  const fs::path d = scratch("vacuum");
  for (const std::string solver : {"mfm", "sph", "mfv"})
    for (const std::string v : {"5", "50"}) {
      SCOPED_TRACE(solver + " ±" + v);
      const fs::path out = d / (solver + v);
      const ProcResult r =
          hydrobench({"run", "sod_toro1", "--solver", solver, "--n", "64", "--set", "initial.left.v=[-" + v + "]",
                      "--set", "initial.right.v=[" + v + "]", "--set", "initial.left.P=1e-6", "--set",
                      "initial.right.P=1e-6", "--out", out.string(), "--quiet", "--no-snapshots"});
      ASSERT_FALSE(r.crashed()) << r.describe();
      EXPECT_EQ(r.exit_code, 0) << r.describe();
      const json R = read_json(out / "results.json");
      EXPECT_EQ(R["status"], "completed");
      // Every element has left the box: each metric is null, with the reason beside it.
      const json& o = R["outputs"].back();
      ASSERT_TRUE(o.contains("metric_errors")) << o.dump();
      EXPECT_TRUE(o["metrics"]["shock_position_err"].is_null()) << o.dump();
      EXPECT_NE(o["metric_errors"].dump().find("no elements"), std::string::npos) << o.dump();
    }
  fs::remove_all(d);
}

// ---- 3. disk full ------------------------------------------------------------------------------

TEST(Hardening, DiskFullIsAnIoErrorThatKeepsTheLastCheckpoint) {
  const fs::path d = scratch("full");
  const fs::path run = d / "run";
  ASSERT_EQ(hydrobench({"run", "sod", "--solver", "cartesian", "--n", "2000", "--max-steps", "5", "--out", run.string(),
                        "--quiet", "--no-snapshots"})
                .exit_code,
            0);
  ASSERT_TRUE(fs::exists(run / "checkpoint.h5"));
  const std::string before = read_text(run / "checkpoint.h5");
  ASSERT_GT(before.size(), 60000u);
  // Every file write past 50 KB fails with EFBIG (SIGXFSZ ignored), as on a full disk.
  const ProcResult r = hydrobench({"run", "--restart", (run / "checkpoint.h5").string(), "--out", run.string(),
                                   "--quiet", "--checkpoint-every", "0.001"},
                                  file_size_limit(50000));
  ASSERT_FALSE(r.crashed()) << r.describe();
  EXPECT_EQ(r.exit_code, 4) << r.describe();
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("HDF5"), std::string::npos) << "HDF5's own error stack is not printed:\n" << r.output;
  EXPECT_EQ(r.output.find("H5F"), std::string::npos) << r.output;
  EXPECT_EQ(read_text(run / "checkpoint.h5"), before) << "the last good checkpoint is intact";
  EXPECT_TRUE(leftover_temporaries(d).empty());
  EXPECT_FALSE(fs::exists(run / ".hydrobench.lock"));
  // A snapshot that does not fit either.
  const ProcResult s =
      hydrobench({"run", "sod", "--solver", "cartesian", "--n", "4000", "--out", (d / "snap").string(), "--quiet"},
                 file_size_limit(50000));
  ASSERT_FALSE(s.crashed()) << s.describe();
  EXPECT_EQ(s.exit_code, 4) << s.describe();
  EXPECT_TRUE(leftover_temporaries(d).empty());
  fs::remove_all(d);
}

TEST(Hardening, DiskFullOnARealSmallFileSystem) {
  const fs::path d = scratch("tmpfs");
  if (::geteuid() != 0 ||
      std::system(("mount -t tmpfs -o size=256k hbtest " + d.string() + " 2>/dev/null").c_str()) != 0) {
    fs::remove_all(d);
    GTEST_SKIP() << "no tmpfs can be mounted here (needs root and a mount namespace that allows it)";
  }
  const ProcResult r =
      hydrobench({"run", "sod", "--solver", "cartesian", "--n", "6000", "--out", (d / "run").string(), "--quiet"});
  std::printf("tmpfs of 256 KiB: %s\n", r.describe().substr(0, 200).c_str());
  EXPECT_FALSE(r.crashed()) << r.describe();
  EXPECT_EQ(r.exit_code, 4) << r.describe();
  EXPECT_NE(r.output.find("No space left"), std::string::npos) << r.output;
  EXPECT_TRUE(leftover_temporaries(d).empty());
  EXPECT_EQ(std::system(("umount " + d.string()).c_str()), 0);
  fs::remove_all(d);
}

// ---- 4. stack overflow -------------------------------------------------------------------------

TEST(Hardening, ParentCycleIsRefusedNamingTheCycle) {
  const fs::path home = scratch("cycle");
  fs::create_directories(home / "problems");
  write_text(home / "problems/a.json", R"({"parent": "b", "description": "a"})");
  write_text(home / "problems/b.json", R"({"parent": "a", "description": "b"})");
  const ProcOptions o = with_env({{"HYDROBENCH_HOME", home.string()}});
  for (const auto& args :
       std::vector<std::vector<std::string>>{{"run", "a", "--solver", "cartesian", "--dry-run"}, {"list", "scenes"}}) {
    const ProcResult r = hydrobench(args, o);
    ASSERT_FALSE(r.crashed()) << r.describe();
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.output.find("a -> b -> a"), std::string::npos) << r.output;
  }
  fs::remove_all(home);
}

TEST(Hardening, DeepJsonIsRefusedWhileParsing) {
  const fs::path d = scratch("deep");
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  json scene = json::parse(read_text(fs::path(HB_SOURCE_DIR) / "problems/sod.json"));
  std::string text = scene.dump();
  text.insert(text.size() - 1, ",\"notes\": " + deep);
  write_text(d / "deep.json", text);
  ProcResult r = hydrobench({"run", (d / "deep.json").string(), "--solver", "cartesian", "--dry-run"});
  ASSERT_FALSE(r.crashed()) << r.describe();
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.output.find("deep.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("256"), std::string::npos) << r.output;
  // (one argument holds at most 128 KiB: 60 000 levels)
  r = hydrobench({"run", "sod", "--solver", "cartesian", "--dry-run", "--set",
                  "notes=" + std::string(60000, '[') + std::string(60000, ']')});
  ASSERT_FALSE(r.crashed()) << r.describe();
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  // A results file handed to `report`.
  fs::create_directories(d / "res");
  write_text(d / "res/results.json", "{\"scene\": \"sod\", \"label\": \"cartesian\", \"x\": " + deep + "}");
  r = hydrobench({"report", (d / "res").string()});
  ASSERT_FALSE(r.crashed()) << r.describe();
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  fs::remove_all(d);
}

// ---- 5. symlink overwrite ----------------------------------------------------------------------

TEST(Hardening, AtomicWriterNeverWritesThroughAPlantedLink) {
  const fs::path d = scratch("link");
  write_text(d / "victim", "precious");
  // The temp names of the old writer were ".NAME.tmp.<pid>.<counter>": plant links under every
  // name this process could use for its next writes.
  for (int k = 0; k < 2000; ++k)
    fs::create_symlink(d / "victim", d / (".out.json.tmp." + std::to_string(::getpid()) + "." + std::to_string(k)));
  for (int k = 0; k < 5; ++k) hb::write_file_atomic((d / "out.json").string(), "{}\n");
  EXPECT_EQ(read_text(d / "victim"), "precious");
  EXPECT_EQ(read_text(d / "out.json"), "{}\n");
  // A link planted at the target's own name is replaced, not followed.
  fs::remove(d / "out.json");
  fs::create_symlink(d / "victim", d / "out.json");
  hb::write_file_atomic((d / "out.json").string(), "new\n");
  EXPECT_EQ(read_text(d / "victim"), "precious");
  EXPECT_FALSE(fs::is_symlink(d / "out.json"));
  fs::remove_all(d);
}

// ---- 6. --restart with a command line that disagrees with the checkpoint -------------------------

TEST(Hardening, RestartRefusesWhatWouldChangeThePhysics) {
  const fs::path d = scratch("restart");
  ASSERT_EQ(hydrobench({"run", "gresho", "--solver", "cartesian", "--n", "16", "--max-steps", "3", "--out", d.string(),
                        "--quiet", "--no-snapshots"})
                .exit_code,
            0);
  const std::string ck = (d / "checkpoint.h5").string();
  struct Case {
    std::vector<std::string> args;
    std::string names;
  };
  for (const Case& c : std::vector<Case>{{{"sod", "--solver", "mfm", "--n", "16"}, "gresho"},
                                         {{"--solver", "mfm"}, "cartesian"},
                                         {{"--n", "32"}, "16"},
                                         {{"--tier", "standard"}, "quick"},
                                         {{"--opt", "limiter=minmod"}, "limiter"},
                                         {{"--set", "gamma=1.3"}, "gamma"},
                                         {{"--set", "t_end=1e-9"}, "t_end"}}) {
    std::vector<std::string> args = {"run", "--restart", ck, "--out", d.string(), "--quiet"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const ProcResult r = hydrobench(args);
    SCOPED_TRACE(c.args[0] + " " + c.args[1]);
    ASSERT_FALSE(r.crashed()) << r.describe();
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.output.find(c.names), std::string::npos) << r.output;
  }
  // What a continuation needs stays allowed: the same values, a later end, more outputs after now.
  const ProcResult ok = hydrobench({"run",
                                    "gresho",
                                    "--solver",
                                    "cartesian",
                                    "--n",
                                    "16",
                                    "--restart",
                                    ck,
                                    "--out",
                                    d.string(),
                                    "--quiet",
                                    "--no-snapshots",
                                    "--set",
                                    "t_end=0.06",
                                    "--set",
                                    "outputs=[0.04]",
                                    "--walltime",
                                    "00:10:00",
                                    "--checkpoint-every",
                                    "0.01"});
  EXPECT_EQ(ok.exit_code, 0) << ok.describe();
  const json R = read_json(d / "results.json");
  EXPECT_EQ(R["status"], "completed");
  EXPECT_EQ(R["outputs"].size(), 2u);
  EXPECT_DOUBLE_EQ(R["outputs"].back()["time"].get<double>(), 0.06);
  fs::remove_all(d);
}

// ---- 7. output directories ---------------------------------------------------------------------

TEST(Hardening, ARunDirectoryBelongsToOneRun) {
  const fs::path d = scratch("outdir");
  const std::vector<std::string> first = {"run",   "sod",      "--solver", "cartesian", "--n",          "32",
                                          "--out", d.string(), "--quiet",  "--set",     "outputs=[1,2]"};
  ASSERT_EQ(hydrobench(first).exit_code, 0);
  ASSERT_TRUE(fs::exists(d / "snapshot_002.h5"));
  // A second run into it is refused, and the message says how to go on.
  ProcResult r = hydrobench(
      {"run", "sod", "--solver", "cartesian", "--n", "64", "--out", d.string(), "--quiet", "--no-snapshots"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.output.find("--replace"), std::string::npos) << r.output;
  EXPECT_EQ(read_json(d / "results.json")["n"], 32) << "the refused run wrote nothing";
  // --replace: nothing of the old run is left beside the new one's results.
  write_text(d / ".results.json.tmp.999999.0.deadbeef", "a dead writer's temporary");
  r = hydrobench({"run", "sod", "--solver", "cartesian", "--n", "64", "--out", d.string(), "--quiet", "--no-snapshots",
                  "--replace"});
  EXPECT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_EQ(read_json(d / "results.json")["n"], 64);
  EXPECT_FALSE(fs::exists(d / "snapshot_000.h5"));
  EXPECT_FALSE(fs::exists(d / "snapshot_002.h5"));
  EXPECT_TRUE(leftover_temporaries(d).empty());
  // A live lock (this test process's own) stops a run; a stale one (no such process) does not.
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  std::string stat = read_text("/proc/self/stat");
  std::istringstream f(stat.substr(stat.rfind(')') + 2));
  std::string field, start;
  for (int k = 3; k <= 22 && (f >> field); ++k)
    if (k == 22) start = field;
  write_text(d / ".hydrobench.lock", std::string(host) + " " + std::to_string(::getpid()) + " " + start + "\n");
  r = hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--out", d.string(), "--quiet", "--replace"});
  EXPECT_EQ(r.exit_code, 4) << r.describe();
  EXPECT_NE(r.output.find("in use by process " + std::to_string(::getpid())), std::string::npos) << r.output;
  write_text(d / ".hydrobench.lock", std::string(host) + " 999999999 1\n");
  r = hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--out", d.string(), "--quiet", "--replace"});
  EXPECT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_FALSE(fs::exists(d / ".hydrobench.lock"));
  fs::remove_all(d);
}

TEST(Hardening, TwoRunsAtOnceDoNotShareADirectory) {
  const fs::path d = scratch("twice");
  Child a({"run", "kelvin_helmholtz", "--solver", "cartesian", "--n", "128", "--out", d.string(), "--quiet"});
  for (int i = 0; i < 200 && !fs::exists(d / ".hydrobench.lock"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const ProcResult b =
      hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--out", d.string(), "--quiet", "--replace"});
  a.kill(SIGKILL);
  a.wait();
  EXPECT_EQ(b.exit_code, 4) << b.describe();
  EXPECT_NE(b.output.find("in use"), std::string::npos) << b.output;
  fs::remove_all(d);
}

// ---- 8. failures that used to come only after the compute was spent ------------------------------

TEST(Hardening, LongTextNonUtf8AndUnwritableOutFailBeforeStepOne) {
  const fs::path d = scratch("early");
  // A 100 000-character description: no HDF5 attribute limit at the first snapshot.
  const ProcResult r = hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--out", (d / "long").string(),
                                   "--quiet", "--set", "description=" + std::string(100000, 'x')});
  EXPECT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(fs::exists(d / "long/snapshot_000.h5"));
  // Not UTF-8: refused at once, nothing written.
  const ProcResult u = hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--out", (d / "utf").string(),
                                   "--quiet", "--set", "description=caf\xe9"});
  EXPECT_EQ(u.exit_code, 2) << u.describe();
  EXPECT_NE(u.output.find("UTF-8"), std::string::npos) << u.output;
  EXPECT_FALSE(fs::exists(d / "utf"));
  // An --out below a regular file cannot be made: exit 4 before any step (no results line).
  write_text(d / "file", "x");
  const ProcResult w = hydrobench(
      {"run", "kelvin_helmholtz", "--solver", "cartesian", "--n", "256", "--out", (d / "file/sub").string()});
  EXPECT_EQ(w.exit_code, 4) << w.describe();
  EXPECT_EQ(w.output.find("steps"), std::string::npos) << w.output;
  fs::remove_all(d);
}

// ---- 9. validation gaps ------------------------------------------------------------------------

TEST(Hardening, CommandLineValuesAreCheckedWhole) {
  const std::vector<std::vector<std::string>> bad = {
      {"run", "sod", "--solver", "cartesian", "--out=", "somewhere"},
      {"run", "sod", "--solver", "cartesian", "--max-steps", "-5"},
      {"run", "sod", "--solver", "cartesian", "--max-steps", "nan"},
      {"run", "sod", "--solver", "cartesian", "--max-steps", "1.5"},
      {"run", "sod", "--solver", "cartesian", "--walltime", "00:00:05junk"},
      {"run", "sod", "--solver", "cartesian", "--walltime", "00:00:00"},
      {"run", "sod"},  // no --solver: not silently cartesian
      {"run", "sod", "--solver", "cartesian", "--quiet=yes"},
  };
  const fs::path d = scratch("cli");
  for (auto& a : bad) {
    const ProcResult r = hydrobench(a, in_dir(d.string()));
    std::string line;
    for (auto& x : a) line += x + " ";
    SCOPED_TRACE(line);
    ASSERT_FALSE(r.crashed()) << r.describe();
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.output.find("command line"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(d / "somewhere"));
  fs::remove_all(d);
}

TEST(Hardening, SceneValuesNameTheirFile) {
  const fs::path d = scratch("scene");
  json sod = json::parse(read_text(fs::path(HB_SOURCE_DIR) / "problems/sod.json"));
  auto expect_refused = [&](const std::string& file, const std::string& text, const std::string& needle) {
    write_text(d / file, text);
    const ProcResult r = hydrobench({"run", (d / file).string(), "--solver", "cartesian", "--dry-run"});
    SCOPED_TRACE(file);
    ASSERT_FALSE(r.crashed()) << r.describe();
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
  };
  std::string t = sod.dump();
  const auto at = t.find("\"t_end\":5");
  ASSERT_NE(at, std::string::npos) << t;
  expect_refused("big.json", std::string(t).replace(at, 9, "\"t_end\":1e400"), "big.json");
  json named = sod;
  named["name"] = "../../etc/x";
  expect_refused("named.json", named.dump(), "name");
  fs::create_directories(d / "dir.json");
  const ProcResult r = hydrobench({"run", (d / "dir.json").string(), "--solver", "cartesian", "--dry-run"});
  EXPECT_EQ(r.exit_code, 2) << r.describe();
  EXPECT_NE(r.output.find("dir.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("directory"), std::string::npos) << r.output;
  // Outputs beyond t_end are recorded and reported, not dropped silently.
  const ProcResult o = hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--out", (d / "out").string(),
                                   "--quiet", "--no-snapshots", "--set", "t_end=1", "--set", "outputs=[0.5,3]"});
  EXPECT_EQ(o.exit_code, 0) << o.describe();
  EXPECT_NE(o.output.find("outputs after t_end"), std::string::npos) << o.output;
  EXPECT_EQ(read_json(d / "out/results.json")["outputs_beyond_t_end"], json::array({3}));
  fs::remove_all(d);
}

TEST(Hardening, AnInvalidSceneInsideACheckpointNamesTheCheckpoint) {
  const fs::path d = scratch("ckscene");
  ASSERT_EQ(hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--max-steps", "2", "--out", d.string(),
                        "--quiet", "--no-snapshots"})
                .exit_code,
            0);
  hb::Checkpoint cp = hb::read_checkpoint((d / "checkpoint.h5").string());
  json scene = json::parse(cp.string("harness/scene"));
  for (const std::string& bad : {std::string("{not json"), json({{"dimension", 7}}).dump(), [&] {
                                   json s = scene;
                                   s["gamma"] = -1;
                                   return s.dump();
                                 }()}) {
    cp.put_string("harness/scene", bad);  // a valid checksum: written by the library itself
    hb::write_checkpoint((d / "crafted.h5").string(), cp);
    const ProcResult r = hydrobench({"run", "--restart", (d / "crafted.h5").string(), "--quiet"});
    ASSERT_FALSE(r.crashed()) << r.describe();
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.output.find("crafted.h5"), std::string::npos) << r.output;
  }
  fs::remove_all(d);
}

TEST(Hardening, AResolutionTooLargeForTheMachineIsRefusedWithTheNumbers) {
  const ProcResult r = hydrobench({"run", "sedov", "--solver", "cartesian", "--n", "1200", "--quiet"});
  ASSERT_FALSE(r.crashed()) << r.describe();
  EXPECT_EQ(r.exit_code, 4) << r.describe();
  EXPECT_NE(r.output.find("GiB"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1200"), std::string::npos) << r.output;
}

// ---- 10. exit codes and signals ----------------------------------------------------------------

TEST(Hardening, SigtermAndSigusr1WriteACheckpointAndEndInterrupted) {
  for (int sig : {SIGTERM, SIGUSR1}) {
    SCOPED_TRACE(sig);
    const fs::path d = scratch("signal" + std::to_string(sig));
    Child c({"run", "kelvin_helmholtz", "--solver", "cartesian", "--n", "128", "--out", d.string(), "--quiet",
             "--no-snapshots"});
    // Wait until it is stepping (its lock exists, the set-up is done), then signal it.
    for (int i = 0; i < 200 && !fs::exists(d / ".hydrobench.lock"); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    c.kill(sig);
    const ProcResult r = c.wait();
    ASSERT_FALSE(r.crashed()) << r.describe();
    EXPECT_EQ(r.exit_code, 5) << r.describe();
    const json R = read_json(d / "results.json");
    EXPECT_EQ(R["status"], "interrupted");
    EXPECT_EQ(R["interrupted_by"], sig == SIGTERM ? "SIGTERM" : "SIGUSR1");
    ASSERT_TRUE(fs::exists(d / "checkpoint.h5"));
    EXPECT_FALSE(fs::exists(d / ".hydrobench.lock"));
    // It goes on from there.
    const ProcResult more = hydrobench({"run", "--restart", (d / "checkpoint.h5").string(), "--out", d.string(),
                                        "--quiet", "--max-steps", "2", "--no-snapshots"});
    EXPECT_EQ(more.exit_code, 0) << more.describe();
    EXPECT_GT(read_json(d / "results.json")["steps"].get<long>(), R["steps"].get<long>());
    fs::remove_all(d);
  }
}

TEST(Hardening, ASweepPassesTheSignalOnAndResumes) {
  const fs::path d = scratch("sweepsig");
  const std::vector<std::string> sweep = {"sweep",     "--tier",    "quick",    "--scenes", "kelvin_helmholtz",
                                          "--solvers", "cartesian", "--ladder", "128",      "--set",
                                          "t_end=0.6", "--jobs",    "1",        "--out",    (d / "s").string()};
  Child c(sweep);
  // Wait for the run to be stepping (its directory's lock), then signal the sweep alone.
  bool started = false;
  for (int i = 0; i < 500 && !started; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::error_code ec;
    for (auto& e : fs::recursive_directory_iterator(d / "s", ec))
      if (e.path().filename() == ".hydrobench.lock" && e.path().parent_path() != d / "s") started = true;
  }
  ASSERT_TRUE(started);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  c.kill(SIGTERM);
  const ProcResult r = c.wait();
  ASSERT_FALSE(r.crashed()) << r.describe();
  EXPECT_EQ(r.exit_code, 5) << r.describe();
  EXPECT_FALSE(fs::exists(d / "s/.hydrobench.lock"));
  int interrupted = 0;
  for (auto& e : fs::recursive_directory_iterator(d / "s"))
    if (e.path().filename() == "results.json" && e.path().parent_path() != d / "s")
      interrupted += read_json(e.path()).value("status", "") == "interrupted";
  EXPECT_EQ(interrupted, 1) << r.output;
  std::vector<std::string> resume = sweep;
  resume.push_back("--resume");
  const ProcResult again = hydrobench(resume);
  EXPECT_EQ(again.exit_code, 0) << again.describe();
  const json merged = read_json(d / "s/results.json");
  for (auto& run : merged["runs"]) EXPECT_EQ(run.value("status", ""), "completed") << run.dump().substr(0, 300);
  fs::remove_all(d);
}
