#pragma once
// Checks shared by the test folders (header only: tests/support has no test executable of its own).
//  - expect_identical: two snapshots equal bit for bit in every field;
//  - expect_restart_bit_identical: a run stopped after some steps and restarted from its checkpoint
//    ends bit-identical to the uninterrupted run, with the same steps, counters and outputs (with
//    kAtFirstOutput, stopped at the step of the first output: a synchronisation point of time bins);
//  - expect_restarts_bit_identical: both of those, mid-interval after some steps and at the first output;
//  - expect_tracer_conserved: a passive scalar's mass sum m c the same to round-off, c within [0, 1].
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "harness/runner.hpp"
#include "solvers/snapshot.hpp"

namespace hb::testing_support {

template <class T>
bool bit_identical(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

inline void expect_identical(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof(double)), 0);
  EXPECT_EQ(a.dim, b.dim);
  EXPECT_TRUE(bit_identical(a.x, b.x)) << "positions";
  EXPECT_TRUE(bit_identical(a.v, b.v)) << "velocities";
  EXPECT_TRUE(bit_identical(a.mass, b.mass)) << "masses";
  EXPECT_TRUE(bit_identical(a.rho, b.rho)) << "density";
  EXPECT_TRUE(bit_identical(a.P, b.P)) << "pressure";
  EXPECT_TRUE(bit_identical(a.u, b.u)) << "internal energy";
  EXPECT_TRUE(bit_identical(a.h, b.h)) << "smoothing length";
  EXPECT_TRUE(bit_identical(a.volume, b.volume)) << "volume";
  EXPECT_TRUE(bit_identical(a.id, b.id)) << "ids";
  EXPECT_TRUE(bit_identical(a.scalar, b.scalar)) << "scalar";
}

inline void expect_tracer_conserved(const Snapshot& a, const Snapshot& b) {
  auto tracer = [](const Snapshot& s) {
    long double m = 0;
    for (std::size_t i = 0; i < s.size(); ++i) m += (long double)s.mass[i] * s.scalar[i];
    return (double)m;
  };
  EXPECT_NEAR(tracer(b) / tracer(a), 1.0, 1e-13);
  for (std::size_t i = 0; i < b.size(); ++i) {
    ASSERT_GE(b.scalar[i], -1e-12);
    ASSERT_LE(b.scalar[i], 1 + 1e-12);
  }
}

inline constexpr int kAtFirstOutput = -1;

// `base` must keep its snapshots in memory; the interrupted run writes its checkpoint to a fresh
// temporary directory named after `tag`.
inline void expect_restart_bit_identical(RunRequest base, int stop_after_steps, const std::string& tag) {
  namespace fs = std::filesystem;
  base.keep_snapshots_in_memory = true;
  const RunResult full = run(base);
  ASSERT_EQ(full.status, "completed") << full.results["error"];
  if (stop_after_steps == kAtFirstOutput) {
    ASSERT_GE(full.results["outputs"].size(), 2u) << "a restart at the first output needs a later one";
    stop_after_steps = full.results["outputs"][0]["step"].get<int>();
  }

  const fs::path d = fs::temp_directory_path() / ("hb_ckpt_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  RunRequest part = base;
  part.out_dir = d.string();
  part.snapshots = false;
  part.max_steps = stop_after_steps;
  const RunResult first = run(part);
  ASSERT_EQ(first.status, "interrupted");
  ASSERT_TRUE(fs::exists(d / "checkpoint.h5"));

  RunRequest rest;
  rest.restart = (d / "checkpoint.h5").string();
  rest.keep_snapshots_in_memory = true;
  const RunResult second = run(rest);
  ASSERT_EQ(second.status, "completed") << second.results["error"];
  ASSERT_FALSE(second.snapshots.empty());
  expect_identical(full.snapshots.back(), second.snapshots.back());
  EXPECT_EQ(full.results["steps"], second.results["steps"]);
  // Every counter but the voronoi tessellator's diagnostics of the work its triangulations did since
  // the process started (mesh.hpp): a restart rebuilds its mesh, and a local build's search radii start
  // afresh, so they count other triangulations of the same mesh.
  auto counters = [](nlohmann::json c) {
    for (const char* k : {"exact_circumcentres", "local_mesh_builds", "local_mesh_points", "local_mesh_rounds"})
      c.erase(k);
    return c;
  };
  EXPECT_EQ(counters(full.results["counters"]), counters(second.results["counters"]));
  // Outputs before the interruption were kept: both runs report every output time.
  EXPECT_EQ(full.results["outputs"].size(), second.results["outputs"].size());
  fs::remove_all(d);
}

// A run with individual time steps stopped both ways: after `stop_after_steps` steps (mid-interval) and
// at its first output (where an interval ends), each restarted and compared.
inline void expect_restarts_bit_identical(const RunRequest& base, int stop_after_steps, const std::string& tag) {
  expect_restart_bit_identical(base, stop_after_steps, tag);
  expect_restart_bit_identical(base, kAtFirstOutput, tag + "_sync");
}

}  // namespace hb::testing_support
