#include "harness/athdf.hpp"

#include <H5Cpp.h>

#include <cstdint>
#include <sstream>
#include <vector>

#include "harness/atomic_file.hpp"
#include "harness/hdf5_image.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

template <class T>
void attr(H5::H5File& f, const char* name, const H5::PredType& t, const std::vector<T>& v) {
  const hsize_t n = v.size();
  H5::DataSpace sp(1, &n);
  f.createAttribute(name, t, sp).write(t, v.data());
}

template <class T>
void scalar_attr(H5::H5File& f, const char* name, const H5::PredType& t, T v) {
  f.createAttribute(name, t, H5::DataSpace(H5S_SCALAR)).write(t, &v);
}

// Fixed-length byte strings, as Athena++ writes them (yt decodes them as bytes).
void string_attr(H5::H5File& f, const char* name, const std::vector<std::string>& v, bool scalar) {
  std::size_t len = 1;
  for (auto& s : v) len = std::max(len, s.size());
  H5::StrType t(H5::PredType::C_S1, len);
  t.setStrpad(H5T_STR_NULLPAD);
  std::string buf(len * v.size(), '\0');
  for (std::size_t k = 0; k < v.size(); ++k) buf.replace(k * len, v[k].size(), v[k]);
  const hsize_t n = v.size();
  H5::DataSpace sp = scalar ? H5::DataSpace(H5S_SCALAR) : H5::DataSpace(1, &n);
  f.createAttribute(name, t, sp).write(t, buf.data());
}

void dataset(H5::H5File& f, const char* name, const std::vector<double>& v, std::vector<hsize_t> dims) {
  H5::DataSpace sp(int(dims.size()), dims.data());
  f.createDataSet(name, H5::PredType::IEEE_F64LE, sp).write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

}  // namespace

void write_athdf(const std::string& path, const Snapshot& s, const XdmfMesh& mesh, long long cycle) {
  const auto& n = mesh.n;
  const std::size_t cells = std::size_t(n[0]) * n[1] * n[2];
  if (s.size() != cells) throw std::invalid_argument("write_athdf " + path + ": not the mesh's cell count");
  H5::Exception::dontPrint();
  try {
    Hdf5Image image;
    H5::H5File& f = image.file();
    scalar_attr(f, "NumCycles", H5::PredType::NATIVE_INT32, std::int32_t(cycle));
    scalar_attr(f, "Time", H5::PredType::NATIVE_DOUBLE, s.time);
    string_attr(f, "Coordinates", {"cartesian"}, true);
    const char* root[3] = {"RootGridX1", "RootGridX2", "RootGridX3"};
    for (int a = 0; a < 3; ++a)
      attr(f, root[a], H5::PredType::NATIVE_DOUBLE,
           std::vector<double>{mesh.lo[a], mesh.lo[a] + n[a] * mesh.dx[a], 1.0});
    attr(f, "RootGridSize", H5::PredType::NATIVE_INT32, std::vector<std::int32_t>{n[0], n[1], n[2]});
    scalar_attr(f, "NumMeshBlocks", H5::PredType::NATIVE_INT32, std::int32_t(1));
    attr(f, "MeshBlockSize", H5::PredType::NATIVE_INT32, std::vector<std::int32_t>{n[0], n[1], n[2]});
    scalar_attr(f, "MaxLevel", H5::PredType::NATIVE_INT32, std::int32_t(0));
    attr(f, "NumVariables", H5::PredType::NATIVE_INT32, std::vector<std::int32_t>{5});
    string_attr(f, "DatasetNames", {"prim"}, false);
    string_attr(f, "VariableNames", {"rho", "press", "vel1", "vel2", "vel3"}, false);
    {
      const hsize_t one = 1;
      H5::DataSpace sp(1, &one);
      const std::int32_t level = 0;
      f.createDataSet("Levels", H5::PredType::STD_I32LE, sp).write(&level, H5::PredType::NATIVE_INT32);
      const hsize_t d2[2] = {1, 3};
      const std::int64_t loc[3] = {0, 0, 0};
      f.createDataSet("LogicalLocations", H5::PredType::STD_I64LE, H5::DataSpace(2, d2))
          .write(loc, H5::PredType::NATIVE_INT64);
    }
    const char* faces[3] = {"x1f", "x2f", "x3f"};
    const char* centres[3] = {"x1v", "x2v", "x3v"};
    for (int a = 0; a < 3; ++a) {
      std::vector<double> xf(n[a] + 1), xv(n[a]);
      for (int i = 0; i <= n[a]; ++i) xf[i] = mesh.lo[a] + i * mesh.dx[a];
      for (int i = 0; i < n[a]; ++i) xv[i] = mesh.lo[a] + (i + 0.5) * mesh.dx[a];
      dataset(f, faces[a], xf, {1, hsize_t(n[a] + 1)});
      dataset(f, centres[a], xv, {1, hsize_t(n[a])});
    }
    std::vector<double> prim(5 * cells);
    for (std::size_t c = 0; c < cells; ++c) {
      prim[c] = s.rho[c];
      prim[cells + c] = s.P[c];
      for (int a = 0; a < 3; ++a) prim[(2 + a) * cells + c] = s.v[c][a];
    }
    dataset(f, "prim", prim, {5, 1, hsize_t(n[2]), hsize_t(n[1]), hsize_t(n[0])});
    write_hdf5_image(image, path);
  } catch (const H5::Exception& e) {
    throw IoError("cannot write " + path + ": " + e.getDetailMsg());
  }
}

void write_athdf_xdmf(const std::string& path, const std::string& athdf, const XdmfMesh& mesh, double time) {
  const auto& n = mesh.n;
  std::ostringstream o;
  o.precision(17);
  const std::string cells = std::to_string(n[2]) + " " + std::to_string(n[1]) + " " + std::to_string(n[0]);
  o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n  <Domain>\n"
    << "    <Grid Name=\"MeshBlock0\" GridType=\"Uniform\">\n"
    << "      <Time Value=\"" << time << "\"/>\n"
    << "      <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << n[2] + 1 << " " << n[1] + 1 << " " << n[0] + 1
    << "\"/>\n"
    << "      <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
    << "        <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << mesh.lo[2] << " "
    << mesh.lo[1] << " " << mesh.lo[0] << "</DataItem>\n"
    << "        <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << mesh.dx[2] << " "
    << mesh.dx[1] << " " << mesh.dx[0] << "</DataItem>\n"
    << "      </Geometry>\n";
  const char* names[5] = {"rho", "press", "vel1", "vel2", "vel3"};
  for (int v = 0; v < 5; ++v)  // prim[v][block 0][k][j][i]
    o << "      <Attribute Name=\"" << names[v] << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << "        <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << cells << "\">\n"
      << "          <DataItem Dimensions=\"3 5\" NumberType=\"Int\" Format=\"XML\">" << v << " 0 0 0 0 1 1 1 1 1 1 1 "
      << cells << "</DataItem>\n"
      << "          <DataItem Dimensions=\"5 1 " << cells << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
      << athdf << ":/prim</DataItem>\n"
      << "        </DataItem>\n"
      << "      </Attribute>\n";
  o << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  write_file_atomic(path, o.str());
}

}  // namespace hb
