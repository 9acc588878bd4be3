// SWIFT's smoothing length h is not the kernel's support radius H: SWIFT follows Dehnen & Aly (2012,
// MNRAS 425, 1068, their table 1), H = kernel_gamma h, with h tied to the kernel's standard
// deviation. These are the ratios SWIFT uses (its src/kernel_hydro.h, read for the numbers only),
// per kernel and dimension; hydrobench's kernels (solvers/common/kernels.hpp) are written in H.
#pragma once
#include <string>

#include "problems/vocabulary/errors.hpp"

namespace hb {

// H / h for one of hydrobench's kernels in SWIFT; ConfigError for a kernel SWIFT has no match for.
inline double swift_kernel_gamma(const std::string& kernel, int dim) {
  struct Row {
    const char* ours;
    const char* swift;
    double g[3];  // 1D, 2D, 3D (0: SWIFT does not define it)
  };
  static const Row rows[] = {{"cubic", "cubic-spline", {1.732051, 1.778002, 1.825742}},
                             {"quintic", "quintic-spline", {2.121321, 2.158131, 2.195775}},
                             {"wendland_c2", "wendland-C2", {1.620185, 1.897367, 1.936492}},
                             {"wendland_c4", "wendland-C4", {0, 2.171239, 2.207940}}};
  for (const Row& r : rows)
    if (kernel == r.ours && dim >= 1 && dim <= 3 && r.g[dim - 1] > 0) return r.g[dim - 1];
  throw ConfigError("command line", "opt kernel",
                    "a kernel SWIFT has in " + std::to_string(dim) +
                        "D (cubic, quintic, wendland_c2, wendland_c4), got '" + kernel + "'");
}

// SWIFT's configure name of the kernel (--with-kernel=...).
inline std::string swift_kernel_name(const std::string& kernel) {
  if (kernel == "cubic") return "cubic-spline";
  if (kernel == "quintic") return "quintic-spline";
  if (kernel == "wendland_c2") return "wendland-C2";
  if (kernel == "wendland_c4") return "wendland-C4";
  return kernel;
}

}  // namespace hb
