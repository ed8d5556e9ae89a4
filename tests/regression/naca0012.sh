#!/usr/bin/env bash
# End to end: the TMR NACA 0012 case on TMR's 225x65 C-grid at alpha = 10 deg
# (cases/verification/naca0012_225x65.toml, defaults of [steady], one thread) converges
# 10 orders of the density residual from its peak, and its forces match the same-grid twin
# (CFL3D run with TMR's input on 225x65: CL 1.0833572, CD 0.0144087) within the issue's 1 % and
# 3 %. Measured (session 18): 60 pseudo-time steps, CL 1.079351 (-0.37 %), CD 0.014226
# (-1.27 %). Without Rieper's low-Mach fix CD is +7.2 %; with the point vortex fed the lift
# whole (bc.farfield.point_vortex_relaxation = 1) the solve cycles at a drop of 4.4e-5.
source "$(dirname "$0")/common.bash" "$@"
steady_run "$tmp/run" "$src/cases/verification/naca0012_225x65.toml" --set output.fields=false \
  --set steady.max_iterations=80
PYTHONPATH="$src/tests/regression" /usr/bin/python3 - "$tmp/run" <<'PY'
import csv, sys
from steady_result import load
d = sys.argv[1]
steps, drop, cl, cd = load(d)
# The wall distributions are written even with output.fields = false.
wall = [r for r in csv.DictReader(open(d + "/surface.csv")) if r["tag"] == "wall"]
assert len(wall) > 100, f"{len(wall)} wall faces in surface.csv"
assert min(float(r["Pressure_Coefficient"]) for r in wall) < -3.0, "no suction peak in surface.csv"
assert drop <= 1e-10, f"drop from the peak {drop:.2e}"
assert steps <= 75, f"{steps} pseudo-time steps (60 measured)"
assert abs(cl - 1.0833572) <= 0.01 * 1.0833572, f"CL {cl}"
assert abs(cd - 0.0144087) <= 0.03 * 0.0144087, f"CD {cd}"
print(f"ok: {steps} steps, drop {drop:.1e}, CL {cl:.6f} ({100 * (cl / 1.0833572 - 1):+.2f} %), "
      f"CD {cd:.6f} ({100 * (cd / 0.0144087 - 1):+.1f} %)")
PY
