#!/usr/bin/python3
"""Fluctuation statistics of bleedfoil runs over a time window, from their history.csv.

usage: tools/history_stats.py RUN_DIR [RUN_DIR ...] [--from T0] [--to T1]
                              [--columns p[sensor],CL] [--base BASE_DIR] [--out PNG]

For every run and column, over T0 <= Cur_Time <= T1: the mean; the peak-to-peak and the standard
deviation about the least-squares line through the window (so a slow drift does not count as a
fluctuation); the dominant frequency (the largest peak of the Hann-windowed spectrum of that
detrended signal, excluding zero; resolution 1 / (T1 - T0)); and the range of the input u. Prints
a Markdown table. --out writes one figure with a panel per column (and u), every run in each.
--base: the statistics are of the difference run - base (the same column of BASE_DIR at the same
Cur_Time, e.g. the same start with the input left alone); BASE_DIR must have every row of the
window (times equal to 1e-9), else the error names the first missing time. The figure shows
the columns themselves.
"""
import argparse
import math
import sys

import numpy as np

from plant_step import read  # history.csv as float columns


def load(run):
    """The run's history.csv as float columns (plant_step.read), the missing file named."""
    path = f"{run}/history.csv"
    try:
        return read(path), path
    except OSError as e:
        sys.exit(f"history_stats.py: cannot read {path}: {e.strerror}")
    except IndexError:
        sys.exit(f"history_stats.py: {path} has no rows")


def column(hist, name, path):
    if name not in hist:
        sys.exit(f"history_stats.py: {path} has no column '{name}' (columns: {', '.join(hist)})")
    return hist[name]


def stats(t, y):
    line = np.polyfit(t, y, 1)
    d = y - np.polyval(line, t)
    spectrum = np.abs(np.fft.rfft(d * np.hanning(len(d))))
    freq = np.fft.rfftfreq(len(d), float(np.median(np.diff(t))))
    k = 1 + int(np.argmax(spectrum[1:])) if len(spectrum) > 1 else 0
    return y.mean(), d.max() - d.min(), d.std(), freq[k]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+")
    p.add_argument("--from", dest="t0", type=float, default=-math.inf)
    p.add_argument("--to", dest="t1", type=float, default=math.inf)
    p.add_argument("--columns", default="p[sensor],CL")
    p.add_argument("--base", help="run whose column is subtracted at the same times")
    p.add_argument("--out")
    a = p.parse_args()
    base = None
    if a.base:
        bh, bpath = load(a.base)
        base = (bh, bpath, column(bh, "Cur_Time", bpath))
    cols = [c for c in a.columns.split(",") if c]
    print(f"| run | column | window | mean | peak to peak (detrended) | std (detrended) | "
          f"dominant f | u |")
    print("|---|---|---|---|---|---|---|---|")
    loaded = []
    for run in a.runs:
        hist, path = load(run)
        t = column(hist, "Cur_Time", path)
        u = column(hist, "u", path)
        m = (t >= a.t0) & (t <= a.t1)
        if m.sum() < 8:
            sys.exit(f"history_stats.py: {path} has {int(m.sum())} rows in "
                     f"{a.t0} <= t <= {a.t1} (at least 8 needed)")
        loaded.append((run, hist, path, t, u))
        if base:
            bh, bpath, bt = base
            idx = np.searchsorted(bt, t[m] - 1e-9)
            ok = (idx < len(bt)) & (np.abs(bt[np.minimum(idx, len(bt) - 1)] - t[m]) <= 1e-9)
            if not ok.all():
                sys.exit(f"history_stats.py: {bpath} has no row at t = {t[m][~ok][0]:.6g} "
                         f"(--base needs every time of the window of {path})")
        for c in cols:
            y = column(hist, c, path)[m]
            if base:
                y = y - column(bh, c, bpath)[idx]
            mean, pp, sd, f = stats(t[m], y)
            label = f"{c} - base" if base else c
            print(f"| {run.rstrip('/').split('/')[-1]} | {label} | {t[m][0]:.2f}-{t[m][-1]:.2f} | "
                  f"{mean:.5f} | {pp:.2e} | {sd:.1e} | {f:.3f} | "
                  f"{u[m].min():.3f}-{u[m].max():.3f} |")
    if a.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(len(cols) + 1, 1, sharex=True, figsize=(9, 2.4 * (len(cols) + 1)))
        for run, hist, path, t, u in loaded:
            label = run.rstrip("/").split("/")[-1]
            for ax, c in zip(axes, cols):
                ax.plot(t, column(hist, c, path), lw=0.8, label=label)
                ax.set_ylabel(c)
            axes[-1].plot(t, u, lw=0.8, label=label)
        axes[-1].set_ylabel("u")
        axes[-1].set_xlabel("t")
        for ax in axes:
            if math.isfinite(a.t0):
                ax.axvline(a.t0, color="0.6", lw=0.5)
            if math.isfinite(a.t1):
                ax.axvline(a.t1, color="0.6", lw=0.5)
        axes[0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.out, dpi=110)
        print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
