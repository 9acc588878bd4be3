// `hydrobench score SNAPSHOT... --scene SCENE`: another code's snapshots scored with the harness's
// metrics, as a run of the pseudo-solver `external` (docs/external.md). The run joins a sweep
// directory (--out DIR with a plan.json: one more column beside the four families) or makes a
// one-run sweep directory of its own; either way `hydrobench report DIR` shows it and `hydrobench
// check DIR/results.json` guards it like any run.
#include "harness/score.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "build_info.hpp"
#include "harness/args.hpp"
#include "harness/atomic_file.hpp"
#include "harness/export_ics.hpp"
#include "harness/external_read.hpp"
#include "harness/metrics.hpp"
#include "harness/output_files.hpp"
#include "harness/paths.hpp"
#include "harness/run_dir.hpp"
#include "harness/sweep.hpp"
#include "problems/json_text.hpp"
#include "problems/scene_loader.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// The scene output a snapshot belongs to: within 1% of the output interval, else ConfigError.
// t = 0 is the initial state, always allowed.
double scene_time_of(const ExternalSnapshot& e, const Scene& sc) {
  const double t = e.snap.time;
  if (!std::isfinite(t))
    throw ConfigError(e.path, e.format == "athena++" ? "Time" : "Header/Time",
                      "a finite time, found " + std::to_string(t));
  if (std::abs(t) <= 1e-12 * sc.t_end) return 0.0;
  std::size_t best = 0;
  for (std::size_t k = 1; k < sc.outputs.size(); ++k)
    if (std::abs(sc.outputs[k] - t) < std::abs(sc.outputs[best] - t)) best = k;
  const double dt = sc.outputs[best] - (best > 0 ? sc.outputs[best - 1] : 0.0);
  if (sc.outputs.empty() || std::abs(t - sc.outputs[best]) > 0.01 * dt) {
    std::string list;
    for (double x : sc.outputs) list += (list.empty() ? "" : ", ") + std::to_string(x);
    throw ConfigError(
        e.path, e.format == "athena++" ? "Time" : "Header/Time",
        "the time of one of the scene's outputs (" + list + ") to 1% of its interval, found " + std::to_string(t));
  }
  return sc.outputs[best];
}

json read_or_null(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return nullptr;
  return read_json_file(p.string());
}

// Adds the run to DIR's plan (or makes a plan of one run) and merges DIR/results.json.
void join_sweep(const fs::path& dir, const std::string& tier, const Scene& sc, const std::string& label,
                const std::string& run_dir, bool has_exact) {
  json plan = read_or_null(dir / "plan.json");
  if (plan.is_null())
    plan = {{"tier", tier},
            {"configs", json::array()},
            {"scenes", json::array()},
            {"runs", json::array()},
            {"skipped", json::array()}};
  auto add = [&](const char* list, const char* key, const std::string& value, const json& entry) {
    for (auto& x : plan[list])
      if (x.value(key, "") == value) return;
    plan[list].push_back(entry);
  };
  add("configs", "label", label,
      {{"label", label},
       {"solver", "external"},
       {"opts", json::array()},
       {"available", true},
       {"reason", ""},
       {"only_scenes", json::array()}});
  add("scenes", "name", sc.name,
      {{"name", sc.name},
       {"suite", "external"},
       {"available", true},
       {"reason", ""},
       {"dimension", sc.dim},
       {"n", sc.n},
       {"ladder", json::array()},
       {"has_exact", has_exact}});
  add("runs", "dir", run_dir,
      {{"scene", sc.name},
       {"suite", "external"},
       {"label", label},
       {"solver", "external"},
       {"n", sc.n},
       {"seed", -1},
       {"roles", {"tier"}},
       {"dir", run_dir},
       {"cost", 0.0},
       {"checkpoint_every", 0.0}});
  write_file_atomic((dir / "plan.json").string(), plan.dump(1) + "\n");
  merge_sweep(dir.string());
}

}  // namespace

