#include "harness/xdmf.hpp"

#include <cstdio>
#include <sstream>

#include "harness/atomic_file.hpp"

namespace hb {

namespace {

std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// Attribute and its DataItem: `dims` the XDMF dimensions, `dataset` a path in the snapshot.
void attribute(std::ostringstream& o, const std::string& name, const char* type, const char* centre,
               const std::string& dims, const std::string& h5, const std::string& dataset, const char* number = "Float",
               int precision = 8) {
  o << "      <Attribute Name=\"" << name << "\" AttributeType=\"" << type << "\" Center=\"" << centre << "\">\n"
    << "        <DataItem Dimensions=\"" << dims << "\" NumberType=\"" << number << "\" Precision=\"" << precision
    << "\" Format=\"HDF\">" << h5 << ":" << dataset << "</DataItem>\n"
    << "      </Attribute>\n";
}

}  // namespace

std::string xdmf_grid(const std::string& h5, std::size_t N, double time, const XdmfMesh* mesh, bool with_time,
                      const std::string& indent) {
  std::ostringstream o;
  std::string dims, dims3;
  const char* centre;
  if (mesh) {
    const auto& n = mesh->n;
    o << "    <Grid Name=\"mesh\" GridType=\"Uniform\">\n"
      << (with_time ? "      <Time Value=\"" + num(time) + "\"/>\n" : std::string())
      << "      <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << n[2] + 1 << " " << n[1] + 1 << " " << n[0] + 1
      << "\"/>\n"
      << "      <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
      << "        <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << num(mesh->lo[2])
      << " " << num(mesh->lo[1]) << " " << num(mesh->lo[0]) << "</DataItem>\n"
      << "        <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << num(mesh->dx[2])
      << " " << num(mesh->dx[1]) << " " << num(mesh->dx[0]) << "</DataItem>\n"
      << "      </Geometry>\n";
    dims = std::to_string(n[2]) + " " + std::to_string(n[1]) + " " + std::to_string(n[0]);
    dims3 = dims + " 3";
    centre = "Cell";
  } else {
    o << "    <Grid Name=\"particles\" GridType=\"Uniform\">\n"
      << (with_time ? "      <Time Value=\"" + num(time) + "\"/>\n" : std::string())
      << "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << N << "\" NodesPerElement=\"1\">\n"
      << "        <DataItem Dimensions=\"" << N << " 1\" NumberType=\"UInt\" Precision=\"8\" Format=\"HDF\">" << h5
      << ":/Xdmf/Vertices</DataItem>\n"
      << "      </Topology>\n"
      << "      <Geometry GeometryType=\"XYZ\">\n"
      << "        <DataItem Dimensions=\"" << N << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5
      << ":/PartType0/Coordinates</DataItem>\n"
      << "      </Geometry>\n";
    dims = std::to_string(N);
    dims3 = dims + " 3";
    centre = "Node";
  }
  for (const char* f : {"Density", "Pressure", "InternalEnergy", "Masses", "Volume", "SmoothingLength"})
    attribute(o, f, "Scalar", centre, dims, h5, std::string("/PartType0/") + f);
  attribute(o, "Velocities", "Vector", centre, dims3, h5, "/PartType0/Velocities");
  attribute(o, "ParticleIDs", "Scalar", centre, dims, h5, "/PartType0/ParticleIDs", "UInt", 8);
  o << "    </Grid>\n";
  // re-indented for a grid inside a collection
  std::string out, line;
  std::istringstream in(o.str());
  while (std::getline(in, line)) out += indent + line + "\n";
  return out;
}

std::string xdmf_text(const std::string& h5, const Snapshot& s, const XdmfMesh* mesh) {
  return "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n" +
         xdmf_grid(h5, s.size(), s.time, mesh, false, "") + "  </Domain>\n</Xdmf>\n";
}

std::string xdmf_series_text(const std::vector<XdmfOutput>& outputs, const XdmfMesh* mesh) {
  std::string t =
      "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
      "    <Grid Name=\"outputs\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (auto& o : outputs) t += xdmf_grid(o.h5_name, o.elements, o.time, mesh, true, "    ");
  return t + "    </Grid>\n  </Domain>\n</Xdmf>\n";
}

void write_xdmf(const std::string& path, const std::string& h5_name, const Snapshot& s, const XdmfMesh* mesh) {
  write_file_atomic(path, xdmf_text(h5_name, s, mesh));
}

}  // namespace hb
