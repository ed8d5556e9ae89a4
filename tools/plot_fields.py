#!/usr/bin/python3
"""Picture of cell fields from bleedfoil's HDF5 output, near the bleed channel by default.

usage: tools/plot_fields.py FIELDS.h5 [FIELDS.h5 ...] --out PNG [--vars Mach Pressure]
                            [--box X0 X1 Y0 Y1] [--titles T1 T2 ...]

Each FIELDS.h5 is one output of a run (flow_NNNNNN.h5 or flow_rNNNNNN_NNNNNN.h5: /geometry/xy
and /cells/<name>); its topology is the *_topology.h5 of the same series in the same directory
(the XDMF "Mixed" list: 4 = triangle, 5 = quadrilateral, then the node indices). One row per
file, one column per variable, drawn cell by cell (no interpolation) inside the box (chords).
"""
import argparse
import re
import sys
from pathlib import Path

import h5py
import numpy as np


def topology_of(path: Path) -> Path:
    m = re.match(r"(.*)_\d{6}\.h5$", path.name)
    if not m:
        raise SystemExit(f"{path}: not a field output (name_NNNNNN.h5)")
    return path.with_name(m.group(1) + "_topology.h5")


def polygons(mixed):
    out, i = [], 0
    while i < len(mixed):
        n = 3 if mixed[i] == 4 else 4
        out.append(mixed[i + 1 : i + 1 + n])
        i += 1 + n
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--vars", nargs="+", default=["Mach", "Pressure"])
    ap.add_argument("--box", nargs=4, type=float, default=[-0.03, 0.22, -0.06, 0.12])
    ap.add_argument("--titles", nargs="*", default=None)
    a = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    x0, x1, y0, y1 = a.box
    fig, axes = plt.subplots(len(a.files), len(a.vars), figsize=(5.2 * len(a.vars), 3.6 * len(a.files)),
                             squeeze=False)
    data = []
    for f in a.files:
        p = Path(f)
        with h5py.File(topology_of(p), "r") as t:
            polys = polygons(t["topology/mixed"][:])
        with h5py.File(p, "r") as h:
            xy = h["geometry/xy"][:]
            vals = {v: h[f"cells/{v}"][:] for v in a.vars}
        verts = [xy[q] for q in polys]
        inside = np.array([(v[:, 0].max() >= x0) & (v[:, 0].min() <= x1) & (v[:, 1].max() >= y0)
                           & (v[:, 1].min() <= y1) for v in verts])
        data.append(([v for v, k in zip(verts, inside) if k], {v: vals[v][inside] for v in a.vars}))
    for j, var in enumerate(a.vars):
        lo = min(float(np.min(d[1][var])) for d in data)
        hi = max(float(np.max(d[1][var])) for d in data)
        for i, (verts, vals) in enumerate(data):
            ax = axes[i][j]
            pc = PolyCollection(verts, array=vals[var], cmap="viridis", edgecolors="none")
            pc.set_clim(lo, hi)
            ax.add_collection(pc)
            ax.set_xlim(x0, x1)
            ax.set_ylim(y0, y1)
            ax.set_aspect("equal")
            title = a.titles[i] if a.titles and i < len(a.titles) else Path(a.files[i]).name
            ax.set_title(f"{var}: {title}", fontsize=9)
            fig.colorbar(pc, ax=ax, shrink=0.8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
