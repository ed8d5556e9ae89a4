#!/usr/bin/env bash
# End to end: the TMR NACA 0012 case on TMR's 225x65 C-grid at alpha = 15 deg from the
# freestream, defaults of [steady], one thread, converges 10 orders of the density residual from
# its peak. This is what the terminal-phase line search of session 30 (steady.line_search = 3
# from steady.line_search_cfl = 1e3) buys: without it the solve bursts after jumps of the SER
# CFL (x28 in one step at CFL 1.4e4 with GMRES to 1e-2) and was not converged after 150 steps
# with the defaults; with it, measured: 59 steps, CL 1.488624, CD 0.026711
# (docs/verification-steady.md section 3, "Session 30").
# The forces are those of session 18's converged solve, reached along another pseudo-time path
# (102 steps then); a converged discrete solution does not depend on the path, so they are
# checked to 1e-4 relative (the printed digits agree to 1e-6). No reference on this grid: the
# forces against CFL3D are the split grids' business (docs/verification-steady.md).
source "$(dirname "$0")/common.bash" "$@"
steady_run "$tmp/run" "$src/cases/verification/naca0012_225x65.toml" --set flow.alpha_deg=15 \
  --set output.fields=false --set steady.max_iterations=90
PYTHONPATH="$src/tests/regression" /usr/bin/python3 - "$tmp/run" <<'PY'
import sys
from steady_result import load
steps, drop, cl, cd = load(sys.argv[1])
assert drop <= 1e-10, f"drop from the peak {drop:.2e}"
assert steps <= 90, f"{steps} pseudo-time steps (59 measured)"
assert abs(cl - 1.488624) <= 1e-4 * 1.488624, f"CL {cl}"
assert abs(cd - 0.026711) <= 1e-4 * 0.026711 + 5e-7, f"CD {cd}"
print(f"ok: {steps} steps, drop {drop:.1e}, CL {cl:.6f}, CD {cd:.6f}")
PY
