#!/usr/bin/python3
"""Laminar cylinder at Re = 100: Strouhal number, mean drag and lift amplitude of bleedfoil runs.

usage: tools/verify_cylinder.py RUN[@T] [RUN[@T] ...] [--reference RUN[@T] ...] [--periods N]
                                [--out SECTION.md]

Reads RUN/history.csv (Cur_Time, CL, CD; diameter 1 and freestream speed 1, so St = 1 / T).
The shedding period T comes from the upward zero crossings of CL - mean(CL), linearly
interpolated, averaged over the last N complete periods (default 10); crossings and the mean
count from time T of RUN@T (default: the second half of the run, which leaves out the growth of
the shedding after an impulsive start; a run started from a developed flow needs less). Over
those periods the figures are: mean CD (time average), CL amplitude (half the peak-to-peak) and
whether the shedding has saturated (amplitude of the last half of the window within 1 % of the
first half's). The verdict (exit status 0) is that every RUN is saturated and within every
tolerance; --reference runs (coarser ones, for the trend) are reported but not judged.

Reference (issue 4: St within 2 %, mean CD and CL amplitude within 5 %): Park, Kwon & Choi,
"Numerical solutions of flow past a circular cylinder at Reynolds numbers up to 160", KSME Int.
J. 12(6):1200-1205, 1998: St 0.165, CD 1.33, CL amplitude 0.33 at Re = 100; well-resolved 2D
computations lie within St 0.164-0.166, CD 1.33-1.35, CL amplitude 0.32-0.34.
"""
import argparse
import csv
import os
import sys

import numpy as np

REF = {"St": 0.165, "CD": 1.33, "CL_amp": 0.33}
TOL = {"St": 0.02, "CD": 0.05, "CL_amp": 0.05}


def analyse(spec, periods):
    run, _, settle = spec.partition("@")
    try:
        t_settle = float(settle) if settle else None
    except ValueError:
        return dict(run=run, t_end=float("nan"),
                    error=f"settle time '{settle}' of '{spec}' is not a number (RUN@T, T in "
                    "time units)")
    try:
        rows = list(csv.DictReader(open(f"{run}/history.csv")))
    except OSError as e:
        return dict(run=run, t_end=float("nan"), error=f"no history: {e.strerror} ({run}/history.csv)")
    t = np.array([float(r["Cur_Time"]) for r in rows])
    cl = np.array([float(r["CL"]) for r in rows])
    cd = np.array([float(r["CD"]) for r in rows])
    start = len(t) // 2 if t_settle is None else int(np.searchsorted(t, t_settle))
    c = cl - cl[start:].mean()
    up = [t[i] - c[i] * (t[i + 1] - t[i]) / (c[i + 1] - c[i])
          for i in range(start, len(t) - 1) if c[i] < 0.0 <= c[i + 1]]
    if len(up) < periods + 1:
        where = "in the second half of the run" if t_settle is None else f"after t = {t_settle:g}"
        return dict(run=run, t_end=t[-1], error=f"only {max(len(up) - 1, 0)} complete periods "
                    f"{where} (need {periods})")
    t0, t1 = up[-periods - 1], up[-1]
    T = (t1 - t0) / periods
    w = (t >= t0) & (t <= t1)
    mid = 0.5 * (t0 + t1)
    a1 = 0.5 * np.ptp(cl[w & (t < mid)])
    a2 = 0.5 * np.ptp(cl[w & (t >= mid)])
    dt = np.diff(t[w])
    cdw = cd[w]
    cd_mean = float(np.sum(0.5 * (cdw[1:] + cdw[:-1]) * dt) / np.sum(dt))
    return dict(run=run, t_end=t[-1], window=(t0, t1), St=1.0 / T, CD=cd_mean,
                CL_amp=0.5 * np.ptp(cl[w]), saturated=abs(a2 / a1 - 1.0) < 0.01,
                growth=a2 / a1 - 1.0, steps_per_period=T / np.median(np.diff(t)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--reference", nargs="+", default=[])
    ap.add_argument("--periods", type=int, default=10)
    ap.add_argument("--out")
    a = ap.parse_args()
    lines = ["| run | judged | t_end | window | steps/period | St | mean CD | CL amplitude | "
             "saturated |", "|---|---|---|---|---|---|---|---|---|"]
    ok = True
    for run, judged in [(r, True) for r in a.runs] + [(r, False) for r in a.reference]:
        r = analyse(run, a.periods)
        name = os.path.basename(run.partition("@")[0].rstrip("/"))
        mark = "yes" if judged else "reference"
        if "error" in r:
            lines.append(f"| {name} | {mark} | {r['t_end']:.1f} | {r['error']} | | | | | |")
            ok = ok and not judged
            continue

        def fig(k):
            e = r[k] / REF[k] - 1.0
            return f"{r[k]:.4f} ({100 * e:+.1f} %{'' if abs(e) <= TOL[k] else ', outside'})"
        within = all(abs(r[k] / REF[k] - 1.0) <= TOL[k] for k in REF)
        ok = ok and (within and r["saturated"] or not judged)
        lines.append(f"| {name} | {mark} | {r['t_end']:.1f} | {r['window'][0]:.1f}-{r['window'][1]:.1f} | "
                     f"{r['steps_per_period']:.0f} | {fig('St')} | {fig('CD')} | {fig('CL_amp')} | "
                     f"{'yes' if r['saturated'] else 'no'} ({100 * r['growth']:+.2f} %) |")
    lines.append("")
    lines.append(f"Reference (Park, Kwon & Choi 1998): St {REF['St']}, CD {REF['CD']}, CL amplitude "
                 f"{REF['CL_amp']}; tolerances {100 * TOL['St']:.0f} % / {100 * TOL['CD']:.0f} % / "
                 f"{100 * TOL['CL_amp']:.0f} %. Every judged run within and saturated: "
                 f"{'yes' if ok else 'no'}.")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if a.out:
        open(a.out, "w").write(text)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
