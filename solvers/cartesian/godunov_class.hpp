// The Cartesian Godunov solver's class: its state (structure of arrays with ghost layers), settings and phase timers.
// Part of the one translation unit godunov.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/cartesian/godunov_fluxes.hpp"

namespace hb::cartesian {
namespace {

template <int Dim>
class Godunov final : public CartesianSolver {
 public:
  static constexpr int NV = Dim + 2;
  static constexpr int NG = 2;

  void init(const Scene& scene, const SolverOptions& opts) override {
    const Settings s = Settings::from(opts);
    init_cells(scene, s, build_cells(scene));
  }

  void init_cells(const Scene& scene, const Settings& s, const ElementSet& cells) override;
  double advance(double t_stop) override;
  double time() const override { return t_; }
  Snapshot view() const override;
  StepStats stats() const override;
  void save(Checkpoint& c) const override;
  void load(const Checkpoint& c) override;
  std::array<int, 3> shape() const override { return blk_.n; }
  double next_dt() const override { return dt_next_; }

 private:
  using Arrays = std::array<std::vector<double>, NV>;

  static std::array<double*, NV> ptrs(Arrays& a) {
    std::array<double*, NV> p;
    for (int v = 0; v < NV; ++v) p[v] = a[v].data();
    return p;
  }
  static std::array<const double*, NV> cptrs(const Arrays& a) {
    std::array<const double*, NV> p;
    for (int v = 0; v < NV; ++v) p[v] = a[v].data();
    return p;
  }
  // Role order of the variables for a sweep along d: rho, v_d, the other velocities, P/E.
  static std::array<int, NV> roles(int d) {
    std::array<int, NV> r;
    r[0] = 0;
    r[1] = 1 + d;
    for (int k = 0; k < Dim - 1; ++k) r[2 + k] = 1 + (d + 1 + k) % Dim;
    r[NV - 1] = NV - 1;
    return r;
  }

  std::ptrdiff_t cell_index(int i, int j, int k) const { return blk_.index(i, j, k); }
  std::int64_t interior_id(int i, int j, int k) const {
    return i + std::int64_t(blk_.n[0]) * (j + std::int64_t(blk_.n[1]) * k);
  }
  Vec3 centre(int i, int j, int k) const {
    Vec3 x{0, 0, 0};
    const int ijk[3] = {i, j, k};
    for (int d = 0; d < Dim; ++d) x[d] = lo_[d] + (ijk[d] + 0.5) * dx_[d];
    return x;
  }

  void fill_ghosts(Arrays& w);
  struct PrimitiveScan {
    double rate = 0;       // CFL rate (when asked for)
    std::int64_t bad = 0;  // cells with rho or P not positive and finite
  };
  // W = W(U) on the interior (w == nullptr: only count the bad cells).
  PrimitiveScan primitives(const Arrays& u, Arrays* w, bool rate);
  std::vector<std::ptrdiff_t> bad_cells(const Arrays& u) const;
  template <Limiter Lim, Flux F>
  void correct_faces(const Arrays& wc, const Arrays& ws, const Arrays& wlow, Arrays& u, double dt);
  void first_order_fix(Limiter lim, bool hllc_high, const Arrays& wc, const Arrays& ws, const Arrays& wlow, Arrays& u,
                       double dt);
  [[noreturn]] void report_failure(const Arrays& u, const Arrays& w) const;
  void predict_muscl_hancock(double dt);
  // Returns the number of cells the update leaves with rho or P not positive (counted in the last sweep).
  std::int64_t sweeps(const Arrays& wc, const Arrays& ws, Limiter lim, const Arrays& uin, Arrays& uout, double dt);
  template <Limiter Lim, Flux F>
  void sweep(int d, const Arrays& wc, const Arrays& ws, const Arrays& uin, Arrays& uout, double a, bool count,
             std::int64_t& bad);
  template <Limiter Lim>
  void sweep_flux(int d, const Arrays& wc, const Arrays& ws, const Arrays& uin, Arrays& uout, double a, bool count,
                  std::int64_t& bad);
  // 3D: the three sweeps fused into one pass over blocks of rows (see sweep_fused3).
  template <Limiter Lim, Flux F>
  void sweep_fused3(const Arrays& wc, const Arrays& ws, const Arrays& uin, Arrays& uout, double dt, bool count,
                    std::int64_t& bad);
  template <Limiter Lim>
  void sweep_fused3_flux(const Arrays& wc, const Arrays& ws, const Arrays& uin, Arrays& uout, double dt, bool count,
                         std::int64_t& bad);
  static constexpr int kFusedRows = 8;  // rows along y per work item of the fused 3D pass
  void step(double dt);
  void update_dt();

