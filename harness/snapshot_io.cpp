#include "harness/snapshot_io.hpp"

#include <H5Cpp.h>

#include <array>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "harness/ascii_text.hpp"
#include "harness/hdf5_image.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

using nlohmann::json;

// ---------------------------------------------------------------- parameters: flatten and escape

void flatten_into(const json& j, const std::string& key, json& out) {
  const std::string k = key.empty() ? std::string("value") : key;
  switch (j.type()) {
    case json::value_t::object:
      if (j.empty()) {
        out[k] = "{}";
        return;
      }
      for (auto it = j.begin(); it != j.end(); ++it)
        flatten_into(it.value(), key.empty() ? it.key() : key + "." + it.key(), out);
      return;
    case json::value_t::array: {
      if (j.empty()) {
        out[k] = "[]";
        return;
      }
      bool numbers = true;
      for (const auto& e : j)
        if (!e.is_number() || e.is_boolean()) numbers = false;
      if (numbers) {
        out[k] = j;
        return;
      }
      for (std::size_t i = 0; i < j.size(); ++i) flatten_into(j[i], k + "." + std::to_string(i), out);
      return;
    }
    case json::value_t::null:
      out[k] = "null";
      return;
    default:
      out[k] = j;
  }
}

// ---------------------------------------------------------------- HDF5 helpers

H5::DataSpace scalar_space() { return H5::DataSpace(H5S_SCALAR); }

void attr_double(H5::H5Object& o, const char* name, double v) {
  o.createAttribute(name, H5::PredType::NATIVE_DOUBLE, scalar_space()).write(H5::PredType::NATIVE_DOUBLE, &v);
}
void attr_int32(H5::H5Object& o, const char* name, std::int32_t v) {
  o.createAttribute(name, H5::PredType::NATIVE_INT32, scalar_space()).write(H5::PredType::NATIVE_INT32, &v);
}
template <class T>
void attr_array(H5::H5Object& o, const std::string& name, const H5::PredType& t, const std::vector<T>& v) {
  const hsize_t n = v.size();
  H5::DataSpace sp(1, &n);
  o.createAttribute(name, t, sp).write(t, v.data());
}
// An attribute lives in its object's header, which holds at most 64 KiB (compact storage, the
// default file format): a longer text (a scene's description or notes) becomes a scalar string
// dataset of the same name in the group, which has no limit; read_snapshot_parameters reads both.
constexpr std::size_t kMaxAttributeText = 60000;

void attr_string(H5::Group& g, const std::string& name, const std::string& raw) {
  const std::string s = escape_ascii(raw);
  H5::StrType t(H5::PredType::C_S1, s.size() + 1);
  t.setCset(H5T_CSET_ASCII);
  t.setStrpad(H5T_STR_NULLTERM);
  if (s.size() > kMaxAttributeText)
    g.createDataSet(name, t, scalar_space()).write(s.c_str(), t);
  else
    g.createAttribute(name, t, scalar_space()).write(t, s.c_str());
}
H5::EnumType bool_type() {
  H5::EnumType t(H5::PredType::NATIVE_INT8);
  std::int8_t f = 0, tr = 1;
  t.insert("FALSE", &f);
  t.insert("TRUE", &tr);
  return t;
}

void write_dataset(H5::Group& g, const char* name, const double* data, hsize_t n, hsize_t cols) {
  const hsize_t dims[2] = {n, cols};
  H5::DataSpace sp(cols == 1 ? 1 : 2, dims);
  auto ds = g.createDataSet(name, H5::PredType::IEEE_F64LE, sp);
  if (n > 0) ds.write(data, H5::PredType::NATIVE_DOUBLE);
}

