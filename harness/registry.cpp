#include "harness/registry.hpp"

#include "solvers/cartesian/cartesian.hpp"
#include "solvers/exact/exact_solver.hpp"
#ifdef HB_HAVE_mfm
#include "solvers/mfm/mfm.hpp"
#endif
#ifdef HB_HAVE_sph
#include "solvers/sph/sph.hpp"
#endif
#ifdef HB_HAVE_voronoi
#include "solvers/voronoi/voronoi.hpp"
#endif

namespace hb {

const std::vector<SolverInfo>& solver_registry() {
  static const std::vector<SolverInfo> r = [] {
    std::vector<SolverInfo> v;
    v.push_back(cartesian_info());
    v.push_back(exact_info());
#ifdef HB_HAVE_mfm
    v.push_back(mfm_info());
    v.push_back(mfv_info());
#endif
#ifdef HB_HAVE_voronoi
    v.push_back(voronoi_info());
#endif
#ifdef HB_HAVE_sph
    v.push_back(sph_info());
#endif
    return v;
  }();
  return r;
}

const std::vector<std::string>& planned_solvers() {
  static const std::vector<std::string> p = {"cartesian", "voronoi", "sph", "mfm", "mfv", "exact"};
  return p;
}

const SolverInfo& find_solver(const std::string& name) {
  for (auto& s : solver_registry())
    if (s.name == name) return s;
  std::string avail;
  for (auto& s : solver_registry()) avail += (avail.empty() ? "" : ", ") + s.name;
  bool planned = false;
  for (auto& p : planned_solvers()) planned = planned || p == name;
  throw ConfigError("command line", "solver",
                    (planned ? "solver '" + name + "' is not implemented yet" : "unknown solver '" + name + "'") +
                        "; available: " + avail);
}

}  // namespace hb
