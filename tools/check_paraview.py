"""Check that ParaView reads a run directory's XDMF field series as we mean them (issue 6).

Run with ParaView's own interpreter (headless, no display needed):
    pvpython tools/check_paraview.py RUN_DIR [RUN_DIR ...]
or through tools/check_paraview.sh, which installs Debian's paraview first when it is missing.

For every *.xmf in RUN_DIR the XDMF file is parsed independently (ElementTree) and its HDF5
datasets read with h5py; then ParaView's XDMF 3 reader (Xdmf3ReaderT) opens the file and, at every
time step of the collection, the script checks
  - the time values ParaView offers equal the <Time> values written;
  - the number of cells and points, and the cell types (the Mixed topology's triangles and
    quadrilaterals, the surface Polylines' segments), equal the file's;
  - the point coordinates equal the HDF5 geometry of that step (the mesh moves, so each output
    carries its own coordinates);
  - every cell attribute is present with its components and equals the HDF5 data bit for bit.
It also reports how many points moved between the first and the last output.
Exit status 0 when every check holds, 1 otherwise (the failures are listed).
"""

import glob
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np
from paraview import servermanager
from paraview.simple import Xdmf3ReaderT
from vtkmodules.util.numpy_support import vtk_to_numpy

# XDMF Mixed topology type codes (XdmfTopologyType) and the VTK cell types they become.
XDMF_TRIANGLE, XDMF_QUAD, XDMF_POLYLINE = 4, 5, 2
VTK_LINE, VTK_POLY_LINE, VTK_TRIANGLE, VTK_QUAD = 3, 4, 5, 9


class Failures:
    def __init__(self):
        self.items = []

    def check(self, ok, where, what):
        if not ok:
            self.items.append(f"{where}: {what}")
        return ok


def read_item(xmf_dir, item):
    """The numpy array an HDF DataItem names ("file.h5:/path")."""
    ref = item.text.strip()
    fname, path = ref.split(":", 1)
    with h5py.File(os.path.join(xmf_dir, fname), "r") as f:
        return np.asarray(f[path])


def parse(xmf):
    """The steps of a temporal collection: time, topology, geometry and attributes."""
    root = ET.parse(xmf).getroot()
    collection = root.find("Domain/Grid")
    steps = []
    for grid in collection.findall("Grid"):
        topo = grid.find("Topology")
        geom = grid.find("Geometry")
        steps.append({
            "name": grid.get("Name"),
            "time": float(grid.find("Time").get("Value")),
            "topology_type": topo.get("TopologyType"),
            "n_cells": int(topo.get("NumberOfElements")),
            "topology": topo.find("DataItem"),
            "geometry": geom.find("DataItem"),
            "attributes": [(a.get("Name"), a.get("AttributeType"), a.get("Center"), a.find("DataItem"))
                           for a in grid.findall("Attribute")],
        })
    return steps


def decode_mixed(conn):
    """Cell types of an XDMF Mixed connectivity array (type code, then its nodes)."""
    types, i = [], 0
    nodes = {XDMF_TRIANGLE: 3, XDMF_QUAD: 4}
    while i < len(conn):
        t = int(conn[i])
        if t not in nodes:
            raise ValueError(f"unexpected XDMF cell type code {t} at offset {i}")
        types.append(t)
        i += 1 + nodes[t]
    return np.array(types)


def first_block(data):
    """ParaView's XDMF 3 reader returns a dataset or a one-block multiblock."""
    if data.IsA("vtkMultiBlockDataSet"):
        it = data.NewIterator()
        it.InitTraversal()
        return it.GetCurrentDataObject()
    return data


