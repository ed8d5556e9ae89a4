#!/usr/bin/python3
"""Closed-loop results of bleedfoil runs: a Markdown table per controller and a comparison figure.

usage: tools/results.py RUN_DIR [RUN_DIR ...] [--out PNG] [--last T] [--figures DIR]

Reads RUN_DIR/control.csv (one row per controller sample) and RUN_DIR/case.toml (the controller
type). The requested change is dr = r - y at the first sample with a setpoint (start_time).
Figures per run:
  - settle: the time after start_time from which |r - y| <= 10 % |dr| holds to the end of the run
    ("-" when it never does, or is only met in the last sample);
  - overshoot: how far y went past r, in % of |dr|;
  - peak |e| after entering the band: the largest error after first reaching the band, in % of
    |dr| (the identification transient of PCAC);
  - steady error: mean r - y over the last T time units (default 10, or the last quarter of a
    shorter run);
  - effort: total variation sum |u_{k+1} - u_k| and the largest u;
  - input limits: whether 0 <= u <= 0.5 held at every sample.
--out writes one figure comparing all runs (y with r, e, u, lambda). --figures DIR writes the
study's Figures 4-6, one per controller, from the first run of each type:
  DIR/fig4-pi.png     PI: y with the setpoint, u, e;
  DIR/fig5-pcac.png   PCAC: y with the setpoint, e with PI's, u, the numerator coefficients
                      G_0..G_n, the denominator coefficients F_1..F_n, lambda;
  DIR/fig6-pcaci.png  PCACi: as Figure 5, with the errors of all three together in (b).
"""
import argparse
import csv
import math
import sys
import tomllib
from collections import namedtuple
from pathlib import Path

import numpy as np


Run = namedtuple("Run", "dir kind t r y u lam theta")


