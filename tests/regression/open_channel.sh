#!/usr/bin/env bash
# End to end: the open-channel NACA 4412 bleed case (level-0 mesh, no controller) steps with the
# second-order scheme from the impulsive start, and its history carries the sensor and channel
# columns with physical values: 2 steps of cases/naca4412-bleed/quick-open.toml.
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export OPENBLAS_NUM_THREADS=1
if ! "$bin" run "$src/cases/naca4412-bleed/quick-open.toml" --out "$tmp/run" \
    --set time.t_end=0.06 --set output.fields=false > "$tmp/log" 2>&1; then
  echo "FAIL: run exited non-zero"; tail -5 "$tmp/log"; exit 1
fi
/usr/bin/python3 - "$tmp/run/history.csv" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 3, f"expected 3 history rows (t = 0, 0.03, 0.06), got {len(rows)}"
last = rows[-1]
def val(k):
    v = float(last[k]); assert math.isfinite(v), f"{k} not finite"; return v
assert abs(val("Cur_Time") - 0.06) < 1e-12
# Sensor pressure: near p_inf = 17.857 during the start-up (the study's open value is 17.205).
p = val("p[sensor]"); assert 16.5 < p < 19.0, f"p[sensor] = {p}"
# The channel bleeds from the pressure side to the suction side: positive mass flow, a jet of
# the order of the freestream speed and a positive pressure drop inlet -> outlet.
assert val("Bleed_Mdot") > 1e-3, last["Bleed_Mdot"]
assert 0.1 < val("Jet_Velocity") < 3.0, last["Jet_Velocity"]
assert val("Channel_dp") > 0.0, last["Channel_dp"]
assert int(float(last["Newton_Iterations"])) >= 1
print("ok: p[sensor] %.5f Bleed_Mdot %.5f Jet_Velocity %.4f C_mu %.5f" %
      (p, val("Bleed_Mdot"), val("Jet_Velocity"), val("C_mu")))
PY
