"""Shared by the example plots: a hydrobench run directory (hydrobench run ... --out DIR) read
with h5py and json, and the harness's exact solutions through `hydrobench reference`.

A run directory holds results.json (with the scene the run used, `scene_effective`, and every
output's time, snapshot file and metrics) and snapshot_NNN.h5 (GADGET layout: /PartType0/...)."""
import json
import os
import shutil
import subprocess

import h5py
import numpy as np


class Run:
    def __init__(self, directory):
        self.dir = directory
        with open(os.path.join(directory, "results.json")) as f:
            self.results = json.load(f)
        self.scene = self.results["scene_effective"]
        self.label = self.results.get("label", self.results.get("solver", "?"))
        self.outputs = self.results.get("outputs", [])

    def snapshot(self, index=-1):
        """The fields of output `index` (default: the last one with a snapshot) as numpy arrays."""
        with_snap = [o for o in self.outputs if "snapshot" in o]
        if not with_snap:
            raise SystemExit(f"{self.dir}: no snapshot (was the run made with --no-snapshots?)")
        o = with_snap[index]
        with h5py.File(os.path.join(self.dir, o["snapshot"]), "r") as f:
            g = f["PartType0"]
            s = {k: g[k][:] for k in g.keys()}
            s["time"] = float(f["Header"].attrs["Time"])
        return s

    def series(self, metric):
        """(times, values) of one metric over the outputs (None where it was not evaluated)."""
        t = [o["time"] for o in self.outputs]
        v = [o["metrics"].get(metric) for o in self.outputs]
        return np.array(t), np.array([np.nan if x is None else x for x in v], dtype=float)


def hydrobench():
    """The hydrobench binary: $HYDROBENCH, else build/hydrobench beside this checkout, else PATH."""
    exe = os.environ.get("HYDROBENCH")
    if exe:
        return exe
    here = os.path.join(os.path.dirname(__file__), "..", "..", "build", "hydrobench")
    return here if os.path.exists(here) else shutil.which("hydrobench") or "hydrobench"


def reference(*args):
    """Columns of `hydrobench reference ARGS` (the exact solution the metrics use) as a 2-D array."""
    out = subprocess.run([hydrobench(), "reference", *map(str, args)], check=True, capture_output=True, text=True)
    rows = [line for line in out.stdout.splitlines() if line and not line.startswith("#") and line[0] not in "xr"]
    return np.array([[float(x) for x in line.split(",")] for line in rows])
