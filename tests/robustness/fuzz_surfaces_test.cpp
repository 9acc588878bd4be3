// The input fuzz test of issue 20: every surface a user (or anyone who hands them a file) can feed
// hydrobench, each with its own minimum number of cases, all from the committed seed corpus in
// tests/robustness/corpus/ (see its README) with fixed RNG seeds. Every case runs the binary in a
// child process and must end with a documented exit status (0, 1, 2, 3, 4; never a signal), a
// message for the errors, and nothing half-written. CI runs this once more under ASan/UBSan.
// Cases: command line 150, --set 120, scene-file bytes 100 (plus SceneFuzz's 200 JSON-level scene
// mutations), checkpoints 160, results files 90 + 30 + 30 = 880 in all.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "harness/checkpoint_io.hpp"
#include "tests/robustness/proc.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace hb::test;

namespace {

const fs::path kCorpus = fs::path(HB_SOURCE_DIR) / "tests/robustness/corpus";

std::vector<std::string> hostile_values() {
  std::vector<std::string> v = json::parse(read_text(kCorpus / "hostile_values.json")).get<std::vector<std::string>>();
  v.push_back("caf\xe9");        // not UTF-8
  v.push_back("\xff\xfe\x00x");  // not UTF-8, with a NUL cut short by C strings
  v.push_back(std::string(5000, '9'));
  v.push_back(std::string(3000, '['));
  return v;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::vector<std::string> v;
  std::istringstream in(read_text(p));
  std::string l;
  while (std::getline(in, l))
    if (!l.empty()) v.push_back(l);
  return v;
}

// Tallies per surface, printed at the end and checked against each surface's minimum.
struct Tally {
  std::map<std::string, int> cases, by_exit;
  void add(const std::string& surface, const ProcResult& r) {
    ++cases[surface];
    ++by_exit[surface + " exit " + std::to_string(r.exit_code)];
  }
};

Tally& tally() {
  static Tally t;
  return t;
}

// The common contract: no signal; a documented status; an error says so.
void expect_clean(const std::string& surface, const std::string& what, const ProcResult& r,
                  std::initializer_list<int> allowed) {
  tally().add(surface, r);
  SCOPED_TRACE(surface + ": " + what.substr(0, 300));
  ASSERT_FALSE(r.crashed()) << r.describe();
  EXPECT_TRUE(std::find(allowed.begin(), allowed.end(), r.exit_code) != allowed.end()) << r.describe();
  if (r.exit_code == 2 || r.exit_code == 4) {
    EXPECT_NE(r.output.find("error"), std::string::npos) << r.describe();
  }
}

// ctest runs every test in its own process: each test prints and checks its own surfaces.
void report_surface(const std::string& surface, int minimum) {
  const int n = tally().cases[surface];
  std::printf("fuzz surface %-24s %4d cases (minimum %d)", surface.c_str(), n, minimum);
  for (auto& [k, c] : tally().by_exit)
    if (k.rfind(surface + " exit", 0) == 0) std::printf(", %s: %d", k.substr(surface.size() + 1).c_str(), c);
  std::printf("\n");
  EXPECT_GE(n, minimum) << surface;
}

std::string join(const std::vector<std::string>& a) {
  std::string s;
  for (auto& x : a) s += x + " ";
  return s;
}

}  // namespace

