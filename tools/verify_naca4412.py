#!/usr/bin/python3
"""Report of tools/naca4412_study.sh: forces against CFL3D, convergence, Cp and Cf figures.

Usage: verify_naca4412.py RUNS_DIR --out SECTION_MD --figures DIR [--figure-link PREFIX]

RUNS_DIR holds g225 and g449, as tools/steady_study_lib.sh writes them (read by
steady_study.read_run). Reference (docs/verification-targets.md
section 3): CFL3D on TMR's 897x257 grid, CL 1.7210, CD 0.02861 (CDp 0.02156, CDv 0.007042);
FUN3D CL 1.7170, CD 0.02947; Coles & Wadcock's measured Cp. The issue asks for the values to be
reported against CFL3D's; it sets no tolerance.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from steady_study import TMR, read_run, read_zones, report_arguments  # noqa: E402

CL_REF, CD_REF, CDP_REF, CDV_REF = 1.7210, 0.02861, 0.02156, 0.007042
RUNS = [("g225", "225x65"), ("g449", "449x129 (split)")]


def camber(x):
    """NACA 4412 mean line (m = 0.04, p = 0.4), chord 1."""
    m, p = 0.04, 0.4
    if x < p:
        return m / p**2 * (2 * p * x - x * x)
    return m / (1 - p) ** 2 * ((1 - 2 * p) + 2 * p * x - x * x)


def read_columns(path, ncol):
    rows = []
    for line in open(path):
        t = line.split()
        if len(t) == ncol and all(c[0].isdigit() or c[0] in "-." for c in t):
            rows.append([float(c) for c in t])
    return rows


def main():
    a = report_arguments()

    lines = ["| grid | steps | drop from the peak | wall s (1 thread) | CL | vs CFL3D | CD | vs CFL3D | "
             "CDp | CDv |", "|---" * 10 + "|"]
    for run, grid in RUNS:
        try:
            r = read_run(a.runs, run)
        except OSError as err:
            print(f"verify_naca4412: {run}: missing results ({err})", file=sys.stderr)
            return 1
        cl, cd, cdp, cdv = r.cl, r.cd, r.cdp, r.cdv
        lines.append(
            f"| {grid} | {r.steps}{'' if r.converged else ' (cap, not converged)'} | "
            f"{r.drop:.1e} | {r.secs} | {cl:.5f} | {100 * (cl / CL_REF - 1):+.2f} % | "
            f"{cd:.5f} | {100 * (cd / CD_REF - 1):+.1f} % | {cdp:.5f} "
            f"({100 * (cdp / CDP_REF - 1):+.1f} %) | {cdv:.5f} ({100 * (cdv / CDV_REF - 1):+.1f} %) |")
    lines += ["", f"CFL3D on 897x257: CL {CL_REF}, CD {CD_REF} (CDp {CDP_REF}, CDv {CDV_REF}); "
              "FUN3D: CL 1.7170, CD 0.02947. The issue asks for the values reported against "
              "CFL3D's, with no tolerance.", ""]

    cp_ref = read_columns(os.path.join(TMR, "NACA4412sep_validation_n4412_cfl3d_cp_sa.dat"), 2)
    cp_exp = read_columns(os.path.join(TMR, "NACA4412sep_validation_naca4412.cp.expt.dat"), 3)
    cf_ref = next(iter(read_zones(
        os.path.join(TMR, "NACA4412sep_validation_n4412_cfl3d_cfupper_sa.dat")).values()))
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    ax[0].plot([p[0] for p in cp_ref], [p[1] for p in cp_ref], "k-", lw=1, label="CFL3D 897x257")
    ax[0].plot([p[0] for p in cp_exp], [p[2] for p in cp_exp], "ko", mfc="none", ms=4,
               label="Coles & Wadcock (experiment)")
    ax[1].plot([p[0] for p in cf_ref], [p[1] for p in cf_ref], "k-", lw=1, label="CFL3D 897x257")
    for (run, grid), style in zip(RUNS, ("b+", "r.")):
        path = os.path.join(a.runs, run, "surface.csv")
        if not os.path.exists(path):
            print(f"verify_naca4412: {path} missing", file=sys.stderr)
            return 1
        rows = [r for r in csv.DictReader(open(path)) if r["tag"] == "wall"]
        rows.sort(key=lambda r: float(r["x"]))
        ax[0].plot([float(r["x"]) for r in rows], [float(r["Pressure_Coefficient"]) for r in rows],
                   style, ms=3, label=f"bleedfoil {grid}")
        up = [r for r in rows if float(r["y"]) > camber(float(r["x"]))]
        ax[1].plot([float(r["x"]) for r in up], [float(r["Skin_Friction_Coefficient"]) for r in up],
                   style, ms=3, label=f"bleedfoil {grid}")
    ax[0].invert_yaxis()
    ax[0].set_xlabel("x/c")
    ax[0].set_ylabel("Cp")
    ax[0].set_title("NACA 4412, alpha = 13.87 deg, Re = 1.52e6, M = 0.09")
    ax[1].set_xlabel("x/c")
    ax[1].set_ylabel("Cf, upper surface")
    ax[1].set_ylim(-0.002, 0.02)
    for k in (0, 1):
        ax[k].grid(True)
        ax[k].legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(a.figures, exist_ok=True)
    fig.savefig(os.path.join(a.figures, "naca4412-cp-cf.png"), dpi=100)
    lines += [f"![Cp and Cf against CFL3D and the experiment]({a.figure_link}naca4412-cp-cf.png)",
              ""]
    with open(a.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
