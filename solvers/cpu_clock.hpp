#pragma once
// The two clocks of the project, named for what they measure:
//  - process_cpu_seconds(): CPU seconds of the whole process (all threads), the clock every speed
//    figure is quoted in (element-updates per CPU second): the runner's run total, and every phase
//    the harness subtracts from it (the effects' phases: hydro's share is the rest), so that a
//    share never exceeds 1 on a loaded machine, where wall time runs ahead of CPU time.
//  - monotonic_seconds(): wall seconds of the monotonic clock, for phase timers inside a step where
//    the CPU clock's cost matters (a system call, 1.6 us: 15% of a 1D Cartesian step of 1024 cells
//    at a dozen calls; the monotonic clock is a vDSO read, ~20 ns). On one thread the two agree;
//    the Cartesian solver's hydro phases use it, and say so in their results.
#include <chrono>
#include <ctime>

namespace hb {

inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace hb
