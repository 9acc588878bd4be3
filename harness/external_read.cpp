#include "harness/external_read.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numeric>

#include "harness/swift_kernels.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

struct File {
  std::string path;
  H5::H5File f;

  explicit File(const std::string& p) : path(p) {
    H5::Exception::dontPrint();
    if (!std::filesystem::is_regular_file(p)) throw ConfigError(p, "", "an existing snapshot file (file not found)");
    try {
      f = H5::H5File(p, H5F_ACC_RDONLY);
    } catch (const H5::Exception& e) {
      throw ConfigError(p, "", "a readable HDF5 file, complete (" + e.getDetailMsg() + ")");
    }
  }

  bool has_group(const std::string& g) { return f.nameExists(g); }
  bool has_attr(const std::string& g, const std::string& a) {
    if (g == "/") return f.attrExists(a);
    return has_group(g) && f.openGroup(g).attrExists(a);
  }
  H5::Attribute attribute(const std::string& g, const std::string& a) {
    return g == "/" ? f.openAttribute(a) : f.openGroup(g).openAttribute(a);
  }
  std::string key(const std::string& g, const std::string& a) { return g == "/" ? a : g + "/" + a; }

  std::vector<double> numbers(const std::string& g, const std::string& a) {
    try {
      if (!has_attr(g, a)) throw ConfigError(path, key(g, a), "attribute present");
      H5::Attribute at = attribute(g, a);
      std::vector<double> v(std::size_t(at.getSpace().getSimpleExtentNpoints()));
      at.read(H5::PredType::NATIVE_DOUBLE, v.data());
      return v;
    } catch (const H5::Exception& e) {
      throw ConfigError(path, key(g, a), "a numeric attribute (" + e.getDetailMsg() + ")");
    }
  }
  double number(const std::string& g, const std::string& a) {
    const auto v = numbers(g, a);
    if (v.empty()) throw ConfigError(path, key(g, a), "a value");
    return v[0];
  }
  // Fixed- or variable-length strings, one or an array.
  std::vector<std::string> strings(const std::string& g, const std::string& a) {
    try {
      if (!has_attr(g, a)) throw ConfigError(path, key(g, a), "attribute present");
      H5::Attribute at = attribute(g, a);
      H5::StrType t = at.getStrType();
      const std::size_t n = std::size_t(std::max<hssize_t>(1, at.getSpace().getSimpleExtentNpoints()));
      std::vector<std::string> out;
      if (t.isVariableStr()) {
        std::vector<char*> p(n, nullptr);
        at.read(t, p.data());
        for (auto* s : p) out.emplace_back(s ? s : "");
      } else {
        const std::size_t len = t.getSize();
        std::string buf(len * n, '\0');
        at.read(t, buf.data());
        for (std::size_t k = 0; k < n; ++k) {
          std::string s = buf.substr(k * len, len);
          out.push_back(s.substr(0, s.find('\0')));
        }
      }
      return out;
    } catch (const H5::Exception& e) {
      throw ConfigError(path, key(g, a), "a string attribute (" + e.getDetailMsg() + ")");
    }
  }

  // A dataset as doubles (HDF5 converts float32); dims returned.
  std::vector<double> dataset(const std::string& name, std::vector<hsize_t>* dims, std::string* precision = nullptr) {
    try {
      if (!f.nameExists(name)) throw ConfigError(path, name, "dataset present");
      H5::DataSet ds = f.openDataSet(name);
      H5::DataSpace sp = ds.getSpace();
      std::vector<hsize_t> d(std::size_t(sp.getSimpleExtentNdims()));
      sp.getSimpleExtentDims(d.data());
      std::size_t n = 1;
      for (auto x : d) n *= x;
      std::vector<double> v(n);
      if (n) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
      if (dims) *dims = d;
      if (precision) *precision = ds.getDataType().getSize() == 4 ? "float" : "double";
      return v;
    } catch (const H5::Exception& e) {
      throw ConfigError(path, name, "a readable numeric dataset (" + e.getDetailMsg() + ")");
    }
  }
  std::vector<double> column(const std::string& name, std::size_t n, std::size_t cols,
                             std::string* precision = nullptr) {
    std::vector<hsize_t> d;
    auto v = dataset(name, &d, precision);
    const std::size_t c = d.size() == 2 ? std::size_t(d[1]) : 1;
    if (d.empty() || d[0] != n || c != cols || d.size() > 2)
      throw ConfigError(path, name,
                        std::to_string(n) + " x " + std::to_string(cols) + " values (one per particle), found " +
                            (d.empty() ? std::string("none") : std::to_string(d[0]) + " x " + std::to_string(c)));
    return v;
  }
  // The first of `names` present under PartType0 (SWIFT's plural or GADGET's singular).
  std::string field(std::initializer_list<const char*> names, bool required = true) {
    for (const char* n : names)
      if (f.nameExists("PartType0/" + std::string(n))) return "PartType0/" + std::string(n);
    if (!required) return "";
    std::string all;
    for (const char* n : names) all += (all.empty() ? "" : " or ") + std::string(n);
    throw ConfigError(path, "PartType0/" + std::string(*names.begin()), "dataset present (" + all + ")");
  }
};

