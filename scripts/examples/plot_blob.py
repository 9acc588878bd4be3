#!/usr/bin/env python3
"""Cloud in a wind: the surviving fraction of the cloud's mass against time in units of tau_KH
(Kimmig 2018 Fig. 5.7), from the run's outputs. Usage: plot_blob.py RUN_DIR... [--out blob.png]"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from hb_run import Run

p = argparse.ArgumentParser(description=__doc__)
p.add_argument("runs", nargs="+")
p.add_argument("--out", default="blob.png")
a = p.parse_args()

fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
for d in a.runs:
    run = Run(d)
    t, f = run.series("surviving_fraction")
    tau = run.results.get("summary", {}).get("t_half", None), run.results.get("summary", {}).get("t_half_tau_kh", None)
    scale = tau[0] / tau[1] if tau[0] and tau[1] else 1.0  # tau_KH from t_half / (t_half / tau_KH)
    ax.plot(t / scale, f, "-o", ms=3, label=run.label)
ax.axhline(0.5, color="0.6", lw=0.8)
ax.set_xlabel("time / tau_KH" if scale != 1.0 else "time t")
ax.set_ylabel("surviving cloud mass fraction")
ax.set_ylim(0, None)
ax.legend(loc="upper right")
fig.savefig(a.out, dpi=120)
print(a.out)
