#!/usr/bin/python3
"""Largest absolute difference between the histories of two runs (issue 4's accuracy criterion:
CL, CD and the sensor pressure of a run with the default Newton stop rule against one converged
to 1e-10 at the same dt must agree within 1e-4 over 40 time units).

    tools/compare_histories.py RUN REFERENCE [--columns CL,CD,p[sensor]] [--tolerance 1e-4]
                               [--from T] [--to T]

RUN and REFERENCE are run directories (or history.csv files). Rows are matched by Time_Iter;
both runs must use the same time step (their Cur_Time must agree). Prints, per column, the
largest |RUN - REFERENCE|, where it occurs, and PASS/FAIL against the tolerance; the exit status
is 1 when a column fails, 2 on bad input.
"""
import argparse
import csv
import os
import sys


def load(path):
    f = os.path.join(path, "history.csv") if os.path.isdir(path) else path
    try:
        with open(f, newline="") as h:
            rows = list(csv.DictReader(h))
    except OSError as e:
        sys.exit(f"compare_histories.py: cannot read {f}: {e.strerror}")
    if not rows or "Time_Iter" not in rows[0]:
        print(f"compare_histories.py: {f}: no rows or no Time_Iter column", file=sys.stderr)
        sys.exit(2)
    return f, {int(r["Time_Iter"]): r for r in rows}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("reference")
    ap.add_argument("--columns", default="CL,CD,p[sensor]")
    ap.add_argument("--tolerance", type=float, default=1e-4)
    ap.add_argument("--from", dest="t_from", type=float, default=float("-inf"))
    ap.add_argument("--to", dest="t_to", type=float, default=float("inf"))
    a = ap.parse_args()
    fa, ra = load(a.run)
    fb, rb = load(a.reference)
    common = sorted(set(ra) & set(rb))
    if not common:
        print(f"compare_histories.py: {fa} and {fb} share no Time_Iter", file=sys.stderr)
        sys.exit(2)
    cols = [c for c in a.columns.split(",") if c]
    for c in cols:
        for f, r in ((fa, ra), (fb, rb)):
            if c not in r[common[0]]:
                print(f"compare_histories.py: {f} has no column '{c}'; allowed: "
                      + ", ".join(r[common[0]].keys()), file=sys.stderr)
                sys.exit(2)
    for n in common:
        ta, tb = float(ra[n]["Cur_Time"]), float(rb[n]["Cur_Time"])
        if abs(ta - tb) > 1e-9 * max(1.0, abs(tb)):
            print(f"compare_histories.py: step {n} is at t = {ta} in {fa} but t = {tb} in {fb}: "
                  "the runs need the same time step", file=sys.stderr)
            sys.exit(2)
    rows = [n for n in common if a.t_from - 1e-9 <= float(rb[n]["Cur_Time"]) <= a.t_to + 1e-9]
    t_last = float(rb[common[-1]]["Cur_Time"])
    print(f"{fa} against {fb}: {len(rows)} common steps, t = "
          f"{float(rb[rows[0]]['Cur_Time']):.4g} .. {float(rb[rows[-1]]['Cur_Time']):.4g} "
          f"(reference ends at t = {t_last:.4g})")
    failed = False
    for c in cols:
        worst, at = -1.0, rows[0]
        for n in rows:
            d = abs(float(ra[n][c]) - float(rb[n][c]))
            if d != d:  # nan in one of them
                d = float("inf")
            if d > worst:
                worst, at = d, n
        ok = worst <= a.tolerance
        failed |= not ok
        print(f"  {c:>12}: max |diff| {worst:.3e} at step {at} (t = {float(rb[at]['Cur_Time']):.4g})"
              f"  {'PASS' if ok else 'FAIL'} (tolerance {a.tolerance:g})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
