#!/usr/bin/python3
"""Report of tools/naca0012_study.sh: forces against CFL3D, convergence, Cp and Cf figures.

Usage: verify_naca0012.py RUNS_DIR --out SECTION_MD --figures DIR [--figure-link PREFIX]

RUNS_DIR holds g225-a{0,10,15} and g449-a{0,10,15} (each with forces.csv, history.csv,
surface.csv, <name>.time and <name>.rc: 0 converged, 3 stopped unconverged). The references are those of docs/verification-targets.md section 2:
CFL3D run here with TMR's input on 225x65 (the same-grid twin, alpha = 10), and TMR's CFL3D
values on 897x257 with the data files of ../shared/data/tmr/ for Cp and Cf.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TMR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data", "tmr")

# (run, reference label, reference CL, CL tolerance %, reference CD, CD tolerance %)
ROWS = [
    ("g225-a10", "CFL3D 225x65 (same grid, run here)", 1.0833572, 1.0, 0.0144087, 3.0),
    ("g225-a0", "CFL3D 897x257 (TMR; no target on 225x65)", None, None, 0.00819, None),
    ("g225-a15", "CFL3D 897x257 (TMR; no target on 225x65)", 1.5461, None, 0.02124, None),
    ("g449-a0", "CFL3D 897x257 (TMR)", None, None, 0.00819, 3.0),
    ("g449-a10", "CFL3D 897x257 (TMR)", 1.0909, 1.0, 0.01231, 3.0),
    ("g449-a15", "CFL3D 897x257 (TMR)", 1.5461, 1.5, 0.02124, 4.0),
]
ALPHA = {"g225-a0": 0, "g225-a10": 10, "g225-a15": 15, "g449-a0": 0, "g449-a10": 10, "g449-a15": 15}


def read_zones(path):
    zones, name = {}, None
    for line in open(path):
        s = line.strip()
        if s.lower().startswith("zone"):
            name = s.split('"')[1]
            zones[name] = []
        elif name and s and (s[0].isdigit() or s[0] in "-."):
            zones[name].append([float(t) for t in s.split()])
    return zones


def report_arguments():
    """RUNS --out SECTION_MD --figures DIR [--figure-link PREFIX] (the airfoil reports' usage)."""
    ap = argparse.ArgumentParser()
    ap.add_argument("runs")
    ap.add_argument("--out", required=True)
    ap.add_argument("--figures", required=True)
    ap.add_argument("--figure-link", default="")
    return ap.parse_args()


def main():
    a = report_arguments()

    lines = ["| grid, alpha | steps | drop from the peak | wall s (1 thread) | CL | ref. CL | diff | "
             "CD (CDp + CDv) | ref. CD | diff | reference |", "|---" * 11 + "|"]
    verdicts = []
    for run, label, cl_ref, cl_tol, cd_ref, cd_tol in ROWS:
        d = os.path.join(a.runs, run)
        try:
            total = [r for r in csv.DictReader(open(os.path.join(d, "forces.csv")))
                     if r["tag"] == "total"][0]
            hist = list(csv.DictReader(open(os.path.join(d, "history.csv"))))
        except OSError:
            print(f"verify_naca0012: {d}: missing results", file=sys.stderr)
            return 1
        secs = open(os.path.join(a.runs, run + ".time")).read().strip()
        rc_path = os.path.join(a.runs, run + ".rc")
        converged = not os.path.exists(rc_path) or open(rc_path).read().strip() == "0"
        peak = max(float(r["rms[Rho]"]) for r in hist)
        final = float(hist[-1]["rms[Rho]"])
        steps = int(hist[-1]["Inner_Iter"])
        cl, cd = float(total["CL"]), float(total["CD"])
        cdp, cdv = float(total["CD_Pressure"]), float(total["CD_Friction"])
        grid = "225x65" if run.startswith("g225") else "449x129 (split)"
        if cl_ref is None:
            cl_txt, cl_diff = "—", f"CL {cl:.2e}"
        else:
            e = 100.0 * (cl - cl_ref) / cl_ref
            cl_txt, cl_diff = f"{cl_ref:.4f}", f"{e:+.2f} %"
            if cl_tol is not None:
                verdicts.append((f"{grid} α = {ALPHA[run]}° CL", abs(e) <= cl_tol, cl_tol))
        e = 100.0 * (cd - cd_ref) / cd_ref
        if cd_tol is not None:
            verdicts.append((f"{grid} α = {ALPHA[run]}° CD", abs(e) <= cd_tol, cd_tol))
        verdicts.append((f"{grid} α = {ALPHA[run]}° converged 10 orders", converged, None))
        lines.append(f"| {grid}, {ALPHA[run]}° | {steps}{'' if converged else ' (cap)'} | {final / peak:.1e} | {secs} | {cl:.5f} | "
                     f"{cl_txt} | {cl_diff} | {cd:.5f} ({cdp:.5f} + {cdv:.5f}) | {cd_ref:.5f} | "
                     f"{e:+.1f} % | {label} |")
    lines.append("")
    for name, ok, tol in verdicts:
        if tol is None:
            lines.append(f"- {name}: {'yes' if ok else '**no** (forces of the last iterate)'}")
        else:
            lines.append(f"- {name}: {'within' if ok else '**outside**'} the issue's {tol:g} %")

    cp = read_zones(os.path.join(TMR, "NACA0012_validation_n0012cp_cfl3d_sa.dat"))
    cf = read_zones(os.path.join(TMR, "NACA0012_validation_n0012cf_cfl3d_sa.dat"))
    fig, ax = plt.subplots(2, 3, figsize=(14, 7))
    for j, alpha in enumerate((0, 10, 15)):
        ref = cp.get(f"alpha={alpha}", [])
        ax[0, j].plot([p[0] for p in ref], [p[1] for p in ref], "k-", lw=1, label="CFL3D 897x257")
        ref = cf.get(f"alpha={alpha}, upper surface", [])
        ax[1, j].plot([p[0] for p in ref], [p[1] for p in ref], "k-", lw=1, label="CFL3D 897x257")
        for run, style in ((f"g449-a{alpha}", "r."), (f"g225-a{alpha}", "b+")):
            path = os.path.join(a.runs, run, "surface.csv")
            if not os.path.exists(path):
                continue
            rows = [r for r in csv.DictReader(open(path)) if r["tag"] == "wall"]
            rows.sort(key=lambda r: float(r["x"]))
            grid = "449x129" if run.startswith("g449") else "225x65"
            ax[0, j].plot([float(r["x"]) for r in rows],
                          [float(r["Pressure_Coefficient"]) for r in rows], style, ms=3,
                          label=f"bleedfoil {grid}")
            up = [r for r in rows if float(r["y"]) > 0.0]
            ax[1, j].plot([float(r["x"]) for r in up],
                          [float(r["Skin_Friction_Coefficient"]) for r in up], style, ms=3,
                          label=f"bleedfoil {grid}")
        ax[0, j].invert_yaxis()
        ax[0, j].set_title(f"alpha = {alpha} deg")
        ax[0, j].set_xlabel("x/c")
        ax[0, j].set_ylabel("Cp")
        ax[1, j].set_xlabel("x/c")
        ax[1, j].set_ylabel("Cf, upper surface")
        ax[1, j].set_ylim(0.0, 0.012)
        for k in (0, 1):
            ax[k, j].grid(True)
            ax[k, j].legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(a.figures, exist_ok=True)
    fig.savefig(os.path.join(a.figures, "naca0012-cp-cf.png"), dpi=100)
    lines += ["", f"![Cp and Cf against CFL3D]({a.figure_link}naca0012-cp-cf.png)", ""]
    with open(a.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
