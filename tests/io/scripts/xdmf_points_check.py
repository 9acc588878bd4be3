# Run by tests/io/xdmf_test.cpp with Debian's /usr/bin/python3: meshio reads a particle or
# moving-mesh run's XDMF sidecar (one unstructured grid with explicit Polyvertex topology); every
# field must equal the snapshot's HDF5 dataset read with h5py, and the topology must be 0..N-1.
import json
import sys

import h5py
import meshio
import numpy as np

sidecar, h5, out = sys.argv[1], sys.argv[2], sys.argv[3]
m = meshio.read(sidecar)
f = h5py.File(h5, "r")
g = f["PartType0"]
res = {
    "points": int(m.points.shape[0]),
    "cell_blocks": [[b.type, int(len(b.data))] for b in m.cells],
    "topology_is_identity": bool(np.array_equal(m.cells[0].data.ravel(), np.arange(m.points.shape[0]))),
    "coordinates_equal": bool(np.array_equal(m.points, g["Coordinates"][:])),
    "fields_equal": {k: bool(np.array_equal(np.asarray(m.point_data[k]), g[k][:])) for k in m.point_data},
}
with open(out, "w") as fo:
    json.dump(res, fo)