void write_parameters(H5::Group& g, const json& flat) {
  for (auto it = flat.begin(); it != flat.end(); ++it) {
    const std::string& k = it.key();
    const json& v = it.value();
    if (v.is_string()) {
      attr_string(g, k, v.get<std::string>());
    } else if (v.is_boolean()) {
      const auto t = bool_type();
      const std::int8_t b = v.get<bool>() ? 1 : 0;
      g.createAttribute(k, t, scalar_space()).write(t, &b);
    } else if (v.is_number_float()) {
      attr_double(g, k.c_str(), v.get<double>());
    } else if (v.is_number_integer()) {
      // unsigned values beyond int64 are stored as doubles
      if (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(INT64_MAX)) {
        attr_double(g, k.c_str(), v.get<double>());
      } else {
        const std::int64_t x = v.get<std::int64_t>();
        g.createAttribute(k, H5::PredType::NATIVE_INT64, scalar_space()).write(H5::PredType::NATIVE_INT64, &x);
      }
    } else if (v.is_array()) {  // numbers only (flatten_parameters)
      bool all_int = true;
      for (const auto& e : v)
        if (!e.is_number_integer()) all_int = false;
      if (all_int) {
        std::vector<std::int64_t> a;
        for (const auto& e : v) a.push_back(e.get<std::int64_t>());
        attr_array(g, k, H5::PredType::NATIVE_INT64, a);
      } else {
        std::vector<double> a;
        for (const auto& e : v) a.push_back(e.get<double>());
        attr_array(g, k, H5::PredType::NATIVE_DOUBLE, a);
      }
    }
  }
}

// ---------------------------------------------------------------- reading

struct Reader {
  std::string path;
  H5::H5File file;

  explicit Reader(const std::string& p) : path(p), file(open(p)) {}
  static H5::H5File open(const std::string& p) {
    H5::Exception::dontPrint();
    if (!std::filesystem::exists(p)) throw ConfigError(p, "", "an existing HDF5 snapshot file (file not found)");
    try {
      return H5::H5File(p, H5F_ACC_RDONLY);
    } catch (const H5::Exception& e) {
      throw ConfigError(p, "", "a readable HDF5 snapshot file (" + e.getDetailMsg() + ")");
    }
  }
  H5::Group group(const std::string& name) {
    try {
      return file.openGroup(name);
    } catch (const H5::Exception&) {
      throw ConfigError(path, name, "group " + name + " (SWIFT / GADGET layout)");
    }
  }
  template <class T>
  std::vector<T> attr(H5::Group& g, const std::string& gname, const std::string& name, const H5::PredType& t,
                      std::size_t expect) {
    const std::string key = gname + "/" + name;
    try {
      if (!g.attrExists(name)) throw ConfigError(path, key, "attribute present");
      auto a = g.openAttribute(name);
      const auto n = (std::size_t)a.getSpace().getSimpleExtentNpoints();
      if (expect && n != expect)
        throw ConfigError(path, key, std::to_string(expect) + " value(s), found " + std::to_string(n));
      std::vector<T> v(n);
      a.read(t, v.data());
      return v;
    } catch (const H5::Exception& e) {
      throw ConfigError(path, key, "a readable attribute (" + e.getDetailMsg() + ")");
    }
  }
  std::vector<double> dataset(H5::Group& g, const std::string& name, std::size_t n, std::size_t cols) {
    const std::string key = "PartType0/" + name;
    try {
      if (!g.nameExists(name)) throw ConfigError(path, key, "dataset present");
      auto ds = g.openDataSet(name);
      auto sp = ds.getSpace();
      const int rank = sp.getSimpleExtentNdims();
      hsize_t dims[2] = {0, 1};
      if (rank < 1 || rank > 2) throw ConfigError(path, key, "a 1-D or 2-D dataset");
      sp.getSimpleExtentDims(dims);
      if (dims[0] != n || (rank == 2 ? dims[1] : 1) != cols)
        throw ConfigError(path, key,
                          std::to_string(n) + " x " + std::to_string(cols) + " values (NumPart_ThisFile[0]), found " +
                              std::to_string(dims[0]) + " x " + std::to_string(rank == 2 ? dims[1] : 1));
      std::vector<double> v(n * cols);
      if (n > 0) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
      return v;
    } catch (const H5::Exception& e) {
      throw ConfigError(path, key, "a readable dataset (" + e.getDetailMsg() + ")");
    }
  }
  SnapshotHeader header() {
    auto h = group("Header");
    SnapshotHeader r;
    // BoxSize: one number (GADGET) or one per axis (SWIFT); the box's largest side either way
    const auto box = attr<double>(h, "Header", "BoxSize", H5::PredType::NATIVE_DOUBLE, 0);
    if (box.empty() || box.size() > 3) throw ConfigError(path, "Header/BoxSize", "1 or 3 values");
    r.box_size = *std::max_element(box.begin(), box.end());
    r.time = attr<double>(h, "Header", "Time", H5::PredType::NATIVE_DOUBLE, 1)[0];
    // a 1D or 2D run is written as a thin 3D box (Dimension 3, for yt); its own dimension beside it
    r.dim = attr<std::int32_t>(h, "Header", h.attrExists("HydrobenchDimension") ? "HydrobenchDimension" : "Dimension",
                               H5::PredType::NATIVE_INT32, 1)[0];
    if (h.attrExists("HydrobenchOrigin")) {
      const auto o = attr<double>(h, "Header", "HydrobenchOrigin", H5::PredType::NATIVE_DOUBLE, 3);
      r.origin = {o[0], o[1], o[2]};
      r.shifted = true;
    }
    const auto lo = attr<std::uint32_t>(h, "Header", "NumPart_ThisFile", H5::PredType::NATIVE_UINT32, 6);
    const auto hw = h.attrExists("NumPart_Total_HighWord")
                        ? attr<std::uint32_t>(h, "Header", "NumPart_Total_HighWord", H5::PredType::NATIVE_UINT32, 6)
                        : std::vector<std::uint32_t>(6, 0);
    r.num_particles = (std::uint64_t(hw[0]) << 32) | lo[0];
    if (r.dim < 1 || r.dim > 3) throw ConfigError(path, "Header/Dimension", "1, 2 or 3");
    return r;
  }
};

}  // namespace

