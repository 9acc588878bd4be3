// The bit-identity list (issue 21, "a safety net first"): a redesign changes no result. Every run of
// tests/regression/bit_identity.json (every solver family and configuration of the quick tier, 1D /
// 2D / 3D, walls, inflow and outflow, effects) is run here, and its results must equal what was
// recorded before the redesign bit for bit: every metric at every output, the step count, the
// element-updates and counters, and a digest (FNV-1a 64) of every array of every output's snapshot.
// A change that moves a result on purpose (another floating-point order) rewrites the list in its
// own commit, saying which metrics moved:
//   HB_RECORD_BIT_IDENTITY=1 build/test_regression --gtest_filter='BitIdentity.*'
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness/atomic_file.hpp"
#include "harness/paths.hpp"
#include "harness/runner.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const fs::path kList = fs::path(HB_SOURCE_DIR) / "tests/regression/bit_identity.json";

std::string hex64(std::uint64_t h) {
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", (unsigned long long)h);
  return b;
}

template <class T>
std::string digest(const std::vector<T>& v) {
  std::uint64_t h = 14695981039346656037ull;
  const auto* p = reinterpret_cast<const unsigned char*>(v.data());
  for (std::size_t i = 0; i < v.size() * sizeof(T); ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return hex64(h) + ":" + std::to_string(v.size());
}

json digests(const hb::Snapshot& s) {
  return {{"x", digest(s.x)},           {"v", digest(s.v)},     {"volume", digest(s.volume)},
          {"mass", digest(s.mass)},     {"rho", digest(s.rho)}, {"P", digest(s.P)},
          {"u", digest(s.u)},           {"h", digest(s.h)},     {"id", digest(s.id)},
          {"scalar", digest(s.scalar)}, {"time", s.time}};
}

// What a run must reproduce: no timings, no machine, no paths.
json fingerprint(const hb::RunResult& r) {
  const json& R = r.results;
  json f = {{"status", R["status"]},     {"steps", R["steps"]},       {"element_updates", R["element_updates"]},
            {"counters", R["counters"]}, {"summary", R["summary"]},   {"label", R["label"]},
            {"outputs", json::array()},  {"snapshots", json::array()}};
  for (auto& o : R["outputs"])
    f["outputs"].push_back({{"time", o["time"]}, {"step", o["step"]}, {"metrics", o["metrics"]}});
  for (auto& s : r.snapshots) f["snapshots"].push_back(digests(s));
  // Through text and back: what is compared is what the file holds (NaN as null, doubles round-trip).
  return json::parse(f.dump());
}

std::string key_of(const json& run) {
  std::string k = run["scene"].get<std::string>();
  k.append(" ").append(run["solver"].get<std::string>());
  for (auto& o : run.value("opts", json::array())) k.append(" ").append(o.get<std::string>());
  k.append(" N=").append(std::to_string(run["n"].get<int>()));
  for (auto& s : run.value("sets", json::array())) k.append(" ").append(s.get<std::string>());
  return k;
}

hb::RunResult run_entry(const json& e) {
  hb::RunRequest q;
  q.scene = e["scene"];
  q.solver = e["solver"];
  q.n = e["n"];
  q.opts = e.value("opts", std::vector<std::string>{});
  q.sets = e.value("sets", std::vector<std::string>{});
  q.keep_snapshots_in_memory = true;
  return hb::run(q);
}

// The first difference between two fingerprints, as a key path.
std::string first_difference(const json& want, const json& got, const std::string& path = "") {
  if (want.type() != got.type())
    return path + " (" + want.dump().substr(0, 80) + " vs " + got.dump().substr(0, 80) + ")";
  if (want.is_object()) {
    for (auto& [k, v] : want.items()) {
      if (!got.contains(k)) return path + "/" + k + " (missing)";
      const std::string d = first_difference(v, got[k], path + "/" + k);
      if (!d.empty()) return d;
    }
    for (auto& [k, v] : got.items())
      if (!want.contains(k)) return path + "/" + k + " (new)";
    return "";
  }
  if (want.is_array()) {
    if (want.size() != got.size())
      return path + " (size " + std::to_string(want.size()) + " vs " + std::to_string(got.size()) + ")";
    for (std::size_t i = 0; i < want.size(); ++i) {
      const std::string d = first_difference(want[i], got[i], path + "/" + std::to_string(i));
      if (!d.empty()) return d;
    }
    return "";
  }
  return want == got ? "" : path + " (" + want.dump() + " vs " + got.dump() + ")";
}

}  // namespace

TEST(BitIdentity, EveryListedRunReproducesItsRecordedResultsBitForBit) {
  std::ifstream in(kList);
  ASSERT_TRUE(in) << kList;
  json list = json::parse(in);
  const bool record = std::getenv("HB_RECORD_BIT_IDENTITY") != nullptr;
  int checked = 0;
  for (auto& e : list["runs"]) {
    const std::string key = key_of(e);
    SCOPED_TRACE(key);
    const hb::RunResult r = run_entry(e);
    ASSERT_EQ(r.status, "completed") << r.results["error"];
    const json got = fingerprint(r);
    if (record) {
      e["expected"] = got;
      continue;
    }
    ASSERT_TRUE(e.contains("expected")) << "not recorded yet: HB_RECORD_BIT_IDENTITY=1";
    EXPECT_EQ(first_difference(e["expected"], got), "") << "results moved";
    ++checked;
  }
  if (record) {
    list["recorded_at"] = std::string(std::getenv("HB_RECORD_BIT_IDENTITY"));
    hb::write_file_atomic(kList.string(), list.dump(1) + "\n");
    GTEST_SKIP() << "recorded " << list["runs"].size() << " runs into " << kList;
  }
  std::printf("bit-identity list: %d runs reproduced bit for bit\n", checked);
  EXPECT_GE(checked, 30);
}

// The digest can fail: one bit of one density moves it.
TEST(BitIdentity, ADigestSeesOneBit) {
  std::vector<double> a = {1.0, 2.0, 3.0}, b = a;
  b[1] = std::nextafter(b[1], 3.0);
  EXPECT_NE(digest(a), digest(b));
  EXPECT_EQ(digest(a), digest(std::vector<double>{1.0, 2.0, 3.0}));
}
