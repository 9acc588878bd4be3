#include "harness/export_ics.hpp"

#include <H5Cpp.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "build_info.hpp"
#include "harness/args.hpp"
#include "harness/athdf_blocks.hpp"
#include "harness/atomic_file.hpp"
#include "harness/hdf5_image.hpp"
#include "harness/paths.hpp"
#include "harness/registry.hpp"
#include "harness/runner.hpp"
#include "harness/swift_kernels.hpp"
#include "problems/scene_loader.hpp"
#include "solvers/common/kernels.hpp"
#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace fs = std::filesystem;
using json = nlohmann::json;

HarnessStart harness_start(const std::string& scene_name, const std::string& tier, int n,
                           const std::vector<std::string>& sets, const std::string& solver,
                           const std::vector<std::string>& opts) {
  HarnessStart h;
  h.scene = load_scene(SceneRequest{scene_name, problems_dir(), tier, n, sets});
  h.scene.tier = tier;
  const SolverInfo& info = find_solver(solver);
  check_effects_supported(h.scene, info);
  h.solver = solver;
  h.options = SolverOptions::resolve(info.options, parse_opts(opts));
  auto s = info.make();
  s->init(h.scene, h.options);
  h.snap = s->view();
  return h;
}

namespace {

const char* kind_name(BoundaryKind k) {
  switch (k) {
    case BoundaryKind::periodic:
      return "periodic";
    case BoundaryKind::reflective:
      return "reflective";
    case BoundaryKind::outflow:
      return "outflow";
    case BoundaryKind::inflow:
      return "inflow";
  }
  return "?";
}

std::string num(double x) {
  std::ostringstream o;
  o.precision(17);
  o << x;
  return o.str();
}

// The smallest output interval, and whether every output is a multiple of it (Athena++ and a
// uniform output list take one interval).
double output_interval(const Scene& s) {
  double dt = s.outputs.empty() ? s.t_end : s.outputs[0];
  for (std::size_t k = 1; k < s.outputs.size(); ++k) dt = std::min(dt, s.outputs[k] - s.outputs[k - 1]);
  return dt > 0 ? dt : s.t_end;
}

void refuse_boundaries(const Scene& s, const std::string& code) {
  const char* axis = "xyz";
  for (int a = 0; a < s.dim; ++a)
    for (const BoundarySide* side : {&s.boundary[a].lo, &s.boundary[a].hi}) {
      const bool ok = code == "athena++" ? side->kind != BoundaryKind::inflow : side->kind == BoundaryKind::periodic;
      if (ok) continue;
      const std::string why = code == "athena++" ? "Athena++'s inflow boundary needs user code (a boundary function)"
                              : code == "swift"  ? "SWIFT has periodic or open boxes, no walls or outflow sides"
                                                 : "GIZMO has periodic or open boxes, no walls or outflow sides";
      throw ConfigError("command line", "code",
                        "a code that can express the scene's boundaries: " + why + "; scene " + s.name + " has a " +
                            kind_name(side->kind) + " boundary along " + axis[a]);
    }
}

// SWIFT fixes gamma at compile time among these (configure --with-adiabatic-index).
std::string swift_gamma(double g) {
  const std::pair<double, const char*> known[] = {
      {5.0 / 3.0, "5/3"}, {7.0 / 5.0, "7/5"}, {4.0 / 3.0, "4/3"}, {2.0, "2"}};
  for (auto& [v, name] : known)
    if (std::abs(g - v) < 1e-12) return name;
  throw ConfigError("command line", "code",
                    "a gamma SWIFT can be built with (5/3, 7/5, 4/3, 2), the scene has " + num(g));
}

void attr_doubles(H5::Group& g, const char* name, const std::vector<double>& v) {
  const hsize_t n = v.size();
  g.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n))
      .write(H5::PredType::NATIVE_DOUBLE, v.data());
}
void attr_u32(H5::Group& g, const char* name, const std::vector<std::uint32_t>& v) {
  const hsize_t n = v.size();
  g.createAttribute(name, H5::PredType::NATIVE_UINT32, H5::DataSpace(1, &n))
      .write(H5::PredType::NATIVE_UINT32, v.data());
}
void attr_scalar_double(H5::Group& g, const char* name, double v) {
  g.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
      .write(H5::PredType::NATIVE_DOUBLE, &v);
}
void attr_scalar_int(H5::Group& g, const char* name, std::int32_t v) {
  g.createAttribute(name, H5::PredType::NATIVE_INT32, H5::DataSpace(H5S_SCALAR)).write(H5::PredType::NATIVE_INT32, &v);
}
void column(H5::Group& g, const char* name, const std::vector<double>& v, hsize_t cols) {
  const hsize_t d[2] = {v.size() / cols, cols};
  g.createDataSet(name, H5::PredType::IEEE_F64LE, H5::DataSpace(cols > 1 ? 2 : 1, d))
      .write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

// SWIFT's or GADGET's particle IC file. `h_factor` turns the support radius H into the file's
// smoothing length (SWIFT: 1 / kernel_gamma; GADGET: 1).
void write_particle_ics(const std::string& path, const HarnessStart& st, bool swift, double h_factor) {
  const Scene& sc = st.scene;
  const Snapshot& s = st.snap;
  const std::size_t n = s.size();
  double largest = 0;
  for (int a = 0; a < sc.dim; ++a) largest = std::max(largest, sc.box.length(a));
  H5::Exception::dontPrint();
  try {
    Hdf5Image image;
    H5::Group root = image.file().openGroup("/");
    H5::Group h = image.file().createGroup("Header");
    if (swift) {
      std::vector<double> box(3, largest);
      for (int a = 0; a < sc.dim; ++a) box[a] = sc.box.length(a);
      attr_doubles(h, "BoxSize", box);
      attr_scalar_int(h, "Dimension", sc.dim);
    } else {
      attr_scalar_double(h, "BoxSize", largest);
    }
    const std::uint32_t lo = std::uint32_t(n & 0xffffffffu), hi = std::uint32_t(std::uint64_t(n) >> 32);
    attr_u32(h, "NumPart_ThisFile", {lo, 0, 0, 0, 0, 0});
    attr_u32(h, "NumPart_Total", {lo, 0, 0, 0, 0, 0});
    attr_u32(h, "NumPart_Total_HighWord", {hi, 0, 0, 0, 0, 0});
    attr_doubles(h, "MassTable", std::vector<double>(6, 0.0));
    attr_u32(h, "Flag_Entropy_ICs", std::vector<std::uint32_t>(6, 0));
    // GADGET's header flags and cosmology: no star formation, cooling, feedback or metals; a static box
    for (const char* k : {"Flag_Sfr", "Flag_Cooling", "Flag_Feedback", "Flag_StellarAge", "Flag_Metals"})
      attr_scalar_int(h, k, 0);
    attr_scalar_int(h, "NumFilesPerSnapshot", 1);
    attr_scalar_int(h, "Flag_DoublePrecision", 1);
    for (const char* k : {"Omega0", "OmegaLambda", "Time", "Redshift"}) attr_scalar_double(h, k, 0.0);
    attr_scalar_double(h, "HubbleParam", 1.0);
    H5::Group u = image.file().createGroup("Units");
    for (const char* k : {"Unit length in cgs (U_L)", "Unit mass in cgs (U_M)", "Unit time in cgs (U_t)",
                          "Unit current in cgs (U_I)", "Unit temperature in cgs (U_T)"})
      attr_doubles(u, k, {1.0});
    H5::Group p = image.file().createGroup("PartType0");
    std::vector<double> x(3 * n, 0.0), v(3 * n, 0.0), m(n), e(n), hs(n), rho(n), P(n), vol(n);
    for (std::size_t i = 0; i < n; ++i) {
      for (int a = 0; a < sc.dim; ++a) {
        x[3 * i + a] = s.x[i][a] - sc.box.lo[a];  // [0, L): SWIFT and GIZMO boxes start at 0
        v[3 * i + a] = s.v[i][a];
      }
      m[i] = s.mass[i];
      e[i] = s.u[i];
      hs[i] = s.h[i] * h_factor;
      rho[i] = s.rho[i];
      P[i] = s.P[i];
      vol[i] = s.volume[i];
    }
    column(p, "Coordinates", x, 3);
    column(p, "Velocities", v, 3);
    column(p, "Masses", m, 1);
    column(p, "InternalEnergy", e, 1);
    column(p, "SmoothingLength", hs, 1);
    // Not read by SWIFT or GIZMO (they compute their own): the harness's own values, so that
    // `hydrobench score` of this file gives the harness's t = 0 metrics.
    column(p, "Density", rho, 1);
    column(p, "Pressure", P, 1);
    column(p, "Volume", vol, 1);
    std::vector<std::uint64_t> ids(n);
    for (std::size_t i = 0; i < n; ++i) ids[i] = i + 1;  // GADGET codes treat ID 0 specially
    const hsize_t dn = n;
    p.createDataSet("ParticleIDs", H5::PredType::STD_U64LE, H5::DataSpace(1, &dn))
        .write(ids.data(), H5::PredType::NATIVE_UINT64);
    write_hdf5_image(image, path);
  } catch (const H5::Exception& ex) {
    throw IoError("cannot write " + path + ": " + ex.getDetailMsg());
  }
}

std::string output_list(const Scene& s) {
  std::string t = "# Time\n";
  for (double x : s.outputs) t += num(x) + "\n";
  return t;
}

// SWIFT's neighbour target: resolution_eta with N = V_d (kernel_gamma eta)^d (Dehnen & Aly 2012 §2.4
// as SWIFT defines it), set to the harness's own neighbour number.
double swift_eta(double neighbours, int dim, double kgamma) {
  const double vd = dim == 1 ? 2.0 : dim == 2 ? M_PI : 4.0 * M_PI / 3.0;
  return std::pow(neighbours / vd, 1.0 / dim) / kgamma;
}

double neighbours_of(const HarnessStart& st) {
  const double given = st.options.all().value("neighbours", 0.0);
  if (given > 0) return given;
  // the solvers' own default for the kernel (solvers/common/kernels.hpp)
  return default_neighbours(kernel_from_name(st.options.all().value("kernel", std::string("cubic"))), st.scene.dim);
}

std::string swift_scheme(const HarnessStart& st) {
  if (st.solver == "mfm") return "gizmo-mfm";
  if (st.solver == "mfv") return "gizmo-mfv";
  return st.options.all().value("formulation", std::string("psph")) == "tsph" ? "minimal" : "pressure-energy";
}

}  // namespace

