#!/usr/bin/env bash
# A step that fails after its halvings stops the run with exit code 3 and a message naming the
# step's time, the reason and the worst cell with its centroid; the last good state is kept as
# checkpoint.h5 (it restarts) and the failed state is written as a diagnostic field output
# (failed.xmf + HDF5) with the residual, an admissibility flag and the worst cell marked.
# The failure is forced: Newton may take one iteration per step but must drop the residual by
# ten orders, which no step can.
source "$(dirname "$0")/common.bash" "$@"
cp "$src/tests/data/square_unsteady.toml" "$src/tests/data/square_v41.msh" "$tmp/"
"$bin" run "$tmp/square_unsteady.toml" --out "$tmp/run" --set time.newton.max_iterations=1 \
  --set time.newton.orders=10 --set time.max_halvings=1 > "$tmp/log" 2>&1
rc=$?
cat "$tmp/log" | tail -6
[ $rc -eq 3 ] || fail "exit $rc, expected 3"
grep -q "error: time step from t = 0 (dt = 0.05) failed after 1 halvings" "$tmp/log" || fail "no step/time in the message"
grep -Eq "largest density residual \([0-9.e+-]+ per unit area\) at cell [0-9]+ at \(" "$tmp/log" \
  || fail "the worst cell and its location are not named"
grep -q "wrote the last good state (step 0, t = 0)" "$tmp/log" || fail "no last good state"
grep -q "wrote the failed state (t = 0.025) to .*failed.xmf" "$tmp/log" || fail "no failed-state output"
[ -f "$tmp/run/checkpoint.h5" ] || fail "no checkpoint"
/usr/bin/python3 - "$tmp/run" <<'PY' || exit 1
import sys, re, h5py, numpy as np, xml.etree.ElementTree as ET
run = sys.argv[1]
x = ET.parse(f"{run}/failed.xmf")
files = sorted({re.sub(r":.*", "", d.text.strip()) for d in x.iter("DataItem") if d.text and ".h5:" in d.text})
assert files, "failed.xmf names no HDF5 file"
names = [a.get("Name") for a in x.iter("Attribute")]
for n in ("Density", "Pressure", "Density_Residual", "Admissible", "Worst_Cell"):
    assert n in names, (n, names)
with h5py.File(f"{run}/{[f for f in files if 'topology' not in f][0]}", "r") as h:
    cells = h["/cells"]
    worst = np.asarray(cells["Worst_Cell"]).ravel()
    res = np.asarray(cells["Density_Residual"]).ravel()
    assert worst.sum() == 1, worst.sum()
    assert np.all(np.isfinite(res)) and res.max() > 0
    assert res.argmax() == worst.argmax(), (res.argmax(), worst.argmax())
print("ok: failed.xmf with", len(names), "cell fields; worst cell", int(worst.argmax()))
PY
# The last good checkpoint is usable: a restart with the default Newton settings runs to the end.
"$bin" run "$tmp/square_unsteady.toml" --out "$tmp/run" --restart "$tmp/run/checkpoint.h5" \
  > "$tmp/log2" 2>&1 || { tail -5 "$tmp/log2"; fail "restart from the last good state"; }
echo "ok: restarted from the last good state"
