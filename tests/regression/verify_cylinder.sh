#!/usr/bin/env bash
# tools/verify_cylinder.py on synthetic histories of known period, mean and amplitude: the
# figures, the settle time RUN@T, reference runs outside the verdict, and the exit status.
set -eu
src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# exact: CL = 0.33 sin(2 pi 0.165 t), CD = 1.33 + 0.01 cos(4 pi 0.165 t), t = 0..200 by 0.05.
# late:  100 units whose first 30 shed at St 0.15 with a growing amplitude, then exact's signal.
# low:   St 0.150 (9 % low), otherwise exact's.
/usr/bin/python3 - "$tmp" <<'PY'
import math, os, sys
def write(name, t_end, st, cl_amp):
    os.makedirs(f"{sys.argv[1]}/{name}")
    with open(f"{sys.argv[1]}/{name}/history.csv", "w") as f:
        f.write('"Time_Iter","Cur_Time","CL","CD"\n')
        for n in range(int(round(t_end / 0.05)) + 1):
            t = n * 0.05
            s, a = st(t), cl_amp(t)
            f.write(f"{n},{t!r},{a * math.sin(2 * math.pi * s * t)!r},"
                    f"{1.33 + 0.01 * math.cos(4 * math.pi * s * t)!r}\n")
write("exact", 200, lambda t: 0.165, lambda t: 0.33)
write("late", 100, lambda t: 0.15 if t < 30 else 0.165, lambda t: 0.01 * t if t < 30 else 0.33)
write("low", 200, lambda t: 0.150, lambda t: 0.33)
PY
py=/usr/bin/python3
tool=$src/tools/verify_cylinder.py
out=$($py "$tool" "$tmp/exact" "$tmp/late@30" --reference "$tmp/low" --out "$tmp/section.md")
echo "$out"
expect() {  # expect NAME PATTERN
  echo "$out" | grep -F -- "| $1 " | grep -qF -- "$2" ||
    { echo "FAIL: row $1 lacks '$2'"; exit 1; }
}
expect exact "| yes | 200.0 |"
# (the errors are round-off, so their printed sign is not checked)
for run in exact late; do
  expect $run "| 0.1650 (+0.0 %) | 1.3300 ("
  expect $run " %) | 0.3300 ("
  expect $run " %) | yes ("
done
expect late "| yes | 100.0 |"
expect low "| reference | 200.0 |"
expect low "| 0.1500 (-9.1 %, outside) |"
echo "$out" | grep -qF "Every judged run within and saturated: yes." ||
  { echo "FAIL: a reference run outside the tolerance changed the verdict"; exit 1; }
cmp -s <(echo "$out") "$tmp/section.md" || { echo "FAIL: --out differs from the output"; exit 1; }
# Without its settle time the 100-unit run has 8.25 periods in its second half (8 upward
# crossings, 7 whole periods): an error row and exit status 1. Judged, the low run fails the
# verdict.
if out=$($py "$tool" "$tmp/exact" "$tmp/late"); then
  echo "FAIL: a run without 10 periods in its second half passed"; exit 1
fi
expect late "only 7 complete periods in the second half of the run (need 10)"
if out=$($py "$tool" "$tmp/exact" "$tmp/low"); then
  echo "FAIL: a judged run 9 % off in St passed"; exit 1
fi
echo "$out" | grep -qF "Every judged run within and saturated: no." || { echo "FAIL: verdict"; exit 1; }
# A settle time too late for 10 periods says so; one that is not a number is an error row.
if out=$($py "$tool" "$tmp/late@60"); then echo "FAIL: 40 units after the settle time passed"; exit 1; fi
expect late "only 6 complete periods after t = 60 (need 10)"
if out=$($py "$tool" "$tmp/late@x"); then echo "FAIL: a settle time 'x' passed"; exit 1; fi
expect late "settle time 'x' of"
# A missing run is an error row naming the file.
if out=$($py "$tool" "$tmp/missing"); then echo "FAIL: a missing run passed"; exit 1; fi
expect missing "missing/history.csv"
echo ok
