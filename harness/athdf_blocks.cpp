#include "harness/athdf_blocks.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "harness/hdf5_image.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

std::uint64_t morton(const std::array<int, 3>& b) {
  std::uint64_t key = 0;
  for (int bit = 0; bit < 21; ++bit)
    for (int a = 0; a < 3; ++a) key |= std::uint64_t((b[a] >> bit) & 1) << (3 * bit + a);
  return key;
}

template <class T>
void attr(H5::H5File& f, const char* name, const H5::PredType& t, const std::vector<T>& v) {
  const hsize_t n = v.size();
  f.createAttribute(name, t, H5::DataSpace(1, &n)).write(t, v.data());
}

void strings(H5::H5File& f, const char* name, const std::vector<std::string>& v, bool scalar) {
  std::size_t len = 1;
  for (auto& s : v) len = std::max(len, s.size());
  H5::StrType t(H5::PredType::C_S1, len);
  t.setStrpad(H5T_STR_NULLPAD);
  std::string buf(len * v.size(), '\0');
  for (std::size_t k = 0; k < v.size(); ++k) buf.replace(k * len, v[k].size(), v[k]);
  const hsize_t n = v.size();
  f.createAttribute(name, t, scalar ? H5::DataSpace(H5S_SCALAR) : H5::DataSpace(1, &n)).write(t, buf.data());
}

}  // namespace

std::vector<std::array<int, 3>> athena_block_order(const std::array<int, 3>& blocks) {
  std::vector<std::array<int, 3>> v;
  for (int k = 0; k < blocks[2]; ++k)
    for (int j = 0; j < blocks[1]; ++j)
      for (int i = 0; i < blocks[0]; ++i) v.push_back({i, j, k});
  std::sort(v.begin(), v.end(), [](auto& a, auto& b) { return morton(a) < morton(b); });
  return v;
}

