#include "harness/athdf.hpp"

#include <H5Cpp.h>

#include <cstdint>
#include <sstream>
#include <vector>

#include "harness/athdf_blocks.hpp"
#include "harness/atomic_file.hpp"
#include "harness/hdf5_image.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

void write_athdf(const std::string& path, const Snapshot& s, const XdmfMesh& mesh, long long cycle) {
  write_athdf_blocks(path, s, mesh, cycle, AthdfLayout{});  // one meshblock of prim, double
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