void check_dim(const ExternalSnapshot& e, const Scene& scene, const std::string& key) {
  if (e.file_dim != 0 && e.file_dim != scene.dim)
    throw ConfigError(
        e.path, key,
        "dimension " + std::to_string(scene.dim) + " (scene " + scene.name + "), found " + std::to_string(e.file_dim));
}

void check_side(const std::string& path, const std::string& key, double file, double scene, const std::string& what) {
  if (std::abs(file - scene) > 1e-6 * std::max(std::abs(scene), 1e-300))
    throw ConfigError(path, key,
                      what + " " + std::to_string(scene) + " (the scene's box), found " + std::to_string(file));
}

// The particle fields of one file, appended to what earlier parts gave.
struct Columns {
  std::vector<double> x, v, m, rho, u, h, P, vol;
  std::vector<std::uint64_t> id;
  std::string rho_name;
};

void read_columns(File& F, std::size_t n, Columns& c, std::string* precision) {
  auto append = [](std::vector<double>& to, std::vector<double> from) {
    to.insert(to.end(), from.begin(), from.end());
  };
  append(c.x, F.column(F.field({"Coordinates"}), n, 3));
  append(c.v, F.column(F.field({"Velocities"}), n, 3));
  append(c.m, F.column(F.field({"Masses"}), n, 1));
  c.rho_name = F.field({"Densities", "Density"});
  append(c.rho, F.column(c.rho_name, n, 1, precision));
  append(c.u, F.column(F.field({"InternalEnergies", "InternalEnergy"}), n, 1));
  append(c.h, F.column(F.field({"SmoothingLengths", "SmoothingLength"}), n, 1));
  // Pressure and volume are optional, but all parts or none: a mix would misalign the columns.
  const std::string p_name = F.field({"Pressures", "Pressure"}, false);
  if (!p_name.empty() && c.P.size() == c.m.size() - n) append(c.P, F.column(p_name, n, 1));
  if (c.P.size() != c.m.size()) c.P.clear();
  const std::string vol_name = F.field({"Volumes", "Volume"}, false);
  if (!vol_name.empty() && c.vol.size() == c.m.size() - n) append(c.vol, F.column(vol_name, n, 1));
  if (c.vol.size() != c.m.size()) c.vol.clear();
  // IDs as integers: uint64 does not survive a trip through double above 2^53.
  const std::string id_name = F.field({"ParticleIDs"});
  H5::DataSet ds = F.f.openDataSet(id_name);
  if (std::size_t(ds.getSpace().getSimpleExtentNpoints()) != n)
    throw ConfigError(F.path, id_name, std::to_string(n) + " values (one per particle)");
  std::vector<std::uint64_t> raw(n);
  if (n) ds.read(raw.data(), H5::PredType::NATIVE_UINT64);
  c.id.insert(c.id.end(), raw.begin(), raw.end());
}

