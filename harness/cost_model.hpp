// The cost model of issue 25: a run's CPU seconds and memory predicted from measured runs, not from
// the initial CFL limit (voronoi's Sedov takes 933 steps where mfm's takes 56).
//
// A calibration is the list of finished runs (scene, configuration, N, dimension, elements, steps,
// solver CPU s, peak RSS) of earlier sweeps (`hydrobench calibrate SWEEP... --out FILE`; the
// committed one is problems/suites/calibration.json). A run is predicted
//  1. from the runs of its own scene and configuration: CPU s interpolated in log N between the
//     two nearest N, extrapolated beyond them with their slope (kept within the dimension + [0, 2]:
//     elements ~ N^d times steps ~ N^(0..2)); one run alone scales as N^(d+1);
//  2. else from the same configuration's updates per CPU s in that dimension and the steps any
//     configuration took on the scene (scaled by N and by the configuration's steps relative to that
//     one's on the scenes both ran);
//  3. else not at all (NaN, "no calibration").
// Memory: the configuration's peak RSS per element in that dimension times the elements.
#pragma once
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace hb {

struct CostSample {
  std::string scene, label, solver;
  int n = 0, dim = 0;
  double elements = 0, steps = 0, cpu = 0, rss = 0;
};

struct CostPrediction {
  double cpu = std::numeric_limits<double>::quiet_NaN();
  double rss = std::numeric_limits<double>::quiet_NaN();
  std::string how;  // "scene", "rate", "none"
};

class CostModel {
 public:
  CostModel() = default;
  explicit CostModel(std::vector<CostSample> s) : samples_(std::move(s)) {}
  // Completed runs of a sweep's merged results.json (the runs' own results).
  static CostModel from_results(const nlohmann::json& merged);
  static CostModel from_json(const nlohmann::json& j, const std::string& origin);
  nlohmann::json to_json() const;
  void add(const CostModel& o);

  // exclude_n > 0: leave out the runs of this scene and configuration at that N (a held-out check of
  // a run against the others).
  CostPrediction predict(const std::string& scene, const std::string& label, int dim, int n, double elements,
                         int exclude_n = 0) const;
  const std::vector<CostSample>& samples() const { return samples_; }

 private:
  std::vector<CostSample> samples_;
};

// A finished run's record as a calibration sample (`R` its results.json); nullopt unless completed.
std::optional<CostSample> cost_sample(const std::string& scene, const std::string& label, int n,
                                      const nlohmann::json& R);

// How much slower (> 1) the machine a sweep runs on is than the calibration's: the median, over the
// sweep's finished runs of 2 CPU s or more, of measured over predicted CPU s; 1 with fewer than three
// such runs. A calibration made on one machine, or in one window of a shared VM, prices another only
// to within this factor: this VM ran the quick tier's unchanged runs at 1.38x the calibration's CPU s
// twelve hours after it (2026-12-24) and at 1.76x the next night. `held_out`: leave out the runs of
// its scene, configuration and N, so that a run's own prediction never uses its own time (nor its
// seeds').
double speed_factor(const CostModel& calibration, const std::vector<CostSample>& finished,
                    const CostSample* held_out = nullptr);

// Wall seconds of `cpu` (per run) on `ranks` workers of `threads` threads each, runs handed out
// largest first to the first free worker; a run on T threads takes cpu / (T * efficiency(T)).
double predicted_wall(std::vector<double> cpu, int ranks, int threads);

// The committed calibration (problems/suites/calibration.json), empty if absent.
CostModel load_calibration(const std::string& path);
std::string default_calibration_path();

// hydrobench calibrate SWEEP_DIR... --out FILE: the finished runs of the sweeps as a calibration.
int calibrate_cli(const std::vector<std::string>& args);

}  // namespace hb
