#!/usr/bin/python3
"""Two-way static map y(u) of the bleed-channel actuator from a staircase schedule run.

usage: tools/plant_map.py MAP_DIR [--base BASE_DIR] [--window W] [--out PNG]

MAP_DIR: a run of a `control.type = "schedule"` case whose input climbs and comes back down in
held steps (cases/naca4412-bleed/quick-map.toml: u = 0.1 ... 0.5 ... 0, each held 6 units).
For every hold (a ramp of the history's `u` column followed by constant u) the plateau is the
last W time units of the hold (default 2): its mean sensor pressure y, the standard deviation and
peak-to-peak of y about that mean (the noise floor at fixed u), and mean CL and bleed mass flow.
--base: the same start with the channel left open (quick-hold.toml run at least as long), whose
mean y over the same window is subtracted (dy), which removes the open flow's own slow drift.

Prints a Markdown table, one row per hold in time order with the branch (up / down), and for
every u met on both branches the difference down - up (hysteresis) of dy (of y without --base);
writes a figure.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from plant_step import read  # history.csv as float columns


def holds(t, u, tol=1e-12):
    """(t_hold_start, t_hold_end, u) for every stretch of constant u (after its ramp)."""
    out = []
    i, n = 0, len(u)
    while i < n:
        j = i
        while j + 1 < n and abs(u[j + 1] - u[i]) <= tol:
            j += 1
        if j > i:
            out.append((t[i], t[j], u[i]))
        i = j + 1
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("map_dir")
    ap.add_argument("--base", default=None, help="run with the channel left open (baseline)")
    ap.add_argument("--window", type=float, default=2.0, help="plateau: last W units of a hold")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    h = read(Path(a.map_dir) / "history.csv")
    for k in ("Cur_Time", "u", "p[sensor]"):
        if k not in h:
            print(f"{a.map_dir}/history.csv: no column {k}", file=sys.stderr)
            return 2
    t, u, y = h["Cur_Time"], h["u"], h["p[sensor]"]
    base = read(Path(a.base) / "history.csv") if a.base else None
    rows = []
    for t0, t1, uk in holds(t, u):
        if t1 - t0 < a.window - 1e-9:
            print(f"hold u = {uk:g} at t = {t0:.2f}-{t1:.2f} is shorter than the window "
                  f"{a.window:g}: skipped", file=sys.stderr)
            continue
        m = (t > t1 - a.window + 1e-9) & (t <= t1 + 1e-9)
        yw = y[m]
        r = dict(t0=t0, t1=t1, u=uk, y=float(np.mean(yw)), std=float(np.std(yw)),
                 pp=float(np.ptp(yw)), n=int(m.sum()))
        r["CL"] = float(np.mean(h["CL"][m])) if "CL" in h else float("nan")
        r["mdot"] = float(np.mean(h["Bleed_Mdot"][m])) if "Bleed_Mdot" in h else float("nan")
        r["dy"] = float("nan")
        if base is not None:
            tb = base["Cur_Time"]
            if tb[-1] < t1 - 1e-9:
                print(f"{a.base}: ends at t = {tb[-1]:.3f}, before the hold ending at {t1:.3f}",
                      file=sys.stderr)
            else:
                mb = (tb > t1 - a.window + 1e-9) & (tb <= t1 + 1e-9)
                r["dy"] = r["y"] - float(np.mean(base["p[sensor]"][mb]))
        rows.append(r)
    if not rows:
        print("no hold long enough in the map run", file=sys.stderr)
        return 2
    # Branch: up while u has not yet reached its largest value, down after it.
    i_top = int(np.argmax([r["u"] for r in rows]))
    for i, r in enumerate(rows):
        r["branch"] = "up" if i <= i_top else "down"
    print(f"plateaus: the last {a.window:g} units of each hold")
    print()
    print("| hold | u | branch | y (mean) | dy against the open flow | std y | peak-to-peak y | CL | "
          "bleed mdot |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['t0']:.2f}-{r['t1']:.2f} | {r['u']:.2f} | {r['branch']} | {r['y']:.5f} | "
              f"{r['dy']:+.5f} | {r['std']:.1e} | {r['pp']:.1e} | {r['CL']:.4f} | "
              f"{r['mdot']:.3e} |")
    print()
    key = "dy" if base is not None else "y"
    print(f"| u | {key} up | {key} down | down - up |")
    print("|---|---|---|---|")
    for uk in sorted({round(r["u"], 12) for r in rows}):
        up = [r for r in rows if abs(r["u"] - uk) < 1e-9 and r["branch"] == "up"]
        dn = [r for r in rows if abs(r["u"] - uk) < 1e-9 and r["branch"] == "down"]
        if up and dn and uk != rows[i_top]["u"]:
            print(f"| {uk:.2f} | {up[-1][key]:+.5f} | {dn[-1][key]:+.5f} | "
                  f"{dn[-1][key] - up[-1][key]:+.5f} |")
    print()
    print(f"noise floor at fixed u: std y {min(r['std'] for r in rows):.1e} to "
          f"{max(r['std'] for r in rows):.1e}, peak-to-peak {min(r['pp'] for r in rows):.1e} to "
          f"{max(r['pp'] for r in rows):.1e}")
    if a.out:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
        ax[0].plot(t, y, lw=0.8)
        for r in rows:
            ax[0].plot([r["t1"] - a.window, r["t1"]], [r["y"], r["y"]], "k", lw=2)
        if base is not None:
            ax[0].plot(base["Cur_Time"], base["p[sensor]"], "--", lw=0.8, label="channel open")
            ax[0].legend()
        ax[0].set_xlabel("t")
        ax[0].set_ylabel("sensor p (plateaus black)")
        ax2 = ax[0].twinx()
        ax2.plot(t, u, "C2", lw=0.8)
        ax2.set_ylabel("u", color="C2")
        for branch, mk in (("up", "o-"), ("down", "s--")):
            sel = [r for r in rows if r["branch"] == branch]
            if branch == "down":
                sel = [rows[i_top]] + sel
            us, vs = [r["u"] for r in sel], [r[key] for r in sel]
            if branch == "up" and key == "dy" and us[0] > 0:
                us, vs = [0.0] + us, [0.0] + vs  # the start: the open flow itself
            ax[1].plot(us, vs, mk, label=branch)
        ax[1].set_xlabel("u")
        ax[1].set_ylabel("plateau dy (against the open flow)" if key == "dy" else "plateau y")
        ax[1].legend()
        fig.tight_layout()
        fig.savefig(a.out, dpi=110)
        print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