ExternalSnapshot read_particles(File& F, const Scene& scene) {
  ExternalSnapshot e;
  e.path = F.path;
  const bool ours = F.has_attr("Header", "HydrobenchDimension");
  const bool swift = !ours && (F.has_attr("Header", "Dimension") ||
                               (F.has_attr("Header", "Code") && F.strings("Header", "Code")[0] == "SWIFT"));
  e.format = ours ? "hydrobench" : swift ? "swift" : "gadget";
  e.snap.time = F.has_attr("Header", "Time") ? F.number("Header", "Time") : 0.0;
  if (!F.has_attr("Header", "Time") && e.format != "swift")
    throw ConfigError(F.path, "Header/Time", "attribute present (the snapshot's time)");
  const auto nt = F.numbers("Header", "NumPart_ThisFile");
  if (nt.empty() || nt[0] < 0) throw ConfigError(F.path, "Header/NumPart_ThisFile", "gas particles in entry 0");
  std::size_t n = std::size_t(nt[0]);
  e.file_dim = ours                                         ? int(F.number("Header", "HydrobenchDimension"))
               : swift && F.has_attr("Header", "Dimension") ? int(F.number("Header", "Dimension"))
                                                            : 0;
  check_dim(e, scene, ours ? "Header/HydrobenchDimension" : "Header/Dimension");
  const auto box = F.numbers("Header", "BoxSize");
  if (box.size() == 1) {
    e.box = {box[0], box[0], box[0]};
    e.box_is_largest_side = !swift && !ours;
  } else if (box.size() == 3) {
    e.box = {box[0], box[1], box[2]};
  } else {
    throw ConfigError(F.path, "Header/BoxSize", "one value or three");
  }
  double largest = 0;
  for (int a = 0; a < scene.dim; ++a) largest = std::max(largest, scene.box.length(a));
  if (e.box_is_largest_side || (box.size() == 1 && scene.dim > 1)) {
    check_side(F.path, "Header/BoxSize", box[0], largest, "the largest side");
  } else {
    for (int a = 0; a < scene.dim; ++a) check_side(F.path, "Header/BoxSize", e.box[a], scene.box.length(a), "side");
  }
  if (F.has_attr("RuntimePars", "PeriodicBoundariesOn"))
    e.periodic = F.number("RuntimePars", "PeriodicBoundariesOn") != 0;
  // SWIFT stores every parameter as a string ("1").
  if (F.has_attr("Parameters", "InitialConditions:periodic")) {
    H5::Attribute at = F.attribute("Parameters", "InitialConditions:periodic");
    const std::string v = at.getTypeClass() == H5T_STRING
                              ? F.strings("Parameters", "InitialConditions:periodic")[0]
                              : std::to_string(F.number("Parameters", "InitialConditions:periodic"));
    e.periodic = std::atof(v.c_str()) != 0;
  }
  if (e.periodic == 0 && scene.all_periodic())
    throw ConfigError(F.path, "Parameters/InitialConditions:periodic", "a periodic box (scene " + scene.name + ")");

  Vec3 origin = scene.box.lo;
  if (ours && F.has_attr("Header", "HydrobenchOrigin")) {
    const auto o = F.numbers("Header", "HydrobenchOrigin");
    if (o.size() == 3) origin = {o[0], o[1], o[2]};
  }
  // A snapshot split over several files (GADGET / GIZMO with MPI: NAME.0.hdf5, NAME.1.hdf5, ...): every
  // part is read, in order, and the parts must add up to NumPart_Total.
  const int nfiles = F.has_attr("Header", "NumFilesPerSnapshot") ? int(F.number("Header", "NumFilesPerSnapshot")) : 1;
  std::uint64_t total = n;
  if (F.has_attr("Header", "NumPart_Total")) {
    total = std::uint64_t(F.numbers("Header", "NumPart_Total")[0]);
    if (F.has_attr("Header", "NumPart_Total_HighWord"))
      total += std::uint64_t(F.numbers("Header", "NumPart_Total_HighWord")[0]) << 32;
  }
  std::vector<std::string> parts = {F.path};
  if (nfiles > 1) {
    const std::string tail = ".0.hdf5";
    if (nfiles > 4096 || F.path.size() < tail.size() || F.path.compare(F.path.size() - tail.size(), tail.size(), tail))
      throw ConfigError(F.path, "Header/NumFilesPerSnapshot",
                        "a file NAME.0.hdf5, the first of the " + std::to_string(nfiles) + " parts of the snapshot");
    const std::string stem = F.path.substr(0, F.path.size() - tail.size());
    for (int k = 1; k < nfiles; ++k) parts.push_back(stem + "." + std::to_string(k) + ".hdf5");
  }
  Columns c;
  read_columns(F, n, c, &e.precision);
  for (std::size_t k = 1; k < parts.size(); ++k) {
    File part(parts[k]);
    const auto pn = part.numbers("Header", "NumPart_ThisFile");
    if (pn.empty() || pn[0] < 0) throw ConfigError(part.path, "Header/NumPart_ThisFile", "gas particles in entry 0");
    read_columns(part, std::size_t(pn[0]), c, nullptr);
  }
  if (c.id.size() != total)
    throw ConfigError(F.path, "Header/NumPart_Total",
                      std::to_string(total) + " particles in the snapshot's " + std::to_string(parts.size()) +
                          " file(s), found " + std::to_string(c.id.size()));
  n = c.id.size();
  e.files = int(parts.size());
  const auto &x = c.x, &v = c.v, &m = c.m, &rho = c.rho, &u = c.u, &h = c.h, &P = c.P, &vol = c.vol;
  const std::string rho_name = c.rho_name;
  e.snap.id = c.id;
  // SWIFT's h is its kernel's h; the metrics' (and GADGET's) is the support radius H.
  double h_to_support = 1;
  if (swift) {
    h_to_support = F.has_attr("HydroScheme", "Kernel gamma") ? F.number("HydroScheme", "Kernel gamma")
                                                             : swift_kernel_gamma("cubic", scene.dim);
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return e.snap.id[a] < e.snap.id[b]; });
  Snapshot& s = e.snap;
  s.dim = scene.dim;
  const std::vector<std::uint64_t> id = s.id;
  s.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    for (int a = 0; a < 3; ++a) {
      s.x[k][a] = a < scene.dim ? x[3 * i + a] + origin[a] : 0.0;
      s.v[k][a] = a < scene.dim ? v[3 * i + a] : 0.0;
    }
    s.mass[k] = m[i];
    s.rho[k] = rho[i];
    s.u[k] = u[i];
    s.P[k] = P.empty() ? (scene.gamma - 1) * rho[i] * u[i] : P[i];
    s.volume[k] = vol.empty() ? m[i] / rho[i] : vol[i];
    s.h[k] = h[i] * h_to_support;
    s.id[k] = id[i];
    if (!(rho[i] > 0) || !std::isfinite(rho[i]) || !std::isfinite(u[i]))
      throw ConfigError(F.path, rho_name,
                        "positive densities and finite energies (particle id " + std::to_string(id[i]) + ")");
    bool finite = m[i] > 0 && std::isfinite(m[i]) && std::isfinite(s.h[k]) && std::isfinite(s.P[k]);
    for (int a = 0; a < 3; ++a) finite = finite && std::isfinite(s.x[k][a]) && std::isfinite(s.v[k][a]);
    if (!finite)
      throw ConfigError(F.path, "PartType0",
                        "finite coordinates, velocities, smoothing lengths and pressures and positive masses "
                        "(particle id " +
                            std::to_string(id[i]) + ")");
  }
  return e;
}