def load(d):
    with open(Path(d) / "control.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    col = lambda k: np.array([float(r[k]) for r in rows])
    names = [k for k in (rows[0].keys() if rows else []) if k.startswith("theta_")]
    theta = np.array([[float(r[k]) for k in names] for r in rows]) if names else np.zeros((len(rows), 0))
    kind = "?"
    case = Path(d) / "case.toml"
    if case.exists():
        with open(case, "rb") as f:
            kind = tomllib.load(f).get("control", {}).get("type", kind)
    return Run(d, kind, col("t"), col("r"), col("y"), col("u"), col("lambda"), theta)


def metrics(t, r, y, u, last):
    on = np.isfinite(r)
    i0 = int(np.argmax(on))
    t0, dr = t[i0], r[i0] - y[i0]
    e = r - y
    band = 0.1 * abs(dr)
    inside = np.abs(e) <= band
    settle = None
    for i in range(len(t) - 2, i0 - 1, -1):
        if not inside[i]:
            settle = t[i + 1] - t0 if i + 1 < len(t) - 1 else None
            break
    else:
        settle = t[i0] - t0
    first = np.argmax(inside[i0:]) + i0 if inside[i0:].any() else None
    past = np.sign(dr) * (y[i0:] - r[i0:])  # > 0 when y went beyond r
    overshoot = max(0.0, float(np.max(past))) / abs(dr) * 100
    peak = float(np.max(np.abs(e[first:]))) / abs(dr) * 100 if first is not None else math.nan
    span = min(last, 0.25 * (t[-1] - t0))
    tail = t >= t[-1] - span
    steady = float(np.mean(e[tail]))
    tv = float(np.sum(np.abs(np.diff(u[i0:]))))
    ok = bool(np.all((u >= 0.0) & (u <= 0.5)))
    return dict(t0=t0, dr=dr, settle=settle, overshoot=overshoot, peak=peak, steady=steady,
                span=span, tv=tv, umax=float(np.max(u)), ok=ok, end=t[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out")
    ap.add_argument("--last", type=float, default=10.0)
    ap.add_argument("--figures", help="directory for Figures 4-6 (one per controller)")
    a = ap.parse_args()
    data = [load(d) for d in a.runs]
    print("| run | controller | t_end | dr | settle (+-10 %) | overshoot | peak e after band | "
          "steady error (last) | sum abs du | max u | 0 <= u <= 0.5 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for d, kind, t, r, y, u, lam, _ in data:
        m = metrics(t, r, y, u, a.last)
        settle = f"{m['settle']:.2f}" if m["settle"] is not None else "-"
        print(f"| {Path(d).name} | {kind} | {m['end']:.2f} | {m['dr']:+.4f} | {settle} | "
              f"{m['overshoot']:.0f} % | {m['peak']:.0f} % | {m['steady']:+.2e} ({m['span']:.1f}) | "
              f"{m['tv']:.3f} | {m['umax']:.3f} | {'yes' if m['ok'] else 'NO'} |")
    if a.out:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(4, 1, sharex=True, figsize=(8, 9))
        for d, kind, t, r, y, u, lam, _ in data:
            (line,) = ax[0].plot(t, y, label=f"{kind} ({Path(d).name})")
            ax[0].plot(t, r, "--", color=line.get_color(), lw=0.8)
            ax[1].plot(t, r - y, color=line.get_color())
            ax[2].plot(t, u, color=line.get_color())
            ax[3].plot(t, lam, color=line.get_color())
        ax[0].set_ylabel("y (r dashed)")
        ax[0].legend(fontsize=8)
        ax[1].set_ylabel("e = r - y")
        ax[2].set_ylabel("u")
        ax[3].set_ylabel("lambda")
        ax[3].set_xlabel("t")
        fig.tight_layout()
        fig.savefig(a.out, dpi=110)
        print(f"\nwrote {a.out}")
    if a.figures:
        study_figures(data, Path(a.figures))
    return 0


def study_figures(data, out):
    """Figures 4-6 of the study, panel for panel, one per controller type (first run of each).

    Fig. 4 (PI): (a) y and r, (b) u, (c) e.  Fig. 5 (PCAC) and Fig. 6 (PCACi): (a) y and r,
    (b) e with PI's (Fig. 6: with PI's and PCAC's), (c) u, (d) numerator G_0..G_n,
    (e) denominator F_1..F_n, (f) lambda. A green line marks the start of control.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    first = {}
    for run in data:
        first.setdefault(run.kind, run)
    for number, kind in ((4, "pi"), (5, "pcac"), (6, "pcaci")):
        run = first.get(kind)
        if run is None:
            print(f"no {kind} run given: Figure {number} not written")
            continue
        d, _, t, r, y, u, lam, theta = run
        adaptive = kind != "pi"
        panels = 6 if adaptive else 3
        fig, ax = plt.subplots(panels, 1, sharex=True, figsize=(8, 1.8 * panels + 0.6))
        on = np.isfinite(r)
        t0 = t[on][0] if on.any() else t[0]
        band = 0.1 * abs(r[on][0] - y[on][0]) if on.any() else 0.0
        ax[0].plot(t, y, label="y")
        ax[0].plot(t, r, "--", color="k", lw=0.8, label="r")
        ax[0].set_ylabel("(a) sensor p")
        ax[0].legend(fontsize=8)
        ie, iu = (2, 1) if not adaptive else (1, 2)
        others = {"pi": [], "pcac": ["pi"], "pcaci": ["pi", "pcac"]}[kind]
        ax[ie].plot(t, r - y, label=kind)
        for o in others:
            if o in first:
                ax[ie].plot(first[o].t, first[o].r - first[o].y, lw=0.8, label=o)
        for b in (band, -band):
            ax[ie].axhline(b, color="0.6", lw=0.6, ls=":")
        ax[ie].set_ylabel(f"({'abc'[ie]}) e = r - y")
        ax[ie].legend(fontsize=8)
        ax[iu].plot(t, u)
        ax[iu].set_ylim(-0.02, 0.52)
        ax[iu].set_ylabel(f"({'abc'[iu]}) u")
        if adaptive:
            n = (theta.shape[1] - 1) // 2  # theta = [F_1..F_n, G_0..G_n]
            for j in range(n + 1):
                ax[3].plot(t, theta[:, n + j], lw=0.9, label=f"G_{j}")
            ax[3].set_ylabel("(d) numerator")
            ax[3].legend(fontsize=7, ncol=n + 1)
            for j in range(n):
                ax[4].plot(t, theta[:, j], lw=0.9, label=f"F_{j + 1}")
            ax[4].set_ylabel("(e) denominator")
            ax[4].legend(fontsize=7, ncol=n)
            ax[5].plot(t, lam)
            ax[5].set_ylabel("(f) lambda")
        for a_ in ax:
            a_.axvline(t0, color="tab:green", lw=0.8)
        ax[-1].set_xlabel("t")
        ax[0].set_title(f"Figure {number}: {kind} ({Path(d).name}); the +-10 % band dotted",
                        fontsize=10)
        fig.tight_layout()
        path = out / f"fig{number}-{kind}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        print(f"wrote {path}")


if __name__ == "__main__":
    sys.exit(main())