json score_snapshots(const ScoreRequest& rq) {
  if (rq.snapshots.empty()) throw ConfigError("command line", "snapshot", "one or more snapshot files");
  if (rq.scene.empty()) throw ConfigError("command line", "scene", "--scene SCENE, the scene the snapshots are of");
  if (rq.out.empty()) throw ConfigError("command line", "out", "--out DIR (a sweep directory, or a new one)");
  const Scene sc = load_scene(SceneRequest{rq.scene, problems_dir(), rq.tier, rq.n, rq.sets});
  validate_metrics(sc);
  std::vector<ExternalSnapshot> snaps;
  for (auto& p : rq.snapshots) snaps.push_back(read_external_snapshot(p, sc));
  std::stable_sort(snaps.begin(), snaps.end(), [](auto& a, auto& b) { return a.snap.time < b.snap.time; });
  std::vector<double> scene_t;
  for (auto& e : snaps) scene_t.push_back(scene_time_of(e, sc));
  for (std::size_t k = 1; k < snaps.size(); ++k)
    if (scene_t[k] == scene_t[k - 1])
      throw ConfigError(snaps[k].path, "Header/Time",
                        "one snapshot per scene output (" + snaps[k - 1].path + " is of the same output)");
  const bool mesh = snaps[0].format == "athena++";
  for (auto& e : snaps)
    if ((e.format == "athena++") != mesh)
      throw ConfigError(e.path, "", "snapshots of one code (a mesh and particles mixed)");
  // The state the metrics' conservation and drift terms start from: the code's own t = 0 output if
  // given, else the harness's start (the state `hydrobench export` wrote for the code).
  Snapshot initial;
  if (scene_t[0] == 0.0 && snaps[0].snap.time == 0.0) {
    initial = snaps[0].snap;
  } else {
    initial = harness_start(rq.scene, rq.tier, rq.n, rq.sets, mesh ? "cartesian" : "mfm", {}).snap;
  }
  const auto exact = sc.initial->exact(sc);
  std::string label = rq.label.empty() ? snaps[0].format : rq.label;
  if (label.rfind("external[", 0) != 0) label = "external[" + label + "]";

  json R;
  R["schema"] = "hydrobench.results/1";
  R["scene"] = sc.name;
  R["parent"] = sc.parent;
  R["solver"] = "external";
  R["label"] = label;
  R["options"] = json::object();
  R["options_non_default"] = json::object();
  R["tier"] = rq.tier;
  R["n"] = sc.n;
  R["dimension"] = sc.dim;
  R["seed"] = -1;
  R["effects"] = json::array();
  R["scene_effective"] = sc.effective;
  R["started"] = utc_now();
  R["build"] = {{"version", build::version}, {"git_commit", build::git_commit}};
  R["outputs"] = json::array();
  const fs::path dir(rq.out);
  const RunDirLock lock(rq.out);  // the sweep directory's: no sweep or score writes its plan meanwhile
  std::string safe = label;
  for (auto& c : safe)
    if (c == '/') c = '_';
  const std::string run_dir = sc.name + "/" + safe + "/n" + std::to_string(sc.n);
  // Everything is read and checked: from here on the run's directory is written. Its snapshots are
  // rewritten in the harness's own format there, so the report draws them as any run's.
  const fs::path run_path = dir / run_dir;
  fs::remove_all(run_path);
  fs::create_directories(run_path);
  json ext = json::array();
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    const ExternalSnapshot& e = snaps[k];
    MetricContext ctx{sc, e.snap, initial, exact.get(), e.snap.time};
    json errors = json::object();
    json o = {{"time", e.snap.time},
              {"scene_time", scene_t[k]},
              {"time_offset", e.snap.time - scene_t[k]},
              {"file", fs::absolute(e.path).lexically_normal().string()}};
    o["metrics"] = evaluate_metrics(ctx, &errors);
    if (!errors.empty()) o["metric_errors"] = errors;
    const json params = {{"scene", sc.effective}, {"solver", "external"}, {"label", label}, {"file", o["file"]}};
    write_output_files(run_path.string(), k, e.snap, sc, mesh ? "cartesian" : "external", params, 0, R["outputs"], o);
    R["outputs"].push_back(o);
    ext.push_back({{"file", o["file"]},
                   {"format", e.format},
                   {"variables", e.variables},
                   {"precision", e.precision},
                   {"meshblocks", e.meshblocks},
                   {"ghost_zones", e.ghost_zones},
                   {"files", e.files},
                   {"elements", e.snap.size()}});
  }
  R["external"] = ext;
  R["status"] = "completed";
  R["error"] = "";
  R["failure"] = nullptr;
  R["steps"] = 0;  // not known from snapshots; the external code's own log has them
  R["element_updates"] = 0;
  R["elements"] = snaps.back().snap.size();
  R["cpu_seconds"] = 0.0;
  R["updates_per_cpu_second"] = 0.0;
  R["peak_rss_bytes"] = 0;
  R["time_stepping"] = "external";
  json summary = R["outputs"].back()["metrics"];
  evaluate_series_metrics(sc, R["outputs"], summary, reference_data_dir());
  R["summary"] = summary;

  write_file_atomic((run_path / "results.json").string(), R.dump(1) + "\n");
  join_sweep(dir, rq.tier, sc, label, run_dir, exact != nullptr);
  return R;
}

int score_cli(const std::vector<std::string>& a) {
  using K = FlagSpec::Kind;
  const Args args(a, {{"--scene"}, {"--n"}, {"--tier"}, {"--set", K::repeated}, {"--label"}, {"--out"}},
                  std::size_t(-1), "see hydrobench score --help");
  ScoreRequest r;
  r.snapshots = args.positionals();
  r.scene = args.get("--scene").value_or("");
  if (auto v = args.get("--n")) r.n = int(parse_count("n", *v, 1, 1 << 20));
  if (auto v = args.get("--tier")) r.tier = *v;
  r.sets = args.all("--set");
  r.label = args.get("--label").value_or("");
  r.out = args.get("--out").value_or("");
  const json R = score_snapshots(r);
  std::cout << "scored " << R["outputs"].size() << " snapshot(s) of " << R["scene"].get<std::string>() << " as "
            << R["label"].get<std::string>() << " into " << r.out << "/results.json\n";
  for (auto& [k, v] : R["summary"].items())
    if (v.is_number()) std::cout << "  " << k << " = " << v.get<double>() << "\n";
  return 0;
}

}  // namespace hb