  Settings set_;
  double gamma_ = 5.0 / 3.0;
  GhostBlock<Dim> blk_;
  std::array<AxisBoundary, 3> bc_;
  std::array<double, 3> dx_{1, 1, 1}, lo_{0, 0, 0};
  std::size_t ntot_ = 0;
  Arrays u_, u1_, w_;  // u1_: VL2 half-step conserved state, or MUSCL-Hancock predicted primitives
  std::vector<std::vector<double>> scratch_;  // per thread: two face rows of NV fluxes
  std::size_t row_len_ = 0;
  int threads_ = 1;
  double t_ = 0, dt_next_ = 0, dt_floor_ = 0;
  std::int64_t steps_ = 0, updates_ = 0, fallbacks_ = 0, predictor_fallbacks_ = 0, first_order_fixes_ = 0;
  double sec_fluxes_ = 0, sec_primitives_ = 0, sec_boundaries_ = 0, sec_predict_ = 0, sec_fixes_ = 0;
  // Effects (effects.hpp): built only when the scene lists them; hydro-only runs never touch these.
  std::optional<GravityParams> gravity_;
  int gravity_axis_ = -1;  // the axis whose reflective walls get hydrostatic ghosts (-1: none)
  double nu_ = 0, chi_ = 0, dt_diffusion_ = 1e300;
  bool diffusion_ = false, has_viscosity_ = false, has_conduction_ = false;
  std::vector<std::vector<double>> grad_;  // viscosity: cell-centred velocity gradients
  double sec_gravity_ = 0, sec_viscosity_ = 0;
  void add_gravity(const Arrays& w, Arrays& u, double dt);
  void diffuse(double dt);
  // Passive scalar (effect "scalar"): conserved rho c at U^n (sc_) and at a stage (sc1_), the
  // concentration c of the stage's source state (c_) and, for MUSCL-Hancock, its prediction (cp_).
  // Reflective walls along gravity (per axis and side): their face flux is the wall's, mass, energy and
  // tangential momentum fluxes zero, only the pressure P* of the hydrostatic ghost Riemann problem.
  // Mirror ghosts give that by symmetry; hydrostatic ghosts are not mirror images, and their Riemann
  // problem would otherwise let mass through the wall (checked once per face row, never per cell).
  std::array<std::array<bool, 2>, 3> wall_{};
  static void wall_flux(double* const* f, int i) {
    f[0][i] = 0;
    for (int k = 2; k < NV - 1; ++k) f[k][i] = 0;
    f[NV - 1][i] = 0;
  }
  bool scalar_ = false;
  std::vector<double> sc_, sc1_, c_, cp_;
  double sec_scalar_ = 0;
  void scalar_concentration(const std::vector<double>& sc, const Arrays& w, std::vector<double>& c);
  void scalar_predict(double dt);
  void scalar_sweeps(const Arrays& wc, const Arrays& ws, const std::vector<double>& cc, const std::vector<double>& cs,
                     Limiter lim, const std::vector<double>& sin, std::vector<double>& sout, double dt);
  template <Limiter Lim, Flux F>
  void scalar_sweep(int d, const Arrays& wc, const Arrays& ws, const std::vector<double>& cc,
                    const std::vector<double>& cs, const std::vector<double>& sin, std::vector<double>& sout, double a);
  template <Limiter Lim>
  void scalar_sweep_flux(int d, const Arrays& wc, const Arrays& ws, const std::vector<double>& cc,
                         const std::vector<double>& cs, const std::vector<double>& sin, std::vector<double>& sout,
                         double a);
};

}  // namespace
}  // namespace hb::cartesian
