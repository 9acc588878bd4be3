// Effects: viscous and conductive face fluxes, the gravity source.
// Part of the one translation unit moving_mesh.cpp, which includes it once, in its order: the rooms of
// a solver are files by role (docs/ARCHITECTURE.md), its optimiser still sees one unit.
#pragma once
#include "solvers/voronoi/moving_mesh_class.hpp"

namespace hb::voronoi {
namespace {

// The viscous and conductive flux of face f into its cell a (b receives minus it), a pure function of
// the face (identical for both cells), from the states rho, v, P and the cells' velocity gradients gv_,
// with the cells at `centroid`. Walls are free slip and adiabatic.
template <int Dim>
void Voronoi<Dim>::diffusive_flux(const Face& f, const std::vector<double>& rho_c, const std::vector<Vec3>& v,
                                  const std::vector<double>& P, const std::vector<Vec3>& centroid, Vec3& mom,
                                  double& en) const {
  const Mesh& m = mesh_;
  const double gm1 = gamma_ - 1;
  mom = Vec3{0, 0, 0};
  en = 0;
  const Image im = image_of(m, f, 0);
  if (im.reflect != 0 || im.inflow) return;  // walls: free slip, adiabatic
  const int a = f.a, b = f.b;
  const Vec3 d = im.apply(centroid[b]) - centroid[a];
  const double L = norm(d);
  if (!(L > 0)) return;
  const Vec3 dh = (1.0 / L) * d;
  double G[3][3] = {};
  for (int q = 0; q < Dim; ++q) {
    double along = 0;
    for (int p = 0; p < Dim; ++p) {
      G[p][q] = 0.5 * (gv_[q][a][p] + gv_[q][b][p]);
      along += G[p][q] * dh[p];
    }
    const double corr = (v[b][q] - v[a][q]) / L - along;
    for (int p = 0; p < Dim; ++p) G[p][q] += corr * dh[p];
  }
  const double rho = 0.5 * (rho_c[a] + rho_c[b]);
  double div = 0;
  for (int p = 0; p < Dim; ++p) div += G[p][p];
  for (int q = 0; q < Dim; ++q) {
    double t = 0;
    for (int p = 0; p < Dim; ++p) t += rho * nu_ * (G[p][q] + G[q][p] - (p == q ? 2.0 / 3.0 * div : 0.0)) * f.normal[p];
    mom[q] = f.area * t;
    en += f.area * t * 0.5 * (v[a][q] + v[b][q]);
  }
  if (chi_ > 0) en += f.area * rho * chi_ * (P[b] / (gm1 * rho_c[b]) - P[a] / (gm1 * rho_c[a])) / L;
}

template <int Dim>
void Voronoi<Dim>::diffuse(double dt) {
  const double t0 = cpu_seconds();
  gradients(nullptr, mesh_.centroid);  // of the state after the hydro step, on the current mesh
  const Mesh& m = mesh_;
  std::vector<Vec3> dp(n_, Vec3{0, 0, 0});
  std::vector<double> de(n_, 0.0);
  auto face = [&](const Face& f, Vec3& mom, double& en) { diffusive_flux(f, rho_, v_, P_, m.centroid, mom, en); };
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n_; ++i) {
    Vec3 sp{0, 0, 0};
    double se = 0;
    for (int e = m.cell_begin[i]; e < m.cell_begin[i + 1]; ++e) {
      const int code = m.cell_faces[e];
      const Face& f = m.faces[code >> 1];
      Vec3 mom;
      double en;
      face(f, mom, en);
      if (code & 1) {
        sp = sp - mom;
        se -= en;
      } else {
        sp = sp + mom;
        se += en;
      }
    }
    dp[i] = sp;
    de[i] = se;
  }
  for (int i = 0; i < n_; ++i) {
    qp_[i] = qp_[i] + dt * dp[i];
    qe_[i] += dt * de[i];
  }
  sec_diffusion_ += cpu_seconds() - t0;
  primitives_and_check();
}

// dp += weight m g, de += weight g . p, p = qp (use_p: the pass's own conserved momentum) or m v.
template <int Dim>
void Voronoi<Dim>::gravity_source(double weight, const std::vector<double>& m, const std::vector<Vec3>& v, bool use_p) {
  const double t0 = cpu_seconds();
  const Vec3 g = gravity_->g;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n_; ++i) {
    double mom[Dim];
    for (int k = 0; k < Dim; ++k) mom[k] = dp_[i][k];
    const Vec3 p = use_p ? qp_[i] : m[i] * v[i];
    double e = 0;
    uniform_gravity_kick(m[i], p, g, Dim, weight, mom, e);
    for (int k = 0; k < Dim; ++k) dp_[i][k] = mom[k];
    de_[i] += e;
  }
  sec_gravity_ += cpu_seconds() - t0;
}

}  // namespace
}  // namespace hb::voronoi
