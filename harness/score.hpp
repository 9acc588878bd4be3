// `hydrobench score SNAPSHOT... --scene SCENE [--n N] [--tier T] [--set ..]... [--label NAME] --out DIR`
// (harness/score.cpp, docs/external.md): SWIFT, GADGET/GIZMO or Athena++ snapshots
// (harness/external_read.hpp) checked against the scene (box, dimension, boundaries where the file
// states them; each snapshot's time within 1% of an output interval of a scene output, the offset
// recorded) and scored with the scene's metrics at their own times, as a run of the pseudo-solver
// `external` labelled external[NAME], in DIR (a sweep directory gains a column; a new DIR becomes a
// sweep directory of one run).
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hb {

struct ScoreRequest {
  std::vector<std::string> snapshots;
  std::string scene, tier = "quick", label, out;
  int n = 0;
  std::vector<std::string> sets;
};

// Returns the run's results.json (also written to DIR/<scene>/<label>/n<N>/results.json and merged
// into DIR/results.json). Throws ConfigError (exit 2) naming the file and field for a bad snapshot.
nlohmann::json score_snapshots(const ScoreRequest& req);

int score_cli(const std::vector<std::string>& args);

}  // namespace hb