void export_scene(const ExportRequest& rq, std::ostream& log) {
  ExportRequest req = rq;
  if (req.code != "swift" && req.code != "gizmo" && req.code != "athena++")
    throw ConfigError("command line", "code", "swift, gizmo or athena++, got '" + req.code + "'");
  if (req.out.empty()) throw ConfigError("command line", "out", "--out DIR, the directory to write the files into");
  const bool mesh = req.code == "athena++";
  if (req.solver.empty()) req.solver = mesh ? "cartesian" : "mfm";
  if (mesh && req.solver != "cartesian")
    throw ConfigError("command line", "solver", "cartesian for athena++ (its cell averages), got '" + req.solver + "'");
  if (!mesh && req.solver != "mfm" && req.solver != "mfv" && req.solver != "sph")
    throw ConfigError("command line", "solver", "mfm, mfv or sph for " + req.code + ", got '" + req.solver + "'");
  if (req.code == "gizmo" && req.solver == "sph")
    throw ConfigError("command line", "solver", "mfm or mfv for gizmo (its meshless methods)");
  // Everything that can be refused is refused before the solver samples the ICs or anything is written.
  {
    const Scene probe = load_scene(SceneRequest{req.scene, problems_dir(), req.tier, req.n, req.sets});
    refuse_boundaries(probe, req.code);
    for (auto& e : probe.effects)
      if (e != "hydro")
        throw ConfigError("command line", "scene",
                          "a pure hydrodynamics scene: the effect '" + e + "' of scene " + probe.name +
                              " has no counterpart in the exported files");
    if (req.code == "swift") swift_gamma(probe.gamma);
  }
  const HarnessStart st = harness_start(req.scene, req.tier, req.n, req.sets, req.solver, req.opts);
  const Scene& sc = st.scene;
  const fs::path out(req.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError("cannot create " + req.out + ": " + ec.message());
  const std::string kernel = st.options.all().value("kernel", std::string("cubic"));
  double largest = 0, smallest = 1e300;
  for (int a = 0; a < sc.dim; ++a) {
    largest = std::max(largest, sc.box.length(a));
    smallest = std::min(smallest, sc.box.length(a));
  }
  const double dt_out = output_interval(sc);
  // Outputs every dt_out from 0 (SWIFT's time_first / delta_time, which also writes t = 0); SWIFT's
  // output list wants two entries or more, all after the start, and writes no t = 0 snapshot.
  bool uniform = true;
  for (double t : sc.outputs) uniform = uniform && std::abs(t / dt_out - std::round(t / dt_out)) < 1e-9;
  std::vector<std::string> files;
  std::string configure;
  if (req.code == "swift") {
    const double kg = swift_kernel_gamma(kernel, sc.dim);
    write_particle_ics((out / "ics.hdf5").string(), st, true, 1.0 / kg);
    configure = "./configure --with-hydro=" + swift_scheme(st) +
                " --with-riemann-solver=hllc --with-kernel=" + swift_kernel_name(kernel) +
                " --with-hydro-dimension=" + std::to_string(sc.dim) +
                " --with-adiabatic-index=" + swift_gamma(sc.gamma) + " --disable-mpi";
    const int top = std::max(12, int(std::ceil(3.0 * largest / smallest)) + 1);
    std::ostringstream y;
    y << "# hydrobench export " << sc.name << " (N " << sc.n << ", tier " << sc.tier << ") for SWIFT built with:\n#   "
      << configure << "\n# Coordinates in ics.hdf5 are relative to the scene's lower corner (" << num(sc.box.lo[0])
      << ", ...); `hydrobench score` adds it back.\n"
      << "InternalUnitSystem:\n  UnitMass_in_cgs: 1\n  UnitLength_in_cgs: 1\n  UnitVelocity_in_cgs: 1\n"
      << "  UnitCurrent_in_cgs: 1\n  UnitTemp_in_cgs: 1\n"
      << "TimeIntegration:\n  time_begin: 0\n  time_end: " << num(sc.t_end) << "\n  dt_min: " << num(sc.t_end * 1e-12)
      << "\n  dt_max: " << num(dt_out) << "\n"
      << "Snapshots:\n  basename: snapshot\n"
      << (uniform ? "  time_first: 0\n  delta_time: " + num(dt_out) + "\n"
                  : "  output_list_on: 1\n  output_list: output_times.txt   # SWIFT writes no t = 0 snapshot then\n")
      << "Statistics:\n  delta_time: " << num(dt_out) << "\n"
      << "SPH:\n  resolution_eta: " << num(swift_eta(neighbours_of(st), sc.dim, kg))
      << "   # the harness's neighbour number " << neighbours_of(st)
      << "\n  CFL_condition: " << num(st.options.all().value("cfl", 0.2)) << "\n  h_max: " << num(smallest / 4) << "\n"
      << "InitialConditions:\n  file_name: ics.hdf5\n  periodic: 1\n"
      << "Scheduler:\n  max_top_level_cells: " << top << "\n";
    write_file_atomic((out / "params.yml").string(), y.str());
    write_file_atomic((out / "output_times.txt").string(), output_list(sc));
    files = {"ics.hdf5", "params.yml", "output_times.txt", "configure.txt"};
    configure += "\n# then: swift --hydro --threads=1 params.yml";
  } else if (req.code == "gizmo") {
    write_particle_ics((out / "ics.hdf5").string(), st, false, 1.0);
    std::ostringstream c;
    c << (req.solver == "mfv" ? "HYDRO_MESHLESS_FINITE_VOLUME\n" : "HYDRO_MESHLESS_FINITE_MASS\n")
      << "BOX_SPATIAL_DIMENSION=" << sc.dim << "\nBOX_PERIODIC\n";
    for (int a = 0; a < sc.dim; ++a)
      if (sc.box.length(a) != largest)
        c << "BOX_LONG_"
          << "XYZ"[a] << "=" << num(sc.box.length(a) / largest) << "\n";
    c << "EOS_GAMMA=(" << num(sc.gamma) << ")\nSELFGRAVITY_OFF\nOUTPUT_IN_DOUBLEPRECISION\n";
    if (kernel == "quintic") c << "KERNEL_FUNCTION=5\n";
    if (kernel != "cubic" && kernel != "quintic")
      throw ConfigError("command line", "opt kernel", "cubic or quintic for gizmo's export, got '" + kernel + "'");
    write_file_atomic((out / "Config.sh").string(), c.str());
    std::ostringstream p;
    p << "% hydrobench export " << sc.name << " (N " << sc.n << ", tier " << sc.tier
      << ") for GIZMO with Config.sh beside this file\n"
      << "InitCondFile ics\nOutputDir output\nICFormat 3\nSnapFormat 3\nTimeBegin 0\nTimeMax " << num(sc.t_end)
      << "\nComovingIntegrationOn 0\nBoxSize " << num(largest) << "\nOmega_Matter 0\nOmega_Lambda 0\nOmega_Baryon 0\n"
      << "HubbleParam 1\nOutputListOn 1\nOutputListFilename output_times.txt\nTimeOfFirstSnapshot 0\nTimeBetSnapshot "
      << num(dt_out) << "\nTimeBetStatistics " << num(dt_out) << "\nMaxSizeTimestep " << num(dt_out)
      << "\nMinSizeTimestep 0\nCourantFac " << num(st.options.all().value("cfl", 0.2)) << "\nDesNumNgb "
      << neighbours_of(st) << "\nMaxHsml " << num(largest) << "\nMinGasHsmlFractional 0\n"
      << "UnitLength_in_cm 1\nUnitMass_in_g 1\nUnitVelocity_in_cm_per_s 1\nUnitMagneticField_in_gauss 1\n"
      << "GravityConstantInternal 0\nInitGasTemp 0\nMinGasTemp 0\nMaxMemSize 2000\nPartAllocFactor 5\n";
    write_file_atomic((out / "params.txt").string(), p.str());
    std::string list;
    for (double t : sc.outputs) list += num(t) + "\n";
    write_file_atomic((out / "output_times.txt").string(), list);
    files = {"ics.hdf5", "params.txt", "output_times.txt", "Config.sh", "configure.txt"};
    configure = "cp Config.sh <gizmo>/ && make   # the flags: " + [&] {
      std::string s = c.str();
      for (auto& ch : s)
        if (ch == '\n') ch = ' ';
      return s;
    }() + "\n# then: mpirun -np 1 ./GIZMO params.txt";
  } else {
    const auto shape = sc.grid_shape();
    XdmfMesh m;
    for (int a = 0; a < 3; ++a) {
      m.n[a] = a < sc.dim ? shape[a] : 1;
      m.dx[a] = a < sc.dim ? sc.box.length(a) / shape[a] : sc.box.length(0) / shape[0];
      m.lo[a] = a < sc.dim ? sc.box.lo[a] : -0.5 * m.dx[a];  // one cell centred on 0, as in athinput
    }
    AthdfLayout L;
    L.cons = true;
    L.blocks = req.meshblocks;
    for (int ax = 0; ax < 3; ++ax)
      if (L.blocks[ax] < 1 || m.n[ax] % L.blocks[ax])
        throw ConfigError(
            "command line", "meshblocks",
            "meshblocks per axis that divide the mesh's " + std::to_string(m.n[ax]) + " cells along " + "xyz"[ax]);
    L.gamma = sc.gamma;
    write_athdf_blocks((out / "ics.athdf").string(), st.snap, m, 0, L);
    configure = "python3 configure.py --prob=from_array --coord=cartesian --eos=adiabatic --flux=hllc -hdf5 -h5double";
    const char* bc[4] = {"periodic", "reflecting", "outflow", "user"};
    std::ostringstream a;
    a << "<comment>\nproblem = hydrobench export " << sc.name << " (N " << sc.n << ", tier " << sc.tier
      << ")\nconfigure = " << configure << "\n\n<job>\nproblem_id = " << sc.name
      << "\n\n<output1>\nfile_type = hdf5\nvariable = prim\ndata_format = double\nghost_zones = false\ndt = "
      << num(dt_out) << "\n\n<time>\ncfl_number = " << num(st.options.all().value("cfl", 0.4))
      << "\nnlim = -1\ntlim = " << num(sc.t_end) << "\nintegrator = vl2\nxorder = 2\nncycle_out = 100\n\n<mesh>\n";
    for (int ax = 0; ax < 3; ++ax) {
      const int k = ax + 1;
      const double lo = ax < sc.dim ? sc.box.lo[ax] : -0.5 * m.dx[ax];
      const double hi = ax < sc.dim ? sc.box.hi[ax] : 0.5 * m.dx[ax];
      a << "nx" << k << " = " << m.n[ax] << "\nx" << k << "min = " << num(lo) << "\nx" << k << "max = " << num(hi)
        << "\nix" << k << "_bc = " << (ax < sc.dim ? bc[int(sc.boundary[ax].lo.kind)] : "periodic") << "\nox" << k
        << "_bc = " << (ax < sc.dim ? bc[int(sc.boundary[ax].hi.kind)] : "periodic") << "\n";
    }
    a << "\n<meshblock>\nnx1 = " << m.n[0] / L.blocks[0] << "\nnx2 = " << m.n[1] / L.blocks[1]
      << "\nnx3 = " << m.n[2] / L.blocks[2] << "\n\n<hydro>\ngamma = " << num(sc.gamma)
      << "\n\n<problem>\ninput_filename = ics.athdf\ndataset_cons = cons\nindex_dens = 0\n"
      << "index_etot = 1\nindex_mom1 = 2\nindex_mom2 = 3\nindex_mom3 = 4\n"
      << "dataset_b1 = none   # read only with MHD, but required\ndataset_b2 = none\ndataset_b3 = none\n";
    write_file_atomic((out / ("athinput." + sc.name)).string(), a.str());
    files = {"ics.athdf", "athinput." + sc.name, "configure.txt"};
    configure += "\n# then: athena -i athinput." + sc.name;
  }
  write_file_atomic((out / "configure.txt").string(), configure + "\n");
  json meta = {{"schema", "hydrobench.export/1"},
               {"scene", sc.name},
               {"tier", sc.tier},
               {"n", sc.n},
               {"sets", req.sets},
               {"code", req.code},
               {"solver", st.solver},
               {"options", st.options.all()},
               {"elements", st.snap.size()},
               {"dimension", sc.dim},
               {"gamma", sc.gamma},
               {"t_end", sc.t_end},
               {"outputs", sc.outputs},
               {"coordinate_shift",
                mesh ? std::vector<double>{0, 0, 0} : std::vector<double>{-sc.box.lo[0], -sc.box.lo[1], -sc.box.lo[2]}},
               {"configure", configure},
               {"files", files},
               {"meshblocks", mesh ? json(req.meshblocks) : json(nullptr)},
               {"hydrobench", {{"version", build::version}, {"git_commit", build::git_commit}}}};
  write_file_atomic((out / "export.json").string(), meta.dump(1) + "\n");
  log << "exported " << sc.name << " (N " << sc.n << ", " << st.snap.size() << " elements, as " << st.solver
      << " starts) for " << req.code << " into " << req.out << ":";
  for (auto& f : files) log << " " << f;
  log << " export.json\nconfigure: " << configure << "\n";
}

int export_cli(const std::vector<std::string>& a) {
  using K = FlagSpec::Kind;
  const Args args(a,
                  {{"--code"},
                   {"--n"},
                   {"--tier"},
                   {"--set", K::repeated},
                   {"--solver"},
                   {"--opt", K::repeated},
                   {"--meshblocks"},
                   {"--out"}},
                  1, "see hydrobench export --help");
  if (args.positionals().empty())
    throw ConfigError("command line", "scene", "a scene name or file (hydrobench list scenes)");
  ExportRequest r;
  r.scene = args.positionals()[0];
  r.code = args.get("--code").value_or("");
  if (r.code.empty()) throw ConfigError("command line", "code", "--code swift, gizmo or athena++");
  if (auto v = args.get("--n")) r.n = int(parse_count("n", *v, 1, 1 << 20));
  if (auto v = args.get("--tier")) r.tier = *v;
  r.sets = args.all("--set");
  r.solver = args.get("--solver").value_or("");
  r.opts = args.all("--opt");
  r.out = args.get("--out").value_or("");
  if (auto v = args.get("--meshblocks")) {
    std::stringstream ss(*v);
    std::string item;
    for (int ax = 0; ax < 3 && std::getline(ss, item, ','); ++ax)
      r.meshblocks[ax] = int(parse_count("meshblocks", item, 1, 1 << 16));
    if (r.code != "athena++") throw ConfigError("command line", "meshblocks", "only with --code athena++");
  }
  export_scene(r, std::cout);
  return 0;
}

}  // namespace hb
