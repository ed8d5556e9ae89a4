#!/usr/bin/python3
"""Report of tools/naca4412_grid_study.sh: CL, CD per level and Richardson extrapolation.

Usage: verify_naca4412_grid.py RUNS_DIR --out SECTION_MD

RUNS_DIR holds l0, l1, l2, as tools/steady_study_lib.sh writes them (read by
steady_study.read_run; the log's first lines give the cell count). Grid size h = (1/N)^(1/2); the apparent order, the extrapolated
value and the fine-grid convergence index follow Celik et al., J. Fluids Eng. 130(7), 2008
(the procedure TMR cites): p from |ln|e32/e21| + q(p)| / ln r21 with
q(p) = ln((r21^p - s)/(r32^p - s)), s = sign(e32/e21), by fixed-point iteration;
phi_ext = (r21^p phi1 - phi2)/(r21^p - 1); GCI_fine = 1.25 |(phi1 - phi2)/phi1| / (r21^p - 1).
"""
import math
import re
import sys

from steady_study import read_run, report_arguments

LEVELS = ["l0", "l1", "l2"]


def celik(h, phi):
    """h, phi: coarse to fine (3 each). Returns (p, phi_ext, gci_fine, oscillatory) or None."""
    h3, h2, h1 = h
    f3, f2, f1 = phi
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0.0 or e32 == 0.0:
        return None
    s = 1.0 if e32 / e21 > 0 else -1.0
    p = 2.0
    for _ in range(200):
        arg = (r21**p - s) / (r32**p - s)
        q = math.log(arg) if arg > 0 else 0.0
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-12:
            p = p_new
            break
        p = p_new
    ext = (r21**p * f1 - f2) / (r21**p - 1.0)
    gci = 1.25 * abs((f1 - f2) / f1) / (r21**p - 1.0)
    return p, ext, gci, s < 0


def main():
    a = report_arguments(figures=False)
    rows, h, cl, cd = [], [], [], []
    for lv in LEVELS:
        try:
            r = read_run(a.runs, lv)
        except OSError as err:
            print(f"verify_naca4412_grid: {lv}: missing results ({err})", file=sys.stderr)
            return 1
        m = re.search(r"(\d+) cells", r.log)
        if not m:
            print(f"verify_naca4412_grid: {lv}.log: no cell count", file=sys.stderr)
            return 1
        n = int(m.group(1))
        h.append(math.sqrt(1.0 / n))
        cl.append(r.cl)
        cd.append(r.cd)
        rows.append(f"| {lv[1]} | {n} | {h[-1]:.5f} | {r.steps}{'' if r.converged else ' (cap)'} | "
                    f"{r.drop:.1e} | {r.secs} | {r.cl:.5f} | {r.cd:.5f} | "
                    f"{r.cdp:.5f} | {r.cdv:.5f} | {r.cm:.5f} |")
    lines = ["| level | cells | h | steps | drop from the peak | wall s (1 thread) | CL | CD | CDp | "
             "CDv | CMz |", "|---" * 11 + "|"] + rows + [""]
    for name, phi in (("CL", cl), ("CD", cd)):
        res = celik(h, phi)
        if res is None:
            lines.append(f"- {name}: two levels agree exactly; no extrapolation")
            continue
        p, ext, gci, osc = res
        lines.append(f"- {name}: apparent order p = {p:.2f}, Richardson-extrapolated {ext:.5f}, "
                     f"GCI on level 2 {100 * gci:.1f} %"
                     + (" (oscillatory convergence: the extrapolation is not meaningful)"
                        if osc else ""))
    with open(a.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
