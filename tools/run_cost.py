#!/usr/bin/python3
"""Wall-time and iteration summary of run directories, from their history.csv.

usage: tools/run_cost.py RUN_DIR... [--after T]

Per run: flow steps, wall time (the last `Time(sec)`, the sum of the step times of this run and the
runs it was restarted from), mean seconds per step, the median step time for Cur_Time > T
(default 10: the developed part of a 40-unit run), and Newton and GMRES iterations per step
(means over all steps, and over Cur_Time > T). Prints a Markdown table.
"""
import argparse
import csv
import statistics
import sys
from pathlib import Path


def summary(run, after):
    path = Path(run) / "history.csv"
    try:
        with open(path, newline="") as f:
            rows = [r for r in csv.DictReader(f) if int(r["Time_Iter"]) > 0]
    except OSError as e:
        sys.exit(f"run_cost.py: {path}: cannot read: {e.strerror}")
    except (KeyError, ValueError) as e:
        sys.exit(f"run_cost.py: {path}: not a bleedfoil history.csv ({e})")
    if not rows:
        sys.exit(f"run_cost.py: {path}: no flow steps")
    wall = [float(r["Time(sec)"]) for r in rows]
    step_time = [b - a for a, b in zip([0.0] + wall[:-1], wall)]
    late = [i for i, r in enumerate(rows) if float(r["Cur_Time"]) > after]

    def mean(col, idx):
        return sum(int(rows[i][col]) for i in idx) / len(idx) if idx else float("nan")

    every = range(len(rows))
    return (
        f"| {Path(run).name} | {len(rows)} | {wall[-1] / 60:.2f} | {wall[-1] / len(rows):.3f} | "
        f"{statistics.median(step_time[i] for i in late) if late else float('nan'):.3f} | "
        f"{mean('Newton_Iterations', every):.2f} / {mean('Linear_Solver_Iterations', every):.1f} | "
        f"{mean('Newton_Iterations', late):.2f} / {mean('Linear_Solver_Iterations', late):.1f} |"
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="run directories (each with history.csv)")
    ap.add_argument("--after", type=float, default=10.0, help="developed part: Cur_Time > AFTER")
    a = ap.parse_args()
    t = a.after
    rows = [summary(run, t) for run in a.runs]  # every file read before anything is printed
    print(f"| run | steps | wall time, min | mean s per step | median s per step, t > {t:g} | "
          f"Newton / GMRES per step | Newton / GMRES per step, t > {t:g} |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