TEST(FuzzSurfaces, CommandLine) {
  std::mt19937_64 rng(20261223);
  const auto hostile = hostile_values();
  std::vector<std::vector<std::string>> seeds;
  for (auto& l : lines_of(kCorpus / "command_lines.jsonl"))
    seeds.push_back(json::parse(l).get<std::vector<std::string>>());
  const fs::path d = scratch("fuzz_cli");
  const ProcOptions in_scratch = in_dir(d.string(), {{"HYDROBENCH_GNUPLOT", "/nonexistent"}});
  int k = 0;
  for (auto& s : seeds) expect_clean("command line", join(s), hydrobench(s, in_scratch), {0, 2}), ++k;
  for (; k < 150; ++k) {
    std::vector<std::string> a = seeds[rng() % seeds.size()];
    const int kind = int(rng() % 4);
    const std::size_t at = 1 + rng() % std::max<std::size_t>(1, a.size() - 1);
    if (kind == 0 && a.size() > 1)
      a.erase(a.begin() + std::min(at, a.size() - 1));
    else if (kind == 1 && at < a.size())
      a[at] = hostile[rng() % hostile.size()];
    else if (kind == 2 && at < a.size())
      a.insert(a.begin() + at, a[at]);
    else
      a.push_back(hostile[rng() % hostile.size()]);
    // Nothing may compute for long or write outside the scratch directory: runs and sweeps stay dry.
    if ((a[0] == "run" || a[0] == "sweep") && std::find(a.begin(), a.end(), "--dry-run") == a.end())
      a.push_back("--dry-run");
    expect_clean("command line", join(a), hydrobench(a, in_scratch), {0, 1, 2, 4});
  }
  EXPECT_FALSE(fs::exists(d / "pwned"));
  fs::remove_all(d);
  report_surface("command line", 150);
}

TEST(FuzzSurfaces, SetValues) {
  std::mt19937_64 rng(7001);
  const auto hostile = hostile_values();
  const auto seeds = lines_of(kCorpus / "set_assignments.txt");
  const std::vector<std::string> scenes = {"sod",    "gresho",  "sedov",          "kelvin_helmholtz",
                                           "noh_2d", "blob_2d", "rayleigh_taylor"};
  int k = 0;
  for (auto& s : seeds)
    expect_clean("--set", s, hydrobench({"run", "sod", "--solver", "cartesian", "--dry-run", "--set", s}), {0, 2}), ++k;
  for (; k < 120; ++k) {
    std::string s = seeds[rng() % seeds.size()];
    const auto eq = s.find('=');
    if (rng() % 4 == 0)
      s = hostile[rng() % hostile.size()] + s.substr(eq);  // a hostile key path
    else
      s = s.substr(0, eq + 1) + hostile[rng() % hostile.size()];  // a hostile value
    const std::string scene = scenes[rng() % scenes.size()];
    expect_clean("--set", scene + " " + s, hydrobench({"run", scene, "--solver", "cartesian", "--dry-run", "--set", s}),
                 {0, 2});
  }
  report_surface("--set", 120);
}

TEST(FuzzSurfaces, SceneFileBytes) {
  // Byte-level damage to the committed scenes (the JSON-level mutations are SceneFuzz's).
  std::mt19937_64 rng(4242);
  std::vector<fs::path> scenes;
  for (auto& e : fs::directory_iterator(fs::path(HB_SOURCE_DIR) / "problems"))
    if (e.path().extension() == ".json") scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  const fs::path d = scratch("fuzz_scene");
  for (int k = 0; k < 100; ++k) {
    std::string text = read_text(scenes[rng() % scenes.size()]);
    const int kind = int(rng() % 3);
    if (kind == 0)
      text.resize(rng() % text.size());  // truncated
    else if (kind == 1)
      text[rng() % text.size()] ^= char(1u << (rng() % 8));  // a bit flipped
    else
      text.insert(rng() % text.size(), hostile_values()[rng() % hostile_values().size()]);  // text spliced in
    const fs::path f = d / ("case" + std::to_string(k) + ".json");
    write_text(f, text);
    // A parent named in the damaged file is looked up beside it or in problems/: both are fine.
    expect_clean("scene file", f.string(), hydrobench({"run", f.string(), "--solver", "cartesian", "--dry-run"}),
                 {0, 2});
  }
  fs::remove_all(d);
  report_surface("scene file", 100);
}

