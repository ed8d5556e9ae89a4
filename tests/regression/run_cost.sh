#!/usr/bin/env bash
# tools/run_cost.py: wall time, step medians and iteration means from a history.csv it is given.
set -eu
src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/run"
{
  echo '"Time_Iter","Cur_Time","Newton_Iterations","Linear_Solver_Iterations","Time(sec)"'
  echo '0,0,0,0,0'           # the initial state: not a flow step
  echo '1,5,3,30,10'         # 10 s
  echo '2,11,1,4,11'         # 1 s
  echo '3,12,2,8,14'         # 3 s
  echo '4,13,1,6,16'         # 2 s
} > "$tmp/run/history.csv"
out=$(/usr/bin/python3 "$src/tools/run_cost.py" "$tmp/run" --after 10)
echo "$out"
row=$(echo "$out" | tail -1)
# 4 steps, 16 s = 0.27 min, 4.000 s per step, median of 1, 3, 2 s = 2.000; Newton 7/4, GMRES 48/4;
# after t = 10: Newton 4/3, GMRES 18/3.
want='| run | 4 | 0.27 | 4.000 | 2.000 | 1.75 / 12.0 | 1.33 / 6.0 |'
[ "$row" = "$want" ] || { echo "FAIL: got '$row', want '$want'"; exit 1; }
if /usr/bin/python3 "$src/tools/run_cost.py" "$tmp/missing" 2> "$tmp/err"; then
  echo "FAIL: a missing run directory was accepted"; exit 1
fi
grep -q "missing/history.csv" "$tmp/err" || { echo "FAIL: error does not name the file"; cat "$tmp/err"; exit 1; }
echo ok
