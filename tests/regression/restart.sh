#!/usr/bin/env bash
# --restart continues a run bit for bit: 8 steps in one go equal 4 steps + restart + 4 steps
# (every history column except the wall time), on a moving mesh (analytic wave, BDF2, laminar).
# The uninterrupted run writes no checkpoint before its end (checkpoint_every = 1000) and keeps
# its preconditioner factorization through step 4; the restart rebuilds that factorization from
# the checkpoint's /policy datasets, so the continuation is exact (docs/time-and-ale.md).
# Also: a checkpoint of another mesh is refused with exit 2 and a message naming the file.
source "$(dirname "$0")/common.bash" "$@"
cp "$src/tests/data/square_unsteady.toml" "$src/tests/data/square_v41.msh" "$tmp/"
"$bin" run "$tmp/square_unsteady.toml" --out "$tmp/full" --set output.checkpoint_every=1000 --set output.newton_log=true > "$tmp/full.log" 2>&1 || { tail -5 "$tmp/full.log"; fail "full run"; }
"$bin" run "$tmp/square_unsteady.toml" --out "$tmp/part" --set time.t_end=0.2 > "$tmp/p1.log" 2>&1 || { tail -5 "$tmp/p1.log"; fail "first half"; }
cp "$tmp/part/checkpoint.h5" "$tmp/half.h5"
"$bin" run "$tmp/square_unsteady.toml" --out "$tmp/part" --restart "$tmp/half.h5" > "$tmp/p2.log" 2>&1 || { tail -5 "$tmp/p2.log"; fail "restart"; }
grep -q "restart: .* at step 4.*factorization rebuilt" "$tmp/p2.log" || { cat "$tmp/p2.log"; fail "restart message"; }
# The uninterrupted run did not refactor at step 5 (else the test proves nothing).
/usr/bin/python3 - "$tmp/full/newton.csv" <<'PY' || exit 1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
first5 = [r for r in rows if r["step"] == "5" and r["iteration"] != "0"]
assert first5 and first5[0]["refactored"] == "0", "the uninterrupted run refactored at step 5"
print("ok: step 5 of the uninterrupted run reuses the factorization of an earlier step")
PY
/usr/bin/python3 - "$tmp/full/history.csv" "$tmp/part/history.csv" <<'PY' || exit 1
import csv, sys
a = list(csv.reader(open(sys.argv[1]))); b = list(csv.reader(open(sys.argv[2])))
assert a[0] == b[0], "headers differ"
t = a[0].index("Time(sec)")
strip = lambda rows: [r[:t] + r[t + 1:] for r in rows[1:]]
assert len(a) == len(b) == 10, f"rows: {len(a)} vs {len(b)} (expected header + 9)"
for i, (x, y) in enumerate(zip(strip(a), strip(b))):
    assert x == y, f"row {i} differs:\n{x}\n{y}"
print("ok: 9 rows identical to the last digit")
PY
# A checkpoint of another mesh (split twice) is refused.
out=$("$bin" run "$tmp/square_unsteady.toml" --out "$tmp/other" --set mesh.split=2 --restart "$tmp/half.h5" 2>&1)
rc=$?
[ $rc -eq 2 ] || { echo "$out"; fail "foreign checkpoint: exit $rc, expected 2"; }
echo "$out" | grep -q "half.h5" || { echo "$out"; fail "message does not name the file"; }
echo "$out" | grep -qi "mesh" || { echo "$out"; fail "message does not say mesh"; }
echo "ok: foreign checkpoint refused: $(echo "$out" | tail -1)"
