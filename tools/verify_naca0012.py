#!/usr/bin/python3
"""Report of tools/naca0012_study.sh: forces against CFL3D, convergence, Cp and Cf figures.

Usage: verify_naca0012.py RUNS_DIR --out SECTION_MD --figures DIR [--figure-link PREFIX]

RUNS_DIR holds g225-a{0,10,15} and g449-a{0,10,15}, as tools/steady_study_lib.sh writes them
(read by steady_study.read_run). The references are those of docs/verification-targets.md
section 2:
CFL3D run here with TMR's input on 225x65 (the same-grid twin, alpha = 10), and TMR's CFL3D
values on 897x257 with the data files of ../shared/data/tmr/ for Cp and Cf.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from steady_study import TMR, read_run, read_zones, report_arguments  # noqa: E402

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


def main():
    a = report_arguments()

    lines = ["| grid, alpha | steps | drop from the peak | wall s (1 thread) | CL | ref. CL | diff | "
             "CD (CDp + CDv) | ref. CD | diff | reference |", "|---" * 11 + "|"]
    verdicts = []
    for run, label, cl_ref, cl_tol, cd_ref, cd_tol in ROWS:
        try:
            r = read_run(a.runs, run)
        except OSError as err:
            print(f"verify_naca0012: {run}: missing results ({err})", file=sys.stderr)
            return 1
        cl, cd = r.cl, r.cd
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
        verdicts.append((f"{grid} α = {ALPHA[run]}° converged 10 orders", r.converged, None))
        lines.append(f"| {grid}, {ALPHA[run]}° | {r.steps}{'' if r.converged else ' (cap)'} | "
                     f"{r.drop:.1e} | {r.secs} | {cl:.5f} | {cl_txt} | {cl_diff} | "
                     f"{cd:.5f} ({r.cdp:.5f} + {r.cdv:.5f}) | {cd_ref:.5f} | {e:+.1f} % | {label} |")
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