json flatten_parameters(const json& parameters) {
  json out = json::object();
  flatten_into(parameters, "", out);
  return out;
}

void write_snapshot(const std::string& path, const Snapshot& s, const SnapshotBox& box, const json& parameters) {
  const std::size_t N = s.size();
  if (s.v.size() != N || s.volume.size() != N || s.mass.size() != N || s.rho.size() != N || s.P.size() != N ||
      s.u.size() != N || s.h.size() != N || s.id.size() != N)
    throw std::invalid_argument("write_snapshot " + path + ": Snapshot arrays differ in length");
  const json flat = flatten_parameters(parameters);

  H5::Exception::dontPrint();
  try {
    Hdf5Image image;  // built in memory, written atomically (hdf5_image.hpp)
    H5::H5File& f = image.file();
    // The box as yt's SWIFT frontend takes it: [0, BoxSize] per axis. Axes the run does not have get
    // the largest side, and the elements sit on their mid-plane, so yt's default slices cut through them.
    double largest = 0;
    for (int a = 0; a < s.dim; ++a) largest = std::max(largest, box.length[a]);
    std::vector<double> sides(3);
    for (int a = 0; a < 3; ++a) sides[a] = a < s.dim ? box.length[a] : largest;
    std::vector<Vec3> stored(N);
    for (std::size_t i = 0; i < N; ++i)
      for (int a = 0; a < 3; ++a) stored[i][a] = a < s.dim ? s.x[i][a] - box.lo[a] : 0.5 * sides[a];
    {
      H5::Group h = f.createGroup("Header");
      attr_array(h, "BoxSize", H5::PredType::NATIVE_DOUBLE, sides);
      attr_array(h, "HydrobenchOrigin", H5::PredType::NATIVE_DOUBLE,
                 std::vector<double>{box.lo[0], box.lo[1], box.lo[2]});
      attr_double(h, "Time", s.time);
      attr_double(h, "Redshift", 0.0);
      attr_double(h, "Scale-factor", 1.0);
      attr_int32(h, "Dimension", 3);
      attr_int32(h, "HydrobenchDimension", s.dim);
      attr_string(h, "Code", "SWIFT");
      attr_array(h, "Flag_Entropy_ICs", H5::PredType::NATIVE_INT32, std::vector<std::int32_t>(6, 0));
      std::vector<std::uint32_t> np(6, 0), hw(6, 0);
      np[0] = std::uint32_t(N & 0xFFFFFFFFull);
      hw[0] = std::uint32_t(std::uint64_t(N) >> 32);
      attr_array(h, "NumPart_ThisFile", H5::PredType::NATIVE_UINT32, np);
      attr_array(h, "NumPart_Total", H5::PredType::NATIVE_UINT32, np);
      attr_array(h, "NumPart_Total_HighWord", H5::PredType::NATIVE_UINT32, hw);
      attr_array(h, "MassTable", H5::PredType::NATIVE_DOUBLE, std::vector<double>(6, 0.0));
      attr_int32(h, "NumFilesPerSnapshot", 1);
      attr_double(h, "Omega0", 0.0);
      attr_double(h, "OmegaLambda", 0.0);
      attr_double(h, "HubbleParam", 1.0);
    }
    {
      H5::Group g = f.createGroup("PartType0");
      static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
      write_dataset(g, "Coordinates", N ? stored[0].data() : nullptr, N, 3);
      write_dataset(g, "Velocities", N ? s.v[0].data() : nullptr, N, 3);
      write_dataset(g, "Masses", s.mass.data(), N, 1);
      write_dataset(g, "Density", s.rho.data(), N, 1);
      write_dataset(g, "InternalEnergy", s.u.data(), N, 1);
      write_dataset(g, "Pressure", s.P.data(), N, 1);
      write_dataset(g, "SmoothingLength", s.h.data(), N, 1);
      write_dataset(g, "Volume", s.volume.data(), N, 1);
      const hsize_t n = N;
      H5::DataSpace sp(1, &n);
      auto ds = g.createDataSet("ParticleIDs", H5::PredType::STD_U64LE, sp);
      if (N > 0) ds.write(s.id.data(), H5::PredType::NATIVE_UINT64);
    }
    {
      H5::Group p = f.createGroup("Parameters");
      write_parameters(p, flat);
    }
    {
      // SWIFT's groups yt reads: code units (cgs, all 1: the scenes are dimensionless, so rho = 1
      // reads as 1 g/cm^3), periodicity, no cosmology.
      H5::Group u = f.createGroup("Units");
      for (const char* k : {"Unit length in cgs (U_L)", "Unit mass in cgs (U_M)", "Unit time in cgs (U_t)",
                            "Unit current in cgs (U_I)", "Unit temperature in cgs (U_T)"})
        attr_array(u, k, H5::PredType::NATIVE_DOUBLE, std::vector<double>{1.0});
      H5::Group rp = f.createGroup("RuntimePars");
      attr_int32(rp, "PeriodicBoundariesOn", box.periodic ? 1 : 0);
      H5::Group pol = f.createGroup("Policy");
      attr_int32(pol, "cosmological integration", 0);
      H5::Group cosmo = f.createGroup("Cosmology");
      attr_int32(cosmo, "Cosmological run", 0);
      f.createGroup("HydroScheme");
      f.createGroup("SubgridScheme");
    }
    {
      // The explicit connectivity of the XDMF sidecar's point set (harness/xdmf.hpp): 0..N-1.
      H5::Group x = f.createGroup("Xdmf");
      std::vector<std::uint64_t> vertices(N);
      for (std::size_t i = 0; i < N; ++i) vertices[i] = i;
      const hsize_t dims[2] = {N, 1};
      H5::DataSpace sp(2, dims);
      auto ds = x.createDataSet("Vertices", H5::PredType::STD_U64LE, sp);
      if (N > 0) ds.write(vertices.data(), H5::PredType::NATIVE_UINT64);
    }
    write_hdf5_image(image, path);
  } catch (const H5::Exception& e) {
    throw IoError("cannot write snapshot " + path + ": " + e.getDetailMsg());
  }
}

