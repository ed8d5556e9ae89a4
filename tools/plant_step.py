#!/usr/bin/python3
"""Plant characterisation of the bleed-channel actuator from an open-loop step run.

usage: tools/plant_step.py STEP_DIR BASE_DIR [--offset T] [--out PNG] [--no-fit]
                           [--also STEP BASE SHIFT LABEL ...]

STEP_DIR: a run of a `control.type = "schedule"` case (e.g. cases/naca4412-bleed/quick-step.toml);
BASE_DIR: the same start with the channel left open (quick-hold.toml, or the open run continued),
whose times are shifted by --offset (BASE time = STEP time + offset; 0 for quick-hold.toml, 6 for
the open run itself continued past its t_end = 6).

For every input step of the schedule (a change of the history's `u` column held afterwards) the
sensor response dy(t) = y_step(t) - y_base(t + offset) is fitted with a first-order-plus-dead-time
model  dy = dy0 + K du (1 - exp(-(t - t_s - theta) / tau))  for t > t_s + theta  (K, dy0 by linear
least squares on a grid of theta, tau). Prints a Markdown table (step, du, K, theta, tau, rms
misfit) and the authority |K| (u_max - u_min), and writes a figure.
"""
import argparse
import csv
import sys
from pathlib import Path

import numpy as np


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def segments(t, u, tol=1e-12):
    """(t_start, t_end, u_before, u_after) of every ramp-and-hold of u."""
    out = []
    i, n = 0, len(u)
    while i < n - 1:
        if abs(u[i + 1] - u[i]) > tol:
            j = i
            while j < n - 1 and abs(u[j + 1] - u[j]) > tol:
                j += 1
            k = j
            while k < n - 1 and abs(u[k + 1] - u[k]) <= tol:
                k += 1
            out.append((t[i], t[k], u[i], u[j]))
            i = k
        else:
            i += 1
    return out


def fit(t, dy, t_s, du):
    best = None
    for theta in np.arange(0.0, 3.0 + 1e-9, 0.03):
        for tau in np.geomspace(0.05, 20.0, 120):
            s = np.clip(t - t_s - theta, 0.0, None)
            g = du * (1.0 - np.exp(-s / tau))
            A = np.column_stack([np.ones_like(t), g])
            coef, *_ = np.linalg.lstsq(A, dy, rcond=None)
            r = dy - A @ coef
            e = float(np.sqrt(np.mean(r * r)))
            if best is None or e < best[0]:
                best = (e, theta, tau, coef[0], coef[1])
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("step_dir")
    ap.add_argument("base_dir")
    ap.add_argument("--offset", type=float, default=0.0)
    ap.add_argument("--out", default=None)
    ap.add_argument("--u-range", type=float, default=0.5, help="u_max - u_min (authority)")
    ap.add_argument("--also", nargs=4, action="append", default=[],
                    metavar=("STEP", "BASE", "SHIFT", "LABEL"),
                    help="overlay dy of another step/base pair in the figure, its times moved by "
                         "-SHIFT (e.g. the plugged-channel runs, whose steps come 6 units later)")
    ap.add_argument("--no-fit", action="store_true", help="draw dy without the FOPDT fits")
    ap.add_argument("--t-max", type=float, default=None, help="figure: time axis up to T")
    a = ap.parse_args()
    s = read(Path(a.step_dir) / "history.csv")
    b = read(Path(a.base_dir) / "history.csv")
    t = s["Cur_Time"]
    tb = b["Cur_Time"] - a.offset
    if t[-1] > tb[-1] + 1e-9:
        print(f"{a.base_dir}: ends at t = {tb[-1]:.3f} (shifted), the step run at {t[-1]:.3f}",
              file=sys.stderr)
        keep = t <= tb[-1] + 1e-9
        t = t[keep]
        s = {k: v[keep] for k, v in s.items()}
    y = s["p[sensor]"]
    yb = np.interp(t, tb, b["p[sensor]"])
    dy = y - yb
    segs = segments(t, s["u"])
    if not segs:
        print("no input step in the step run", file=sys.stderr)
        return 2
    print("| step | t | u | K (dp/du) | dead time theta | time constant tau | rms misfit |")
    print("|---|---|---|---|---|---|---|")
    gains = []
    fits = []
    for i, (t0, t1, u0, u1) in enumerate(segs):
        m = (t >= t0) & (t <= t1)
        e, theta, tau, dy0, K = fit(t[m], dy[m], t0, u1 - u0)
        gains.append(K)
        fits.append((t0, t1, u0, u1, theta, tau, dy0, K))
        print(f"| {i + 1} | {t0:.2f}-{t1:.2f} | {u0:g} -> {u1:g} | {K:+.4f} | {theta:.2f} | "
              f"{tau:.2f} | {e:.2e} |")
    K = float(np.median(gains))
    print(f"\nmedian gain K = {K:+.4f} per unit u; authority |K| (u_max - u_min) = "
          f"{abs(K) * a.u_range:.4f}")
    if a.out:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
        ax[0].plot(t, y, label=f"y ({Path(a.step_dir).name})")
        ax[0].plot(t, yb, "--", label=f"y ({Path(a.base_dir).name}, base)")
        ax[0].set_ylabel("sensor p")
        ax[0].legend()
        ax[1].plot(t, dy, label="dy, channel open" if a.also else "dy")
        for st, bs, shift, label in a.also:
            s2, b2 = read(Path(st) / "history.csv"), read(Path(bs) / "history.csv")
            n2 = min(len(s2["Cur_Time"]), len(b2["Cur_Time"]))
            t2 = s2["Cur_Time"][:n2] - float(shift)
            ax[1].plot(t2, s2["p[sensor]"][:n2] - np.interp(s2["Cur_Time"][:n2], b2["Cur_Time"],
                                                            b2["p[sensor]"]), label=label)
        if a.also:
            ax[1].legend()
        for t0, t1, u0, u1, theta, tau, dy0, Kf in ([] if a.no_fit else fits):
            tt = np.linspace(t0, t1, 200)
            ax[1].plot(tt, dy0 + Kf * (u1 - u0) * (1 - np.exp(-np.clip(tt - t0 - theta, 0, None) / tau)),
                       "k:", lw=1)
        ax[1].set_ylabel("dy" if a.no_fit else "dy (FOPDT fits dotted)")
        if a.t_max is not None:
            ax[2].set_xlim(t[0], a.t_max)
        ax[2].plot(t, s["u"])
        ax[2].set_ylabel("u")
        ax[2].set_xlabel("t")
        fig.tight_layout()
        fig.savefig(a.out, dpi=110)
        print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