def check_file(xmf, fails):
    where = os.path.relpath(xmf)
    xmf_dir = os.path.dirname(os.path.abspath(xmf))
    steps = parse(xmf)
    if not fails.check(len(steps) > 0, where, "no steps in the temporal collection"):
        return
    reader = Xdmf3ReaderT(FileName=[os.path.abspath(xmf)])
    reader.UpdatePipelineInformation()
    tv = reader.TimestepValues
    pv_times = [float(tv)] if isinstance(tv, (int, float)) else [float(x) for x in tv]
    if not pv_times and len(steps) == 1:  # a one-step collection offers no time values
        pv_times = [steps[0]["time"]]
    written = [s["time"] for s in steps]
    fails.check(len(pv_times) == len(written) and np.allclose(pv_times, written, rtol=1e-12, atol=0),
                where, f"ParaView offers times {pv_times}, the file has {written}")
    first_xy = last_xy = None
    n_checked_arrays = 0
    mixed_types = {}  # topology reference -> expected VTK cell types
    for s in steps:
        here = f"{where} {s['name']} (t = {s['time']:g})"
        # The reader's own output in this builtin session (servermanager.Fetch returned an empty
        # grid on its first call in ParaView 5.11, whatever the time).
        reader.UpdatePipeline(s["time"])
        data = first_block(reader.GetClientSideObject().GetOutputDataObject(0))
        if not fails.check(data is not None and data.GetNumberOfCells() == s["n_cells"], here,
                           f"ParaView has {None if data is None else data.GetNumberOfCells()} cells,"
                           f" the file {s['n_cells']}"):
            continue
        xy = read_item(xmf_dir, s["geometry"])
        pts = vtk_to_numpy(data.GetPoints().GetData()).copy()
        fails.check(pts.shape[0] == xy.shape[0], here,
                    f"ParaView has {pts.shape[0]} points, the HDF5 geometry {xy.shape[0]}")
        if pts.shape[0] == xy.shape[0]:
            fails.check(np.array_equal(pts[:, :2], xy) and not np.any(pts[:, 2]), here,
                        f"point coordinates differ from the HDF5 geometry by"
                        f" {np.max(np.abs(pts[:, :2] - xy)):.3g}")
        first_xy = xy if first_xy is None else first_xy
        last_xy = xy
        vtk_types = np.array([data.GetCellType(i) for i in range(data.GetNumberOfCells())])
        if s["topology_type"] == "Mixed":
            # The steps share one topology dataset: decode it once.
            ref = s["topology"].text.strip()
            if ref not in mixed_types:
                codes = decode_mixed(read_item(xmf_dir, s["topology"]))
                mixed_types[ref] = np.where(codes == XDMF_TRIANGLE, VTK_TRIANGLE, VTK_QUAD)
            expected = mixed_types[ref]
        else:
            # two-node Polylines: VTK_POLY_LINE cells of two points (or VTK_LINE)
            vtk_types = np.where(vtk_types == VTK_POLY_LINE, VTK_LINE, vtk_types)
            two = all(data.GetCell(i).GetNumberOfPoints() == 2 for i in range(data.GetNumberOfCells()))
            fails.check(two, here, "a Polyline cell does not have two points")
            expected = np.full(s["n_cells"], VTK_LINE)
        fails.check(np.array_equal(vtk_types, expected), here,
                    f"cell types differ: ParaView {np.bincount(vtk_types).nonzero()[0].tolist()}")
        cd = data.GetCellData()
        for name, kind, center, item in s["attributes"]:
            fails.check(center == "Cell", here, f"attribute {name} is not cell-centred")
            arr = cd.GetArray(name)
            if not fails.check(arr is not None, here, f"ParaView has no cell array {name}"):
                continue
            got = vtk_to_numpy(arr).copy()
            ref = read_item(xmf_dir, item)
            comps = 1 if ref.ndim == 1 else ref.shape[1]
            fails.check(arr.GetNumberOfComponents() == comps, here,
                        f"{name}: {arr.GetNumberOfComponents()} components, the file has {comps}"
                        f" ({kind})")
            if fails.check(got.shape == ref.shape, here, f"{name}: shape {got.shape} vs {ref.shape}"):
                fails.check(np.array_equal(got, ref), here,
                            f"{name}: values differ by {np.max(np.abs(got - ref)):.3g}")
            n_checked_arrays += 1
    moved = 0 if first_xy is None else int(np.count_nonzero(np.any(first_xy != last_xy, axis=1)))
    n_pts = 0 if first_xy is None else first_xy.shape[0]
    print(f"{where}: {len(steps)} steps, t = {written[0]:g} .. {written[-1]:g}; "
          f"{steps[-1]['n_cells']} cells ({steps[-1]['topology_type']}), {n_pts} points, "
          f"{n_checked_arrays} arrays compared; {moved} points moved between the first and the "
          f"last output")


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    fails = Failures()
    n = 0
    for run_dir in argv[1:]:
        files = sorted(glob.glob(os.path.join(run_dir, "*.xmf")))
        if not files:
            fails.items.append(f"{run_dir}: no *.xmf files")
        for xmf in files:
            check_file(xmf, fails)
            n += 1
    for f in fails.items:
        print("FAIL", f)
    print(f"{n} XDMF files checked with ParaView {servermanager.vtkSMProxyManager.GetParaViewSourceVersion()}:"
          f" {'all checks hold' if not fails.items else f'{len(fails.items)} failures'}")
    return 0 if not fails.items else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