SnapshotHeader read_snapshot_header(const std::string& path) { return Reader(path).header(); }

Snapshot read_snapshot(const std::string& path) {
  Reader r(path);
  const SnapshotHeader hd = r.header();
  Snapshot s;
  s.time = hd.time;
  s.dim = hd.dim;
  const std::size_t N = hd.num_particles;
  auto g = r.group("PartType0");
  const auto x = r.dataset(g, "Coordinates", N, 3);
  const auto v = r.dataset(g, "Velocities", N, 3);
  s.resize(N);
  for (std::size_t i = 0; i < N; ++i)
    for (int a = 0; a < 3; ++a) {
      // a shifted file (HydrobenchOrigin): back to the scene's coordinates, unused axes 0
      s.x[i][a] = !hd.shifted ? x[3 * i + a] : a < hd.dim ? x[3 * i + a] + hd.origin[a] : 0.0;
      s.v[i][a] = v[3 * i + a];
    }
  s.mass = r.dataset(g, "Masses", N, 1);
  s.rho = r.dataset(g, "Density", N, 1);
  s.u = r.dataset(g, "InternalEnergy", N, 1);
  s.P = r.dataset(g, "Pressure", N, 1);
  s.h = r.dataset(g, "SmoothingLength", N, 1);
  s.volume = r.dataset(g, "Volume", N, 1);
  try {
    if (!g.nameExists("ParticleIDs")) throw ConfigError(path, "PartType0/ParticleIDs", "dataset present");
    auto ds = g.openDataSet("ParticleIDs");
    if ((std::size_t)ds.getSpace().getSimpleExtentNpoints() != N)
      throw ConfigError(path, "PartType0/ParticleIDs", std::to_string(N) + " values (NumPart_ThisFile[0])");
    if (N > 0) ds.read(s.id.data(), H5::PredType::NATIVE_UINT64);
  } catch (const H5::Exception& e) {
    throw ConfigError(path, "PartType0/ParticleIDs", "a readable dataset (" + e.getDetailMsg() + ")");
  }
  return s;
}

