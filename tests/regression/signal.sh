#!/usr/bin/env bash
# SIGINT finishes the current step, writes checkpoint.h5 and exits 0 with a message; the history
# has whole rows only, and --restart from that checkpoint runs the remaining steps to t_end.
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
cp "$src/tests/data/square_unsteady.toml" "$src/tests/data/square_v41.msh" "$tmp/"
fail() { echo "FAIL: $*"; exit 1; }
"$bin" run "$tmp/square_unsteady.toml" --out "$tmp/run" --set time.t_end=5000 \
  --set output.checkpoint_every=1000000 > "$tmp/log" 2>&1 &
pid=$!
for _ in $(seq 100); do [ -s "$tmp/run/history.csv" ] && break; sleep 0.1; done
sleep 0.5
kill -INT $pid
wait $pid; rc=$?
[ $rc -eq 0 ] || { tail -5 "$tmp/log"; fail "exit $rc after SIGINT, expected 0"; }
grep -q "stopped by SIGINT after step" "$tmp/log" || { tail -3 "$tmp/log"; fail "no stop message"; }
[ -f "$tmp/run/checkpoint.h5" ] || fail "no checkpoint"
/usr/bin/python3 - "$tmp/run/history.csv" <<'PY' || exit 1
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
assert all(len(r) == len(rows[0]) for r in rows), "torn row"
n = int(rows[-1][0]); assert 0 < n < 100000, n
print("ok: stopped after step", n)
PY
"$bin" run "$tmp/square_unsteady.toml" --out "$tmp/run" --restart "$tmp/run/checkpoint.h5" --set time.t_end=$(/usr/bin/python3 -c "
import csv; r=list(csv.reader(open('$tmp/run/history.csv'))); print(float(r[-1][1]) + 0.25)") > "$tmp/log2" 2>&1 \
  || { tail -5 "$tmp/log2"; fail "restart after SIGINT"; }
grep -q "wrote .*checkpoint.h5" "$tmp/log2" || fail "restart did not finish"
echo "ok: restarted and finished"
