#!/usr/bin/env python3
"""Sod shock tube: density, velocity and pressure against x with Toro's exact solution (Kimmig 2018
Fig. 5.3). Usage: plot_sod.py RUN_DIR [--out sod.png]   (RUN_DIR: hydrobench run sod ... --out RUN_DIR)"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from hb_run import Run, reference

p = argparse.ArgumentParser(description=__doc__)
p.add_argument("run")
p.add_argument("--out", default="sod.png")
a = p.parse_args()

run = Run(a.run)
s = run.snapshot()
sc = run.scene
ic = sc["initial"]
lo, hi = sc["box"]["lo"][0], sc["box"]["hi"][0]
L, R = ic["left"], ic["right"]
ex = reference("riemann", "--gamma", sc["gamma"], "--left", f"{L['rho']},{L['v'][0]},{L['P']}", "--right",
               f"{R['rho']},{R['v'][0]},{R['P']}", "--x0", ic.get("x0", 0.5 * (lo + hi)), "--t", s["time"],
               "--x", f"{lo}:{hi}:1001")
x = s["Coordinates"][:, 0]
fig, axes = plt.subplots(1, 3, figsize=(13, 4), constrained_layout=True)
for ax, (name, col, data) in zip(axes, [("density", 1, s["Density"]), ("velocity", 2, s["Velocities"][:, 0]),
                                        ("pressure", 3, s["Pressure"])]):
    ax.plot(ex[:, 0], ex[:, col], "r-", lw=1, label="exact")
    ax.plot(x, data, "k.", ms=2, label=run.label)
    ax.set_xlabel("x")
    ax.set_ylabel(name)
axes[0].legend(loc="lower left")
fig.suptitle(f"{sc['name']} at t = {s['time']:.4g}")
fig.savefig(a.out, dpi=120)
print(a.out)
