#!/usr/bin/env bash
# Faults of the output directory during a run (tests/data/square_unsteady.toml, a checkpoint
# every 2 steps):
#  1. --out naming missing nested directories: they are created.
#  2. --out below a regular file: clear error naming the directory, exit 3.
#  3. history.csv deleted under the running program: it stops with an error naming the file
#     (exit 3); the last checkpoint stays valid and a restart from it runs to the end.
#  4. disk full (the file-size limit, ulimit -f, with SIGXFSZ ignored so that writes fail with
#     EFBIG): it stops with an error naming the file that could not be written (exit 3); the last
#     complete checkpoint stays valid and restarts.
source "$(dirname "$0")/common.bash" "$@"
cp "$src/tests/data/square_unsteady.toml" "$src/tests/data/square_v41.msh" "$tmp/"
case=$tmp/square_unsteady.toml
# restartable DIR: the checkpoint in DIR continues the run to its end.
restartable() {
  "$bin" run "$case" --out "$tmp/$1" --restart "$tmp/$1/checkpoint.h5" --set time.t_end=0.4 \
    > "$tmp/$1.restart.log" 2>&1 || { tail -3 "$tmp/$1.restart.log"; fail "$1: the last checkpoint does not restart"; }
}

"$bin" run "$case" --out "$tmp/a/b/c" > "$tmp/1.log" 2>&1 || { tail -3 "$tmp/1.log"; fail "nested --out"; }
[ -f "$tmp/a/b/c/checkpoint.h5" ] || fail "nested --out: no checkpoint"
echo "ok: missing nested output directories are created"

touch "$tmp/plain"
"$bin" run "$case" --out "$tmp/plain/run" > "$tmp/2.log" 2>&1; rc=$?
[ $rc -eq 3 ] || fail "--out below a file: exit $rc, expected 3"
grep -q "error: .*plain/run" "$tmp/2.log" || { cat "$tmp/2.log"; fail "--out below a file: the error does not name it"; }
echo "ok: an output directory that cannot be created is an error naming it"

"$bin" run "$case" --out "$tmp/del" --set time.t_end=5000 > "$tmp/3.log" 2>&1 &
pid=$!
for _ in $(seq 3000); do [ -f "$tmp/del/checkpoint.h5" ] && break; sleep 0.02; done
rm -f "$tmp/del/history.csv"
wait $pid; rc=$?
[ $rc -eq 3 ] || { tail -3 "$tmp/3.log"; fail "history.csv deleted: exit $rc, expected 3"; }
grep -q "history.csv: deleted or replaced while the run was writing it" "$tmp/3.log" \
  || { tail -3 "$tmp/3.log"; fail "history.csv deleted: no clear error"; }
restartable del
echo "ok: a deleted history.csv stops the run with a clear error; the checkpoint restarts"

# The checkpoint of this case is ~40 kB and the history grows ~1 kB per step: with a 64 kB
# limit the checkpoints of the first steps are written and the history hits the limit later.
(
  trap '' XFSZ
  ulimit -f 64
  exec "$bin" run "$case" --out "$tmp/full" --set time.t_end=5000
) > "$tmp/4.log" 2>&1; rc=$?
[ $rc -eq 3 ] || { tail -3 "$tmp/4.log"; fail "disk full: exit $rc, expected 3"; }
grep -Eq "error: .*(history.csv: write failed|checkpoint.h5).*" "$tmp/4.log" \
  || { tail -3 "$tmp/4.log"; fail "disk full: the error does not name the file"; }
grep -E "^error" "$tmp/4.log" | head -2
restartable full
echo "ok: a full disk stops the run with an error naming the file; the last checkpoint restarts"