// Athena++'s uniform mesh: every meshblock's active cells into one array, x fastest.
ExternalSnapshot read_athdf(File& F, const Scene& scene) {
  ExternalSnapshot e;
  e.path = F.path;
  e.format = "athena++";
  e.snap.time = F.number("/", "Time");
  const auto root = F.numbers("/", "RootGridSize");
  const auto mb = F.numbers("/", "MeshBlockSize");
  if (root.size() != 3 || mb.size() != 3) throw ConfigError(F.path, "RootGridSize", "three sizes (and MeshBlockSize)");
  int nroot[3], nmb[3];
  for (int a = 0; a < 3; ++a) {
    if (!(root[a] >= 1 && root[a] <= 1 << 20 && mb[a] >= 1 && mb[a] <= 1 << 20))
      throw ConfigError(F.path, root[a] >= 1 ? "MeshBlockSize" : "RootGridSize", "positive cell counts");
    nroot[a] = int(root[a]), nmb[a] = int(mb[a]);
  }
  e.file_dim = 1 + (nroot[1] > 1) + (nroot[2] > 1);
  check_dim(e, scene, "RootGridSize");
  const char* rg[3] = {"RootGridX1", "RootGridX2", "RootGridX3"};
  Vec3 lo{0, 0, 0}, dx{1, 1, 1};
  for (int a = 0; a < scene.dim; ++a) {
    const auto r = F.numbers("/", rg[a]);
    if (r.size() < 2) throw ConfigError(F.path, rg[a], "min, max, ratio");
    if (r.size() > 2 && r[2] != 1.0) throw ConfigError(F.path, rg[a], "a uniform mesh (ratio 1)");
    check_side(F.path, rg[a], r[0], scene.box.lo[a], "lower edge");
    check_side(F.path, rg[a], r[1], scene.box.hi[a], "upper edge");
    lo[a] = r[0];
    e.box[a] = r[1] - r[0];
  }
  // The harness's own cell geometry (solvers/cartesian): dx = L / n, centres lo + (i + 1/2) dx.
  for (int a = 0; a < scene.dim; ++a) dx[a] = scene.box.length(a) / nroot[a];
  std::vector<hsize_t> ld;
  const auto loc = F.dataset("LogicalLocations", &ld);
  const std::size_t nb = std::size_t(F.number("/", "NumMeshBlocks"));
  if (ld.size() != 2 || ld[0] != nb || ld[1] != 3) throw ConfigError(F.path, "LogicalLocations", "NumMeshBlocks x 3");
  if (F.f.nameExists("Levels")) {
    std::vector<hsize_t> d;
    for (double l : F.dataset("Levels", &d))
      if (l != 0) throw ConfigError(F.path, "Levels", "a uniform mesh (every level 0; mesh refinement is not read)");
  }
  int nblocks[3] = {1, 1, 1};
  for (std::size_t b = 0; b < nb; ++b)
    for (int a = 0; a < 3; ++a) {
      const double l = loc[3 * b + a];
      if (!(l >= 0 && l < nroot[a]) || l != std::floor(l))
        throw ConfigError(F.path, "LogicalLocations", "block locations within the root grid");
      nblocks[a] = std::max(nblocks[a], int(l) + 1);
    }
  int active[3], ghost[3];
  for (int a = 0; a < 3; ++a) {
    if (nroot[a] % nblocks[a]) throw ConfigError(F.path, "LogicalLocations", "blocks that tile RootGridSize");
    active[a] = nroot[a] / nblocks[a];
    ghost[a] = (nmb[a] - active[a]) / 2;
    if (ghost[a] < 0 || nmb[a] != active[a] + 2 * ghost[a])
      throw ConfigError(F.path, "MeshBlockSize", "the active block size plus the same ghost zones on both sides");
  }
  e.meshblocks = int(nb);
  e.ghost_zones = ghost[0];
  {
    std::vector<char> seen(std::size_t(nblocks[0]) * nblocks[1] * nblocks[2], 0);
    for (std::size_t b = 0; b < nb && seen.size() == nb; ++b) {
      char& s = seen[(std::size_t(loc[3 * b + 2]) * nblocks[1] + std::size_t(loc[3 * b + 1])) * nblocks[0] +
                     std::size_t(loc[3 * b])];
      if (s) throw ConfigError(F.path, "LogicalLocations", "every block of the uniform mesh once (a block twice)");
      s = 1;
    }
    if (seen.size() != nb) throw ConfigError(F.path, "LogicalLocations", "every block of the uniform mesh once");
  }

  // Which dataset holds which variable: DatasetNames x NumVariables against VariableNames.
  const auto dsets = F.strings("/", "DatasetNames");
  const auto nvars = F.numbers("/", "NumVariables");
  const auto vnames = F.strings("/", "VariableNames");
  if (dsets.size() != nvars.size()) throw ConfigError(F.path, "NumVariables", "one count per DatasetNames entry");
  struct Where {
    std::string ds;
    int index = -1;
  };
  std::map<std::string, Where> where;
  std::size_t k = 0;
  for (std::size_t d = 0; d < dsets.size(); ++d)
    for (int j = 0; j < int(nvars[d]); ++j, ++k)
      if (k < vnames.size() && !where.count(vnames[k])) where[vnames[k]] = {dsets[d], j};
  const bool prim = where.count("rho") && where.count("press") && where.count("vel1");
  const bool cons = where.count("dens") && where.count("Etot") && where.count("mom1");
  if (!prim && !cons)
    throw ConfigError(F.path, "VariableNames", "rho, press, vel1..3 (prim) or dens, Etot, mom1..3 (cons)");
  e.variables = prim ? "prim" : "cons";
  std::map<std::string, std::vector<double>> data;
  std::map<std::string, std::vector<hsize_t>> dims;
  for (auto& [name, w] : where)
    if (!data.count(w.ds))
      data[w.ds] = F.dataset(w.ds, &dims[w.ds], w.ds == where.begin()->second.ds ? &e.precision : nullptr);
  for (auto& [ds, d] : dims)
    if (d.size() != 5 || d[1] != nb || int(d[2]) != nmb[2] || int(d[3]) != nmb[1] || int(d[4]) != nmb[0])
      throw ConfigError(F.path, ds, "[variable][meshblock][k][j][i] with MeshBlockSize cells per block");
  const std::size_t per_block = std::size_t(nmb[0]) * nmb[1] * nmb[2];
  auto cell = [&](const std::string& var, std::size_t b, int i, int j, int kk) -> double {
    const Where& w = where.at(var);
    const std::size_t off = (std::size_t(w.index) * nb + b) * per_block;
    return data.at(w.ds)[off + (std::size_t(kk + ghost[2]) * nmb[1] + (j + ghost[1])) * nmb[0] + (i + ghost[0])];
  };
  const std::size_t ncell = std::size_t(nroot[0]) * nroot[1] * nroot[2];
  Snapshot& s = e.snap;
  s.dim = scene.dim;
  s.resize(ncell);
  double vol = 1;
  for (int a = 0; a < scene.dim; ++a) vol *= dx[a];
  const double h = std::pow(vol, 1.0 / scene.dim);
  const double g1 = scene.gamma - 1;
  const char* vel[3] = {"vel1", "vel2", "vel3"};
  const char* mom[3] = {"mom1", "mom2", "mom3"};
  for (std::size_t b = 0; b < nb; ++b)
    for (int kk = 0; kk < active[2]; ++kk)
      for (int j = 0; j < active[1]; ++j)
        for (int i = 0; i < active[0]; ++i) {
          const int I[3] = {int(loc[3 * b]) * active[0] + i, int(loc[3 * b + 1]) * active[1] + j,
                            int(loc[3 * b + 2]) * active[2] + kk};
          const std::size_t c = (std::size_t(I[2]) * nroot[1] + I[1]) * nroot[0] + I[0];
          const double rho = cell(prim ? "rho" : "dens", b, i, j, kk);
          Vec3 v{0, 0, 0}, x{0, 0, 0};
          double ke = 0;
          for (int a = 0; a < scene.dim; ++a) {
            v[a] = prim ? cell(vel[a], b, i, j, kk) : cell(mom[a], b, i, j, kk) / rho;
            ke += 0.5 * rho * v[a] * v[a];
            x[a] = lo[a] + (I[a] + 0.5) * dx[a];
          }
          const double P = prim ? cell("press", b, i, j, kk) : g1 * (cell("Etot", b, i, j, kk) - ke);
          bool finite = std::isfinite(rho) && std::isfinite(P);
          for (int a = 0; a < scene.dim; ++a) finite = finite && std::isfinite(v[a]);
          if (!(rho > 0) || !finite)
            throw ConfigError(F.path, prim ? "prim" : "cons",
                              "positive densities, finite pressures and velocities (cell " + std::to_string(c) + ")");
          s.x[c] = x;
          s.v[c] = v;
          s.rho[c] = rho;
          s.P[c] = P;
          s.u[c] = P / (g1 * rho);
          s.volume[c] = vol;
          s.mass[c] = rho * vol;
          s.h[c] = h;
          s.id[c] = c;
        }
  return e;
}

}  // namespace

ExternalSnapshot read_external_snapshot(const std::string& path, const Scene& scene) {
  File F(path);
  if (F.has_attr("/", "RootGridSize")) return read_athdf(F, scene);
  if (F.has_group("Header") && F.has_group("PartType0")) return read_particles(F, scene);
  throw ConfigError(path, "",
                    "a SWIFT or GADGET/GIZMO snapshot (Header, PartType0) or an Athena++ .athdf (RootGridSize)");
}

}  // namespace hb
