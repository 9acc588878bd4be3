#!/usr/bin/env python3
"""Gresho vortex: azimuthal velocity v_phi(r), binned, against the exact profile (Kimmig 2018
Fig. 5.1). Usage: plot_gresho.py RUN_DIR [--out gresho.png] [--bins 50]"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hb_run import Run, reference

p = argparse.ArgumentParser(description=__doc__)
p.add_argument("run")
p.add_argument("--out", default="gresho.png")
p.add_argument("--bins", type=int, default=50)
a = p.parse_args()

run = Run(a.run)
s = run.snapshot()
c = np.array(run.scene["initial"].get("centre", [0.5, 0.5]))
d = s["Coordinates"][:, :2] - c
v = s["Velocities"][:, :2]
r = np.hypot(d[:, 0], d[:, 1])
vphi = (d[:, 0] * v[:, 1] - d[:, 1] * v[:, 0]) / np.maximum(r, 1e-300)
edges = np.linspace(0, 0.5, a.bins + 1)
idx = np.digitize(r, edges) - 1
ok = (idx >= 0) & (idx < a.bins)
count = np.bincount(idx[ok], minlength=a.bins)
mean = np.where(count > 0, np.bincount(idx[ok], vphi[ok], a.bins) / np.maximum(count, 1), np.nan)
ex = reference("gresho", "--r", "0:0.5:501")
fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
ax.plot(r, vphi, ".", color="0.75", ms=1, label="elements")
ax.set_xlim(0, 0.5)
ax.plot(0.5 * (edges[1:] + edges[:-1]), mean, "k-", lw=1.5, label=f"{run.label}, binned")
ax.plot(ex[:, 0], ex[:, 1], "r--", lw=1, label="exact")  # columns r, v_phi, P
ax.set_xlabel("radius r")
ax.set_ylabel("azimuthal velocity v_phi")
ax.set_title(f"{run.scene['name']} at t = {s['time']:.4g}")
ax.legend(loc="upper right")
fig.savefig(a.out, dpi=120)
print(a.out)