void write_athdf_blocks(const std::string& path, const Snapshot& s, const XdmfMesh& mesh, long long cycle,
                        const AthdfLayout& L) {
  const auto& n = mesh.n;
  std::array<int, 3> act{}, mb{}, g{};
  for (int a = 0; a < 3; ++a) {
    if (L.blocks[a] < 1 || n[a] % L.blocks[a]) throw std::invalid_argument("athdf blocks must divide the mesh");
    act[a] = n[a] / L.blocks[a];
    g[a] = n[a] > 1 ? L.ghost_zones : 0;  // a collapsed axis has no ghost zones
    mb[a] = act[a] + 2 * g[a];
  }
  const std::size_t cells = std::size_t(n[0]) * n[1] * n[2];
  if (s.size() != cells) throw std::invalid_argument("write_athdf_blocks " + path + ": not the mesh's cell count");
  const auto order = athena_block_order(L.blocks);
  const std::size_t nb = order.size(), per = std::size_t(mb[0]) * mb[1] * mb[2];
  H5::Exception::dontPrint();
  try {
    Hdf5Image image;
    H5::H5File& f = image.file();
    const std::int32_t cyc = std::int32_t(cycle);
    f.createAttribute("NumCycles", H5::PredType::NATIVE_INT32, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_INT32, &cyc);
    f.createAttribute("Time", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_DOUBLE, &s.time);
    strings(f, "Coordinates", {"cartesian"}, true);
    const char* root[3] = {"RootGridX1", "RootGridX2", "RootGridX3"};
    for (int a = 0; a < 3; ++a)
      attr(f, root[a], H5::PredType::NATIVE_DOUBLE,
           std::vector<double>{mesh.lo[a], mesh.lo[a] + n[a] * mesh.dx[a], 1.0});
    attr(f, "RootGridSize", H5::PredType::NATIVE_INT32, std::vector<std::int32_t>{n[0], n[1], n[2]});
    const std::int32_t nbi = std::int32_t(nb), zero = 0;
    f.createAttribute("NumMeshBlocks", H5::PredType::NATIVE_INT32, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_INT32, &nbi);
    attr(f, "MeshBlockSize", H5::PredType::NATIVE_INT32, std::vector<std::int32_t>{mb[0], mb[1], mb[2]});
    f.createAttribute("MaxLevel", H5::PredType::NATIVE_INT32, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_INT32, &zero);
    std::vector<std::string> dsets, vars;
    std::vector<std::int32_t> nvars;
    if (L.prim) {
      dsets.push_back("prim");
      nvars.push_back(5);
      vars.insert(vars.end(), {"rho", "press", "vel1", "vel2", "vel3"});
    }
    if (L.cons) {
      dsets.push_back("cons");
      nvars.push_back(5);
      vars.insert(vars.end(), {"dens", "Etot", "mom1", "mom2", "mom3"});
    }
    attr(f, "NumVariables", H5::PredType::NATIVE_INT32, nvars);
    strings(f, "DatasetNames", dsets, false);
    strings(f, "VariableNames", vars, false);
    std::vector<std::int32_t> levels(nb, 0);
    std::vector<std::int64_t> locs;
    for (auto& b : order) locs.insert(locs.end(), {b[0], b[1], b[2]});
    const hsize_t nbh = nb, d2[2] = {nb, 3};
    f.createDataSet("Levels", H5::PredType::STD_I32LE, H5::DataSpace(1, &nbh))
        .write(levels.data(), H5::PredType::NATIVE_INT32);
    f.createDataSet("LogicalLocations", H5::PredType::STD_I64LE, H5::DataSpace(2, d2))
        .write(locs.data(), H5::PredType::NATIVE_INT64);
    const char* faces[3] = {"x1f", "x2f", "x3f"};
    const char* centres[3] = {"x1v", "x2v", "x3v"};
    for (int a = 0; a < 3; ++a) {
      std::vector<double> xf, xv;
      for (auto& b : order) {
        for (int i = -g[a]; i <= act[a] + g[a]; ++i) xf.push_back(mesh.lo[a] + (b[a] * act[a] + i) * mesh.dx[a]);
        for (int i = -g[a]; i < act[a] + g[a]; ++i) xv.push_back(mesh.lo[a] + (b[a] * act[a] + i + 0.5) * mesh.dx[a]);
      }
      const hsize_t df[2] = {nb, hsize_t(mb[a] + 1)}, dv[2] = {nb, hsize_t(mb[a])};
      f.createDataSet(faces[a], H5::PredType::IEEE_F64LE, H5::DataSpace(2, df))
          .write(xf.data(), H5::PredType::NATIVE_DOUBLE);
      f.createDataSet(centres[a], H5::PredType::IEEE_F64LE, H5::DataSpace(2, dv))
          .write(xv.data(), H5::PredType::NATIVE_DOUBLE);
    }
    auto fill = [&](const std::string& ds, auto value) {
      std::vector<double> out(5 * nb * per);
      for (std::size_t bi = 0; bi < nb; ++bi)
        for (int k = 0; k < mb[2]; ++k)
          for (int j = 0; j < mb[1]; ++j)
            for (int i = 0; i < mb[0]; ++i) {
              const int ijk[3] = {i, j, k};
              int I[3];
              for (int a = 0; a < 3; ++a)
                I[a] = std::clamp(order[bi][a] * act[a] + ijk[a] - g[a], 0, n[a] - 1);  // ghosts: nearest cell
              const std::size_t c = (std::size_t(I[2]) * n[1] + I[1]) * n[0] + I[0];
              for (int var = 0; var < 5; ++var)
                out[((std::size_t(var) * nb + bi) * mb[2] + k) * mb[1] * mb[0] + std::size_t(j) * mb[0] + i] =
                    value(var, c);
            }
      const hsize_t d5[5] = {5, nb, hsize_t(mb[2]), hsize_t(mb[1]), hsize_t(mb[0])};
      f.createDataSet(ds, L.single ? H5::PredType::IEEE_F32LE : H5::PredType::IEEE_F64LE, H5::DataSpace(5, d5))
          .write(out.data(), H5::PredType::NATIVE_DOUBLE);
    };
    if (L.prim)
      fill("prim", [&](int var, std::size_t c) { return var == 0 ? s.rho[c] : var == 1 ? s.P[c] : s.v[c][var - 2]; });
    if (L.cons)
      fill("cons", [&](int var, std::size_t c) {
        const double ke = 0.5 * s.rho[c] * (s.v[c][0] * s.v[c][0] + s.v[c][1] * s.v[c][1] + s.v[c][2] * s.v[c][2]);
        return var == 0 ? s.rho[c] : var == 1 ? s.P[c] / (L.gamma - 1) + ke : s.rho[c] * s.v[c][var - 2];
      });
    write_hdf5_image(image, path);
  } catch (const H5::Exception& e) {
    throw IoError("cannot write " + path + ": " + e.getDetailMsg());
  }
}

}  // namespace hb