json read_snapshot_parameters(const std::string& path) {
  Reader r(path);
  json out = json::object();
  if (!r.file.nameExists("Parameters")) return out;
  auto g = r.group("Parameters");
  try {
    const int n = g.getNumAttrs();
    for (int i = 0; i < n; ++i) {
      auto a = g.openAttribute((unsigned)i);
      const std::string name = a.getName();
      const auto cls = a.getTypeClass();
      const auto npts = (std::size_t)a.getSpace().getSimpleExtentNpoints();
      const bool scalar = a.getSpace().getSimpleExtentType() == H5S_SCALAR;
      if (cls == H5T_STRING) {
        std::string s;
        a.read(a.getStrType(), s);
        out[name] = unescape_ascii(s.c_str());  // trims the NUL terminator
      } else if (cls == H5T_ENUM) {
        std::int8_t b = 0;
        a.read(H5::PredType::NATIVE_INT8, &b);
        out[name] = b != 0;
      } else if (cls == H5T_INTEGER) {
        std::vector<std::int64_t> v(npts);
        a.read(H5::PredType::NATIVE_INT64, v.data());
        out[name] = scalar ? json(v.at(0)) : json(v);
      } else if (cls == H5T_FLOAT) {
        std::vector<double> v(npts);
        a.read(H5::PredType::NATIVE_DOUBLE, v.data());
        out[name] = scalar ? json(v.at(0)) : json(v);
      }
    }
    // texts too long for an attribute (attr_string)
    const hsize_t nobj = g.getNumObjs();
    for (hsize_t i = 0; i < nobj; ++i) {
      const std::string name = g.getObjnameByIdx(i);
      if (g.childObjType(name) != H5O_TYPE_DATASET) continue;
      auto ds = g.openDataSet(name);
      if (ds.getTypeClass() != H5T_STRING) continue;
      std::string s;
      ds.read(s, ds.getStrType());
      out[name] = unescape_ascii(s.c_str());
    }
  } catch (const H5::Exception& e) {
    throw ConfigError(path, "Parameters", "readable attributes (" + e.getDetailMsg() + ")");
  }
  return out;
}

}  // namespace hb
