"""Shared by the steady verification reports (verify_naca0012.py, verify_naca4412.py,
verify_naca4412_grid.py): the Python side of tools/steady_study_lib.sh.

read_run(runs, name) reads what study_run wrote for one run: NAME/forces.csv (the "total" row),
NAME/history.csv, NAME.time, NAME.rc and NAME.log; it raises OSError when one is missing.
"""
import argparse
import csv
import os
from types import SimpleNamespace

TMR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data", "tmr")


def read_run(runs, name):
    """Forces (cl, cd, cdp, cdv, cm), steps, drop from the peak, wall seconds, converged, log."""
    d = os.path.join(runs, name)
    total = [r for r in csv.DictReader(open(os.path.join(d, "forces.csv"))) if r["tag"] == "total"][0]
    hist = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
    peak = max(float(r["rms[Rho]"]) for r in hist)
    rc_path = os.path.join(runs, name + ".rc")
    return SimpleNamespace(
        dir=d,
        cl=float(total["CL"]), cd=float(total["CD"]), cdp=float(total["CD_Pressure"]),
        cdv=float(total["CD_Friction"]), cm=float(total["CMz"]),
        steps=int(hist[-1]["Inner_Iter"]),
        drop=float(hist[-1]["rms[Rho]"]) / peak,
        secs=open(os.path.join(runs, name + ".time")).read().strip(),
        converged=not os.path.exists(rc_path) or open(rc_path).read().strip() == "0",
        log=open(os.path.join(runs, name + ".log")).read())


def read_zones(path):
    """Tecplot-style TMR data file: {zone title: [[values...], ...]}."""
    zones, name = {}, None
    for line in open(path):
        s = line.strip()
        if s.lower().startswith("zone"):
            name = s.split('"')[1]
            zones[name] = []
        elif name and s and (s[0].isdigit() or s[0] in "-."):
            zones[name].append([float(t) for t in s.split()])
    return zones


def report_arguments(figures=True):
    """RUNS --out SECTION_MD [--figures DIR [--figure-link PREFIX]] (the reports' usage)."""
    ap = argparse.ArgumentParser()
    ap.add_argument("runs")
    ap.add_argument("--out", required=True)
    if figures:
        ap.add_argument("--figures", required=True)
        ap.add_argument("--figure-link", default="")
    return ap.parse_args()