TEST(FuzzSurfaces, CheckpointFiles) {
  const fs::path d = scratch("fuzz_ckpt");
  ASSERT_EQ(hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--max-steps", "3", "--out",
                        (d / "seed").string(), "--quiet", "--no-snapshots"})
                .exit_code,
            0);
  const fs::path seed = d / "seed/checkpoint.h5";
  const std::string bytes = read_text(seed);
  const hb::Checkpoint good = hb::read_checkpoint(seed.string());
  std::mt19937_64 rng(99);
  auto restart = [&](const fs::path& f, const std::string& what, int k) {
    const fs::path out = d / ("out" + std::to_string(k));
    const ProcResult r = hydrobench(
        {"run", "--restart", f.string(), "--out", out.string(), "--max-steps", "2", "--quiet", "--no-snapshots"});
    expect_clean("checkpoint", what, r, {0, 2, 3, 4});
    // Refused: nothing written for it.
    if (r.exit_code == 2) {
      EXPECT_FALSE(fs::exists(out / "results.json")) << what;
    }
    EXPECT_TRUE(leftover_temporaries(d).empty()) << what;
  };
  int k = 0;
  for (; k < 50; ++k) {  // truncated
    const fs::path f = d / "trunc.h5";
    write_text(f, bytes.substr(0, rng() % bytes.size()));
    restart(f, "truncated", k);
  }
  for (; k < 100; ++k) {  // bit-flipped
    std::string b = bytes;
    for (int j = 0; j < 1 + int(rng() % 3); ++j) b[rng() % b.size()] ^= char(1u << (rng() % 8));
    const fs::path f = d / "flip.h5";
    write_text(f, b);
    restart(f, "bit-flipped", k);
  }
  // Crafted: valid checksums (written by the library), wrong contents.
  const auto hostile = hostile_values();
  std::vector<std::string> reals, ints, strings;
  for (auto& [key, v] : good.all_reals()) reals.push_back(key);
  for (auto& [key, v] : good.all_ints()) ints.push_back(key);
  for (auto& [key, v] : good.all_strings()) strings.push_back(key);
  for (; k < 160; ++k) {
    hb::Checkpoint c = good;
    std::string what = "crafted: ";
    switch (rng() % 5) {
      case 0: {  // a string entry replaced
        const auto& key = strings[rng() % strings.size()];
        c.put_string(key, hostile[rng() % hostile.size()]);
        what += key;
        break;
      }
      case 1: {  // an integer out of range
        const auto& key = ints[rng() % ints.size()];
        const std::int64_t vals[] = {-1, 0, 1 << 30, INT64_MAX, INT64_MIN, 7};
        auto v = c.ints(key);
        if (v.empty()) v.push_back(0);
        v[rng() % v.size()] = vals[rng() % 6];
        c.put(key, v);
        what += key;
        break;
      }
      case 2: {  // an array of the wrong length
        const auto& key = reals[rng() % reals.size()];
        auto v = c.reals(key);
        v.resize(rng() % 2 ? v.size() / 2 : v.size() + 17, 1.0);
        c.put(key, v);
        what += key + " resized";
        break;
      }
      case 3: {  // non-finite state
        const auto& key = reals[rng() % reals.size()];
        auto v = c.reals(key);
        if (!v.empty()) v[rng() % v.size()] = rng() % 2 ? std::nan("") : -1e300;
        c.put(key, v);
        what += key + " NaN";
        break;
      }
      default: {  // the harness' own scene and options rewritten
        json s = json::parse(good.string("harness/scene"));
        const char* keys[] = {"gamma", "dimension", "t_end", "tiers", "initial", "box", "name"};
        s[keys[rng() % 7]] = json::parse("[1e300, \"x\", null]");
        c.put_string(rng() % 2 ? "harness/scene" : "harness/options", s.dump());
        what += "harness/scene";
      }
    }
    const fs::path f = d / "crafted.h5";
    hb::write_checkpoint(f.string(), c);
    restart(f, what, k);
  }
  fs::remove_all(d);
  report_surface("checkpoint", 160);
}

