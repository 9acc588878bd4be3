// The thesis figures (Kimmig 2018 Figs. 5.1-5.7), redrawn from each configuration's tier-run
// snapshots with the exact solution drawn in where one exists:
//   figures_profiles.cpp  Sod rho, P, v, P/rho^gamma vs x (5.2); Gresho v_phi(r) (5.1); Sedov rho(r) (5.3)
//   figures_images.cpp    Sedov log u slice (5.4); KHI density at 2.1/4.2/8.4 (5.5-5.6); blob slices (5.7)
//   figures_series.cpp    blob surviving fraction vs t/tau_KH; KHI mode amplitude vs t
//   figures_compare.cpp   every configuration on one set of axes against the exact solution
// Each function adds its figures (or the reasons they are missing) to a section.
#pragma once
#include "harness/report_context.hpp"

namespace hb {

void sod_figures(ReportContext& c, DocSection& s);
void gresho_figures(ReportContext& c, DocSection& s);
void sedov_profile_figures(ReportContext& c, DocSection& s);
void sedov_slice_figures(ReportContext& c, DocSection& s);
void khi_image_figures(ReportContext& c, DocSection& s);
// The KHI density of every configuration side by side, one panel grid per output time.
void khi_time_grid_figures(ReportContext& c, DocSection& s);
void blob_slice_figures(ReportContext& c, DocSection& s);
void blob_survival_figure(ReportContext& c, DocSection& s);
// Rayleigh-Taylor mixing layer and KHI mixed volume against t, per solver (effects scenes).
void effects_figures(ReportContext& c, DocSection& s);
void khi_mode_figure(ReportContext& c, DocSection& s);
// Every configuration on one set of axes (figures_compare.cpp): Sod rho(x), Gresho v_phi(r), Sedov
// rho(r) as bin means against the exact solution; the KHI mode amplitude against the reference curve.
void comparison_figures(ReportContext& c, DocSection& s);

// The scene's initial.centre, else the box's middle.
Vec3 centre_of(const Scene& s);
// Minimum-image offset x - centre along each periodic axis of the scene.
Vec3 periodic_offset(const Scene& scene, const Vec3& x, const Vec3& centre);

}  // namespace hb
