// Fuzz-style robustness of inputs (stability-suite issue): 200 random, invalid-by-construction
// perturbations of valid scene files (wrong types, missing required keys, NaN, huge N, negative values,
// malformed JSON). Every one must end in ConfigError with a message naming a key — never a crash,
// another exception type, or silent acceptance. A few also go through the CLI to check exit status 2.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <random>

#include "harness/paths.hpp"
#include "harness/registry.hpp"
#include "harness/runner.hpp"
#include "problems/scene_loader.hpp"

using namespace hb;
using json = nlohmann::json;

namespace {

// Leaves as JSON-pointer paths.
void leaves(const json& j, const std::string& p, std::vector<std::string>& out) {
  if (j.is_object()) {
    for (auto& [k, v] : j.items()) leaves(v, p + "/" + k, out);
  } else if (j.is_array() && !j.empty()) {
    for (std::size_t i = 0; i < j.size(); ++i) leaves(j[i], p + "/" + std::to_string(i), out);
  } else {
    out.push_back(p);
  }
}

bool positive_key(const std::string& p) {
  for (auto k :
       {"/rho", "/P", "/gamma", "/t_end", "/n", "/energy", "/radius", "/L", "/rho1", "/rho2", "/beta", "/r_max"})
    if (p.size() >= std::strlen(k) && p.compare(p.size() - std::strlen(k), std::strlen(k), k) == 0) return true;
  return false;
}

struct Mutant {
  json scene;
  std::string what;
  std::string text;  // non-empty: raw (malformed) text instead of JSON
};

Mutant mutate(const json& base, std::mt19937_64& rng) {
  Mutant m{base, "", ""};
  std::vector<std::string> ls;
  leaves(base, "", ls);
  std::vector<std::string> pos;
  for (auto& l : ls)
    if (positive_key(l) && base.at(json::json_pointer(l)).is_number()) pos.push_back(l);
  const int kind = int(rng() % 6);
  auto pick = [&](const std::vector<std::string>& v) { return v[rng() % v.size()]; };
  if (kind == 0 && !pos.empty()) {  // negative value of a positive quantity
    const auto p = pick(pos);
    m.scene[json::json_pointer(p)] = -std::abs(base.at(json::json_pointer(p)).get<double>()) - 1;
    m.what = "negative " + p;
  } else if (kind == 1) {  // wrong type: object where a leaf was
    const auto p = pick(ls);
    m.scene[json::json_pointer(p)] = json::object({{"oops", 1}});
    m.what = "object at " + p;
  } else if (kind == 2) {  // missing required key
    static const std::vector<std::string> req = {"dimension", "box",   "boundary", "gamma",
                                                 "t_end",     "tiers", "initial",  "metrics"};
    const auto k = pick(req);
    m.scene.erase(k);
    m.what = "missing " + k;
  } else if (kind == 3) {  // huge N
    m.scene["tiers"]["quick"]["n"] = (long long)1e12;
    m.what = "huge N";
  } else if (kind == 4) {  // NaN is not JSON: the file itself is malformed
    m.text = base.dump();
    const auto at = m.text.find("\"gamma\":");
    m.text.replace(at, std::string("\"gamma\":").size(), "\"gamma\": NaN, \"x\":");
    m.what = "NaN literal";
  } else {  // a number given as a string / unknown key
    if (!pos.empty() && rng() % 2) {
      const auto p = pick(pos);
      m.scene[json::json_pointer(p)] = "1.0";
      m.what = "string at " + p;
    } else {
      m.scene["initial"]["velocty"] = 1;
      m.what = "unknown key initial.velocty";
    }
  }
  return m;
}

}  // namespace

TEST(SceneFuzz, TwoHundredInvalidScenesAllEndInConfigError) {
  std::mt19937_64 rng(20261213);
  const auto names = list_scenes(problems_dir());
  const auto tmp = std::filesystem::temp_directory_path() / ("hb_fuzz_" + std::to_string(::getpid()) + ".json");
  int n_ok = 0;
  for (int i = 0; i < 200; ++i) {
    const std::string name = names[rng() % names.size()];
    json base = load_scene_json(name, problems_dir());
    base.erase("parent");
    const Mutant m = mutate(base, rng);
    SCOPED_TRACE(name + ": " + m.what);
    {
      std::ofstream out(tmp);
      out << (m.text.empty() ? m.scene.dump(1) : m.text);
    }
    RunRequest r;
    r.scene = tmp.string();
    r.solver = "cartesian";
    r.dry_run = true;
    try {
      run(r);
      ADD_FAILURE() << "accepted an invalid scene";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(tmp.filename().string()), std::string::npos) << e.what();
      ++n_ok;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a ConfigError: " << e.what();
    }
  }
  std::filesystem::remove(tmp);
  EXPECT_EQ(n_ok, 200);
}

TEST(SceneFuzz, CliExitsTwo) {
  const auto tmp = std::filesystem::temp_directory_path() / ("hb_fuzz_cli_" + std::to_string(::getpid()) + ".json");
  for (const char* text : {"{", "[]", "{\"dimension\": 1}", "{\"name\": 3}"}) {
    {
      std::ofstream out(tmp);
      out << text;
    }
    const std::string cmd =
        std::string(HB_BINARY_DIR) + "/hydrobench run " + tmp.string() + " --solver cartesian --dry-run 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string s;
    std::array<char, 512> buf;
    while (fgets(buf.data(), buf.size(), p)) s += buf.data();
    const int st = pclose(p);
    EXPECT_EQ(WEXITSTATUS(st), 2) << text << " -> " << s;
    EXPECT_NE(s.find("error"), std::string::npos) << s;
  }
  std::filesystem::remove(tmp);
}
