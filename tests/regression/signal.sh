#!/usr/bin/env bash
# SIGINT and SIGTERM finish the current step, write checkpoint.h5 and exit 0 with a message; the
# history has whole rows only, and --restart from that checkpoint runs the remaining steps to
# t_end. Tried on the moving square (tests/data/square_unsteady.toml, both signals) and on the
# closed loop (tests/data/channel_loop.toml, SIGTERM): there control.csv has whole rows too and,
# after the restart, one row per sample k = 0..12 with u within [u_min, u_max], the history one
# row per step, both equal to an uninterrupted run to the last digit.
source "$(dirname "$0")/common.bash" "$@"
cp "$src/tests/data/square_unsteady.toml" "$src/tests/data/square_v41.msh" \
  "$src/tests/data/channel_loop.toml" "$tmp/"

# stop CASE DIR SIGNAL ROWS [run options]: start a run, send SIGNAL once the history has ROWS
# rows, and check the clean stop.
stop() {
  local case=$1 dir=$2 sig=$3 rows=$4; shift 4
  "$bin" run "$tmp/$case" --out "$tmp/$dir" "$@" > "$tmp/$dir.log" 2>&1 &
  local pid=$!
  for _ in $(seq 3000); do  # up to 60 s (a loaded machine)
    [ -s "$tmp/$dir/history.csv" ] && [ "$(wc -l < "$tmp/$dir/history.csv")" -gt "$rows" ] && break
    sleep 0.02
  done
  kill -"$sig" $pid
  wait $pid; local rc=$?
  [ $rc -eq 0 ] || { tail -5 "$tmp/$dir.log"; fail "$case: exit $rc after SIG$sig, expected 0"; }
  grep -q "stopped by SIG$sig after step" "$tmp/$dir.log" || { tail -3 "$tmp/$dir.log"; fail "$case: no SIG$sig stop message"; }
  [ -f "$tmp/$dir/checkpoint.h5" ] || fail "$case: no checkpoint after SIG$sig"
}
# resume CASE DIR [run options]: --restart from the checkpoint, to the end.
resume() {
  local case=$1 dir=$2; shift 2
  "$bin" run "$tmp/$case" --out "$tmp/$dir" --restart "$tmp/$dir/checkpoint.h5" "$@" \
    > "$tmp/$dir.log2" 2>&1 || { tail -5 "$tmp/$dir.log2"; fail "$case: restart after the signal"; }
  grep -q "wrote .*checkpoint.h5" "$tmp/$dir.log2" || fail "$case: restart did not finish"
}

for sig in INT TERM; do
  stop square_unsteady.toml "sq$sig" $sig 2 --set time.t_end=5000 --set output.checkpoint_every=1000000
  /usr/bin/python3 - "$tmp/sq$sig/history.csv" <<'PY' || exit 1
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
assert all(len(r) == len(rows[0]) for r in rows), "torn row"
n = int(rows[-1][0]); assert 0 < n < 100000, n
print("ok: stopped after step", n)
PY
  t_next=$(/usr/bin/python3 -c "
import csv; r=list(csv.reader(open('$tmp/sq$sig/history.csv'))); print(float(r[-1][1]) + 0.25)")
  resume square_unsteady.toml "sq$sig" --set time.t_end="$t_next"
  echo "ok: SIG$sig on the square: restarted and finished"
done

# After step 9: the controller has commanded (start_time 0.12 = step 4) and the stop falls
# between two samples.
stop channel_loop.toml loop TERM 10 --set output.checkpoint_every=1000000
n_stop=$(tail -1 "$tmp/loop/history.csv" | cut -d, -f1)
[ "$n_stop" -ge 9 ] && [ "$n_stop" -lt 24 ] || fail "SIGTERM stopped the loop at step $n_stop, expected 9..23"
resume channel_loop.toml loop
/usr/bin/python3 - "$tmp/loop" "$n_stop" <<'PY' || exit 1
import csv, sys
d, n_stop = sys.argv[1], int(sys.argv[2])
h = list(csv.reader(open(f"{d}/history.csv")))
c = list(csv.reader(open(f"{d}/control.csv")))
for rows, f in ((h, "history"), (c, "control")):
    assert all(len(r) == len(rows[0]) for r in rows), f"torn row in {f}.csv"
assert [int(r[0]) for r in h[1:]] == list(range(25)), "history rows are not steps 0..24"
assert [int(r[0]) for r in c[1:]] == list(range(13)), "control rows are not samples 0..12"
U = c[0].index("u")
assert all(0.0 <= float(r[U]) <= 0.5 for r in c[1:]), "u outside [0, 0.5]"
print(f"ok: SIGTERM in the closed loop after step {n_stop}; restarted to step 24, 13 samples")
PY
# The stop falls between checkpoints; the restart rebuilds the kept factorization from the
# checkpoint, so the continuation equals an uninterrupted run to the last digit.
"$bin" run "$tmp/channel_loop.toml" --out "$tmp/loopfull" --set output.checkpoint_every=1000000 \
  > "$tmp/loopfull.log" 2>&1 || { tail -5 "$tmp/loopfull.log"; fail "uninterrupted closed loop"; }
/usr/bin/python3 - "$tmp/loopfull" "$tmp/loop" "$n_stop" <<'PY' || exit 1
import csv, sys
def table(path):
    rows = list(csv.reader(open(path)))
    drop = rows[0].index("Time(sec)") if "Time(sec)" in rows[0] else None
    return [[v for i, v in enumerate(r) if i != drop] for r in rows]
for f in ("history.csv", "control.csv"):
    a, b = table(f"{sys.argv[1]}/{f}"), table(f"{sys.argv[2]}/{f}")
    assert len(a) == len(b), f"{f}: {len(a)} rows uninterrupted, {len(b)} stopped and restarted"
    for i, (x, y) in enumerate(zip(a, b)):
        assert x == y, f"{f} row {i} differs (stop after step {sys.argv[3]}):\n{x}\n{y}"
print(f"ok: stopped after step {sys.argv[3]} and restarted = uninterrupted, to the last digit")
PY
