#!/usr/bin/env python3
"""Sedov-Taylor blast: density against radius with the Kamm & Timmes exact solution (Kimmig 2018
Fig. 5.4). Usage: plot_sedov.py RUN_DIR [--out sedov.png]"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hb_run import Run, reference

p = argparse.ArgumentParser(description=__doc__)
p.add_argument("run")
p.add_argument("--out", default="sedov.png")
a = p.parse_args()

run = Run(a.run)
s = run.snapshot()
sc = run.scene
ic = sc["initial"]
dim = sc.get("dimension", len(sc["box"]["lo"]))
c = np.array(ic.get("centre", [0.5] * dim))
r = np.linalg.norm(s["Coordinates"][:, :dim] - c[:dim], axis=1)
rmax = 0.5 * min(h - l for l, h in zip(sc["box"]["lo"], sc["box"]["hi"]))
ex = reference("sedov", "--dim", dim, "--gamma", sc["gamma"], "--energy", ic.get("energy", 1), "--rho",
               ic.get("rho", 1), "--t", s["time"], "--r", f"0:{rmax}:801")
fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
ax.plot(r, s["Density"], "k.", ms=1, label=run.label)
ax.plot(ex[:, 0], ex[:, 1], "r-", lw=1, label="exact")
ax.set_xlim(0, rmax)
ax.set_xlabel("radius r")
ax.set_ylabel("density")
ax.set_title(f"{sc['name']} at t = {s['time']:.4g}")
ax.legend(loc="upper left")
fig.savefig(a.out, dpi=120)
print(a.out)
