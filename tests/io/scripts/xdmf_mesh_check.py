# Run by tests/io/xdmf_test.cpp with ParaView's pvpython: opens a Cartesian run's XDMF sidecar and its
# snapshots.xdmf series with ParaView's own XDMF 3 reader and prints what it saw as JSON; the test
# compares ParaView's cell data and cell centres with the snapshot's Density and Coordinates, cell by
# cell (so a wrong axis order fails), and the series' times with the run's output times.
import json
import sys

from paraview import servermanager
from paraview.simple import Xdmf3ReaderS
from vtk.numpy_interface import dataset_adapter as dsa
import numpy as np

sidecar, series, out = sys.argv[1], sys.argv[2], sys.argv[3]
r = Xdmf3ReaderS(FileName=[sidecar])
r.UpdatePipeline()
d = servermanager.Fetch(r)
w = dsa.WrapDataObject(d)
centres = []
for c in range(d.GetNumberOfCells()):
    b = d.GetCell(c).GetBounds()
    centres.append([(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2])
s = Xdmf3ReaderS(FileName=[series])
s.UpdatePipelineInformation()
res = {
    "class": d.GetClassName(),
    "cells": d.GetNumberOfCells(),
    "bounds": list(d.GetBounds()),
    "density": [float(x) for x in np.asarray(w.CellData["Density"])],
    "velocity_x": [float(x) for x in np.asarray(w.CellData["Velocities"])[:, 0]],
    "centres": centres,
    "times": [float(t) for t in s.TimestepValues] if hasattr(s.TimestepValues, "__len__") else [float(s.TimestepValues)],
}
with open(out, "w") as f:
    json.dump(res, f)
