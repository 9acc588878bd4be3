// The sweep's progress line: runs done / total, elapsed, and an ETA from the CPU seconds the
// finished runs took per unit of price (run_prices: the cost model's CPU s where the calibration
// has the run, elements x N on its scale where not), measured per solver because the machine's
// speed against the calibration differs between them (memory-bound mfm, compute-bound sph).
#pragma once
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>

namespace hb {

class SweepProgress {
 public:
  // remaining: solver -> summed price of its planned runs.
  SweepProgress(int total, std::map<std::string, double> remaining, int jobs)
      : total_(total), remaining_(std::move(remaining)), jobs_(jobs) {}

  // A run finished; calibrate = false for runs skipped by --resume (they took no CPU now).
  void finished(const std::string& solver, double cost, double cpu_seconds, bool calibrate) {
    ++done_;
    remaining_[solver] -= cost;
    if (calibrate && cost > 0) {
      auto& c = rate_[solver];
      c.first += cpu_seconds;
      c.second += cost;
      all_.first += cpu_seconds;
      all_.second += cost;
    }
  }

  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

  // Seconds left: each solver's remaining cost at its observed rate (the overall rate until it has
  // one), shared over the parallel jobs. Negative until any run has finished.
  double eta() const {
    if (all_.second <= 0) return -1;
    double s = 0;
    for (auto& [solver, cost] : remaining_) {
      auto it = rate_.find(solver);
      const double rate =
          it != rate_.end() && it->second.second > 0 ? it->second.first / it->second.second : all_.first / all_.second;
      s += rate * std::max(0.0, cost);
    }
    return s / std::max(1, jobs_);
  }

  std::string line(const std::string& what) const {
    char buf[640];
    const double e = eta();
    std::snprintf(buf, sizeof buf, "[%*d/%d %3.0f%%] %s | elapsed %s, ETA %s", width(), done_, total_,
                  total_ ? 100.0 * done_ / total_ : 100.0, what.c_str(), clock(elapsed()).c_str(),
                  e < 0 ? "?" : clock(e).c_str());
    return buf;
  }

  static std::string clock(double s) {
    char buf[32];
    const long t = long(s + 0.5);
    if (t >= 3600)
      std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    else
      std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
    return buf;
  }

 private:
  int width() const { return total_ >= 1000 ? 4 : total_ >= 100 ? 3 : total_ >= 10 ? 2 : 1; }
  int total_, done_ = 0;
  std::map<std::string, double> remaining_;
  int jobs_;
  std::map<std::string, std::pair<double, double>> rate_;  // solver -> (cpu s, cost)
  std::pair<double, double> all_{0, 0};
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace hb
