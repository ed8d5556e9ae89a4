#!/usr/bin/env bash
# tools/history_stats.py: mean, detrended peak to peak and dominant frequency of a known signal.
set -eu
src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/run"
# y = 17.6 + 0.001 t + 0.005 cos(2 pi 0.7 t), sampled every 0.025 for t = 0..30; u = 0.29.
/usr/bin/python3 - "$tmp/run/history.csv" <<'PY'
import math, sys
with open(sys.argv[1], "w") as f:
    f.write('"Time_Iter","Cur_Time","CL","p[sensor]","u"\n')
    for n in range(1201):
        t = n / 40
        y = 17.6 + 0.001 * t + 0.005 * math.cos(2 * math.pi * 0.7 * t)
        f.write(f"{n},{t!r},0.8,{y!r},0.29\n")
PY
out=$(/usr/bin/python3 "$src/tools/history_stats.py" "$tmp/run" --from 10 --to 30 --columns 'p[sensor]')
echo "$out"
row=$(echo "$out" | tail -1)
# Over t = 10..30 (14 whole periods, from a crest, so the cosine is orthogonal to 1 and t): mean
# 17.6 + 0.001 * 20 + 0.005 / 801 (both end samples on a crest) = 17.620006; the fitted line is
# the drift alone (to the same 1 / 801), leaving the cosine's peak to peak
# 2 * 0.005 = 1.00e-02 and std 0.005 / sqrt(2) = 3.5e-03; spectrum peak in bin 14 of
# 801 samples of 0.025, f = 14 / 20.025 = 0.699.
want='| run | p[sensor] | 10.00-30.00 | 17.62001 | 1.00e-02 | 3.5e-03 | 0.699 | 0.290-0.290 |'
[ "$row" = "$want" ] || { echo "FAIL: got '$row', want '$want'"; exit 1; }
if /usr/bin/python3 "$src/tools/history_stats.py" "$tmp/run" --columns nope 2> "$tmp/err"; then
  echo "FAIL: an unknown column was accepted"; exit 1
fi
grep -q "no column 'nope'" "$tmp/err" || { echo "FAIL: error does not name the column"; cat "$tmp/err"; exit 1; }
if /usr/bin/python3 "$src/tools/history_stats.py" "$tmp/missing" 2> "$tmp/err"; then
  echo "FAIL: a missing run directory was accepted"; exit 1
fi
grep -q "missing/history.csv" "$tmp/err" || { echo "FAIL: error does not name the file"; cat "$tmp/err"; exit 1; }
# --base: the same signal without the cosine as the baseline leaves the cosine alone (mean
# 0.005 / 801 = 6.2e-6, printed 0.00001, the same peak to peak, std and frequency).
mkdir -p "$tmp/base" "$tmp/short"
/usr/bin/python3 - "$tmp/base/history.csv" "$tmp/short/history.csv" <<'PY'
import sys
for path, last in ((sys.argv[1], 1201), (sys.argv[2], 1000)):
    with open(path, "w") as f:
        f.write('"Time_Iter","Cur_Time","CL","p[sensor]","u"\n')
        for n in range(last):
            t = n / 40
            f.write(f"{n},{t!r},0.8,{17.6 + 0.001 * t!r},0.29\n")
PY
row=$(/usr/bin/python3 "$src/tools/history_stats.py" "$tmp/run" --from 10 --to 30 --columns 'p[sensor]' \
  --base "$tmp/base" | tail -1)
want='| run | p[sensor] - base | 10.00-30.00 | 0.00001 | 1.00e-02 | 3.5e-03 | 0.699 | 0.290-0.290 |'
[ "$row" = "$want" ] || { echo "FAIL: --base got '$row', want '$want'"; exit 1; }
if /usr/bin/python3 "$src/tools/history_stats.py" "$tmp/run" --from 10 --to 30 --base "$tmp/short" 2> "$tmp/err"; then
  echo "FAIL: a baseline without the window's rows was accepted"; exit 1
fi
grep -q "short/history.csv has no row at t = 25" "$tmp/err" || { echo "FAIL: error does not name the missing time"; cat "$tmp/err"; exit 1; }
echo ok
