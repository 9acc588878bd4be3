// Effects: physics beyond Euler hydro that a scene asks for by name (DESIGN.md "Effects"). The names
// and the parameters a scene carries are scene vocabulary (problems/effect_params.hpp); this file holds
// the solver side that needs no discretisation of its own (uniform gravity acts on the conserved state
// of any element: cell, Voronoi cell or particle alike) and the explicit diffusion step limit.
//
// Cost of an unlisted effect: nothing. A solver builds an effect object only when
// Scene::effect_params holds it (std::optional, filled from the scene's list only); the hydro loops
// never test for an effect. Where an effect must enter a hot loop (the passive scalar flux of a face),
// the solver instantiates a separate compile-time specialisation, so the hydro-only code path is the
// same machine code as before effects existed (tests/effects checks it bit for bit).
//
// How the particle solvers take them up (SPH, solvers/sph, as an example of the pattern):
//   1. gravity.uniform: g joins the acceleration used by the (half-)kicks (or call uniform_gravity_kick
//      on a conservative scheme's momentum and energy); an internal-energy or entropy formulation adds
//      g dt to the velocity only: the v.g work is then kinetic energy, u is untouched. Reflective walls
//      along g are held by a frozen particle layer that is neither drifted nor kicked.
//   2. scalar: a particle carries its tracer value c unchanged (Lagrangian, exact).
//   3. viscosity / conduction: pairwise Navier-Stokes terms behind the same names (SPH: Brookshaw's
//      Laplacian with Morris, Fox & Zhu 1997 and Cleary & Monaghan 1999); their dt limit joins the CFL.
//   4. the solver lists the effect in its SolverInfo::effects. The runner refuses an effect a solver
//      does not list, with a clear ConfigError, so no scene runs with an effect silently dropped.
// Each solver reports the CPU seconds of an effect as phase_seconds["effect:<name>"]; the runner
// lists every effect of the scene with its seconds ("hydro" = the rest of the solver time).
#pragma once
#include "problems/effect_params.hpp"
#include "problems/vocabulary/vec.hpp"

namespace hb {

// Explicit diffusion step limit, Delta t <= C Delta x^2 / (2 d D), D the largest diffusivity (nu, chi,
// and 4/3 nu for the compressive part of the stress): the von Neumann bound of the explicit
// forward-Euler central scheme in d dimensions is Delta t <= Delta x^2 / (2 d D); C = 0.8 leaves margin
// (as Athena++'s viscous dt, hydro/hydro_diffusion, uses a safety factor of the same size).
double diffusion_dt(const EffectParams& p, double dx, int dim, double safety = 0.8);

// Uniform gravity on one element's conserved state (per unit volume or per element alike):
//   d(rho v)/dt = rho g,  dE/dt = rho v . g   (the energy source of the work done by gravity).
// `mom` is the momentum the energy source uses (the stage's state, for second order in time).
inline void uniform_gravity_kick(double mass, const Vec3& mom_stage, const Vec3& g, int dim, double dt, double* mom_out,
                                 double& energy_out) {
  double work = 0;
  for (int d = 0; d < dim; ++d) {
    mom_out[d] += dt * mass * g[d];
    work += mom_stage[d] * g[d];
  }
  energy_out += dt * work;
}

}  // namespace hb
