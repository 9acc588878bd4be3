// Every image code a domain can produce (ParticleDomain): per axis the particle itself, and on a
// periodic axis the two shifts or on a wall axis the two mirrors. For brute-force references.
#pragma once
#include <cstdint>
#include <vector>

#include "solvers/common/neighbours.hpp"

namespace hb::test {

inline std::vector<std::uint8_t> all_image_codes(const ParticleDomain& d) {
  std::vector<std::uint8_t> out;
  const int pw[3] = {1, 5, 25};
  int opt[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, n[3] = {1, 1, 1};
  for (int a = 0; a < d.dim; ++a) {
    n[a] = 3;
    opt[a][1] = d.periodic[a] ? 1 : 3;
    opt[a][2] = d.periodic[a] ? 2 : 4;
  }
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        out.push_back(std::uint8_t(opt[0][i] * pw[0] + opt[1][j] * pw[1] + opt[2][k] * pw[2]));
  return out;
}

}  // namespace hb::test