TEST(FuzzSurfaces, ResultsFilesForReportAndCheck) {
  const fs::path d = scratch("fuzz_results");
  ASSERT_EQ(hydrobench({"run", "sod", "--solver", "cartesian", "--n", "32", "--out", (d / "seed").string(), "--quiet"})
                .exit_code,
            0);
  const json good = json::parse(read_text(d / "seed/results.json"));
  std::vector<json::json_pointer> leaves;
  std::function<void(const json&, const std::string&)> walk = [&](const json& j, const std::string& p) {
    if (j.is_object())
      for (auto& [k, v] : j.items()) walk(v, p + "/" + k);
    else if (j.is_array() && !j.empty() && j.size() < 20)
      for (std::size_t i = 0; i < j.size(); ++i) walk(j[i], p + "/" + std::to_string(i));
    else
      leaves.emplace_back(p);
  };
  walk(good, "");
  const fs::path base = d / "base.json";
  ASSERT_EQ(hydrobench({"baseline", "update", (d / "seed/results.json").string(), "--out", base.string()}).exit_code,
            0);
  ASSERT_EQ(hydrobench({"check", (d / "seed/results.json").string(), "--baseline", base.string()}).exit_code, 0);
  const json good_base = json::parse(read_text(base));
  std::vector<json::json_pointer> base_leaves;
  {
    std::vector<json::json_pointer> keep;
    keep.swap(leaves);
    walk(good_base, "");
    base_leaves.swap(leaves);
    leaves.swap(keep);
  }
  const auto hostile = hostile_values();
  std::mt19937_64 rng(31337);
  const ProcOptions no_gnuplot = in_dir(d.string(), {{"HYDROBENCH_GNUPLOT", "/nonexistent"}});
  const json replacements[] = {json::object(), json::array(), json(nullptr), json(-1),
                               json(1e308),    json("x"),     json(true),    json::array({json::object()})};
  for (int k = 0; k < 90; ++k) {
    json R = good;
    const auto& p = leaves[rng() % leaves.size()];
    std::string what;
    switch (rng() % 4) {
      case 0:
        R[p] = replacements[rng() % 8], what = "type at " + p.to_string();
        break;
      case 1: {
        const std::string h = hostile[rng() % hostile.size()];
        try {
          R[p] = h;
        } catch (...) {
          R[p] = "?";
        }
        what = "hostile string at " + p.to_string();
        break;
      }
      case 2: {
        const char* keys[] = {"label", "scene", "solver", "tier", "status", "n"};
        const char* key = keys[rng() % 6];
        R.erase(key);
        what = std::string("no ") + key;
        break;
      }
      default: {
        const char* keys[] = {"label", "scene"};
        const char* key = keys[rng() % 2];
        const std::string h = hostile[rng() % hostile.size()];
        R[key] = std::string(key[0] == 'l' ? "cartesian" : "sod") + (json(h).dump().size() ? h : "");
        what = std::string("hostile ") + key;
      }
    }
    const fs::path run = d / "run";
    fs::remove_all(run);
    fs::create_directories(run);
    std::string text;
    try {
      text = R.dump();
    } catch (...) {
      text = R.dump(-1, ' ', false, json::error_handler_t::replace);
    }
    // Some cases as raw text: a file cut short.
    if (k % 9 == 8) text.resize(rng() % text.size());
    write_text(run / "results.json", text);
    const ProcResult r = hydrobench({"report", run.string()}, no_gnuplot);
    expect_clean("results file (report)", what, r, {0, 2});
    for (auto& e : fs::recursive_directory_iterator(d)) EXPECT_NE(e.path().filename(), "pwned") << what;
    if (r.exit_code == 0)
      for (auto& e : fs::recursive_directory_iterator(run))
        if (e.path().extension() == ".gp") {
          const std::string s = read_text(e.path());
          EXPECT_EQ(s.find('`'), std::string::npos) << what;
          EXPECT_EQ(s.find("\n!"), std::string::npos) << what;
        }
    // The same results file checked against the seed's baseline; and a damaged baseline.
    if (k % 3 == 0) {
      const ProcResult c =
          hydrobench({"check", (run / "results.json").string(), "--baseline", base.string()}, no_gnuplot);
      expect_clean("results file (check)", what, c, {0, 1, 2});
      json B = good_base;
      const auto& bp = base_leaves[rng() % base_leaves.size()];
      B[bp] = rng() % 2 ? replacements[rng() % 8]
                        : json(hostile[rng() % hostile.size()].substr(0, 3) == "caf" ? "x" : "\u0007");
      write_text(d / "bad_base.json", B.dump());
      const ProcResult b = hydrobench(
          {"check", (d / "seed/results.json").string(), "--baseline", (d / "bad_base.json").string()}, no_gnuplot);
      expect_clean("baseline file (check)", "baseline " + bp.to_string(), b, {0, 1, 2});
    }
  }
  fs::remove_all(d);
  report_surface("results file (report)", 90);
  report_surface("results file (check)", 30);
  report_surface("baseline file (check)", 30);
}
