#!/usr/bin/env python3
"""Kelvin-Helmholtz instability: a density image per output with axes and a labelled colour bar
(Kimmig 2018 Figs. 5.5-5.6), and the mode amplitude against time if the run measured it.
Usage: plot_khi.py RUN_DIR [--out khi.png]"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.interpolate import griddata

from hb_run import Run

p = argparse.ArgumentParser(description=__doc__)
p.add_argument("run")
p.add_argument("--out", default="khi.png")
a = p.parse_args()

run = Run(a.run)
snaps = [i for i, o in enumerate([o for o in run.outputs if "snapshot" in o])]
n = len(snaps)
fig, axes = plt.subplots(1, n + 1, figsize=(3.2 * (n + 1), 3.4), constrained_layout=True, squeeze=False)
lo, hi = run.scene["box"]["lo"], run.scene["box"]["hi"]
for ax, k in zip(axes[0], snaps):
    s = run.snapshot(k)
    # the nearest element's density on a pixel grid: cells and particles alike (the box is periodic
    # in x; the nearest element is looked up without the wrap, fine at the pixel scale)
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 400), np.linspace(lo[1], hi[1], 400))
    img = griddata(s["Coordinates"][:, :2], s["Density"], (gx, gy), method="nearest")
    im = ax.imshow(img, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="viridis", vmin=0.9, vmax=2.1)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"t = {s['time']:.3g}")
fig.colorbar(im, ax=axes[0][:n], label="density", shrink=0.8)
t, amp = run.series("mode_amplitude")
ax = axes[0][n]
ax.semilogy(t, amp, "ko-", ms=3)
ax.set_xlabel("time t")
ax.set_ylabel("mode amplitude")
ax.set_title(run.label)
fig.savefig(a.out, dpi=110)
print(a.out)
