#!/usr/bin/env python3
"""The README's "Latest results" table from a sweep directory (default reports/latest).

   scripts/readme_table.py [SWEEP_DIR]  > table.md

One row per (scene, metric, N), one column per solver configuration; a run that was not made
(budget, missing effect) or failed shows as "—" or "failed". Values are read from each run's
results.json `summary`, so the table says exactly what the report says.
"""
import json
import os
import sys

ROWS = [  # scene, metric, N, row label
    ("sod_toro1", "l1_density", 128, "sod_toro1 · L1(ρ)"),
    ("sod", "l1_density", 320, "sod (thesis, t = 5) · L1(ρ)"),
    ("gresho", "vphi_peak_retention", 64, "gresho (t = 2.5) · v_φ retention, normalised"),
    ("gresho", "vphi_peak_retention_raw", 64, "gresho (t = 2.5) · v_φ retention, raw"),
    ("gresho_g53", "l1_vphi_r05", 64, "gresho_g53 (t = 1) · L1(v_φ, r < 0.5)"),
    ("gresho_boost", "l1_vphi", 40, "gresho_boost (v_x = 3, t = 3) · L1(v_φ) (AREPO's bound 0.03)"),
    ("sedov", "density_jump", 24, "sedov 3D · density jump, normalised"),
    ("sedov", "shock_radius_rel_err", 24, "sedov 3D · shock radius error"),
    ("sedov_thesis", "density_max", 48, "sedov_thesis · peak density (the thesis, at 128³: 2.77 MFM, 2.72 SPH)"),
    ("kelvin_helmholtz", "mode_amplitude_rel_err", 96, "kelvin_helmholtz · M(1.5) vs converged 1024² reference"),
    ("blob_2d", "t_half_tau_kh", 64, "blob_2d · t_half / τ_KH"),
    ("einfeldt_123", "l1_density", 128, "einfeldt_123 · L1(ρ)"),
    ("leblanc", "shock_position_err", 450, "leblanc · shock position error (x_s ≈ 8)"),
    ("noh_2d", "postshock_density", 80, "noh_2d · post-shock ρ (exact 16)"),
    ("cold_flow", "pressure_deviation_max", 32, "cold_flow · max|P/P0 − 1|"),
    ("hydrostatic_box", "velocity_max_over_cs", 32, "hydrostatic_box (t = 5) · max|v|/c_s"),
    ("rayleigh_taylor", "mixing_layer_height", 32, "rayleigh_taylor (t = 3.6) · mixing-layer height"),
]
COLUMNS = ["cartesian", "cartesian[order=1]", "voronoi", "mfm", "mfv", "sph", "sph[formulation=tsph]", "exact"]


def cell(sweep, scene, label, n, metric):
    path = os.path.join(sweep, scene, label, f"n{n}", "results.json")
    if not os.path.exists(path):
        return "—"
    r = json.load(open(path))
    if r.get("status") != "completed":
        return r.get("status", "failed")
    v = r.get("summary", {}).get(metric)
    if v is None:
        return "—"
    return f"{v:.3g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.2e}"


def main():
    sweep = sys.argv[1] if len(sys.argv) > 1 else "reports/latest"
    print("| scene · metric | N | " + " | ".join(COLUMNS) + " |")
    print("|---|---:|" + "---:|" * len(COLUMNS))
    for scene, metric, n, name in ROWS:
        label = name.replace("|", "\\|")  # a bar inside a cell would end it
        print(f"| {label} | {n} | " + " | ".join(cell(sweep, scene, c, n, metric) for c in COLUMNS) + " |")


if __name__ == "__main__":
    main()
