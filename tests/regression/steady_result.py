"""Figures of a steady run directory for the regression scripts (not a test itself).

load(d) -> (steps, drop, cl, cd): the pseudo-time steps, the density residual's drop from its
peak (history.csv), and the total CL and CD (forces.csv).
"""
import csv


def load(d):
    hist = list(csv.DictReader(open(d + "/history.csv")))
    peak = max(float(r["rms[Rho]"]) for r in hist)
    drop = float(hist[-1]["rms[Rho]"]) / peak
    steps = int(hist[-1]["Inner_Iter"])
    total = [r for r in csv.DictReader(open(d + "/forces.csv")) if r["tag"] == "total"][0]
    return steps, drop, float(total["CL"]), float(total["CD"])
