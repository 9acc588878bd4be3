# Run by tests/io/xdmf_test.cpp with ParaView's pvpython: the .athdf's XDMF sidecar opened with
# ParaView's XDMF Reader (XDMF 2, which takes hyperslab attributes), printed as JSON: bounds, cell
# count, rho per cell and the cell centres, for the test to compare with the snapshot.
import json
import sys

from paraview import servermanager
from paraview.simple import XDMFReader
from vtk.numpy_interface import dataset_adapter as dsa
import numpy as np

r = XDMFReader(FileNames=[sys.argv[1]])
r.UpdatePipeline()
d = servermanager.Fetch(r)
if d.IsA("vtkMultiBlockDataSet"):
    d = d.GetBlock(0)
w = dsa.WrapDataObject(d)
centres = []
for c in range(d.GetNumberOfCells()):
    b = d.GetCell(c).GetBounds()
    centres.append([(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2])
json.dump({"cells": d.GetNumberOfCells(), "bounds": list(d.GetBounds()),
           "rho": [float(x) for x in np.asarray(w.CellData["rho"])], "centres": centres}, open(sys.argv[2], "w"))
