#!/usr/bin/env bash
# SIGKILL at a random moment of a closed-loop run (tests/data/channel_loop.toml, fields every 2
# steps, checkpoint every 4) leaves every output readable: history.csv and control.csv hold whole
# rows (a torn last row at most), the field series' XDMF and HDF5 files open, and checkpoint.h5
# continues the run (--restart) to the end with one row per step and per sample.
source "$(dirname "$0")/common.bash" "$@"
cp "$src/tests/data/channel_loop.toml" "$tmp/loop.toml"
opts=(--set output.fields=true --set output.fields_every=2 --set output.checkpoint_every=4)
"$bin" run "$tmp/loop.toml" --out "$tmp/r" "${opts[@]}" > "$tmp/run.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do [ -f "$tmp/r/checkpoint.h5" ] && break; sleep 0.05; done
[ -f "$tmp/r/checkpoint.h5" ] || { kill -9 $pid; cat "$tmp/run.log"; fail "no checkpoint written"; }
delay=$(awk -v r=$RANDOM 'BEGIN { printf "%.2f", (r % 150) / 100 }')
sleep "$delay"
kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
step=$(grep -c "^step" "$tmp/run.log")
echo "killed after ${delay} s past the first checkpoint ($step progress lines)"
/usr/bin/python3 - "$tmp/r" <<'PY' || exit 1
import csv, sys, xml.etree.ElementTree as ET
from pathlib import Path
import h5py
d = Path(sys.argv[1])
for f in ("history.csv", "control.csv"):
    rows = list(csv.reader(open(d / f)))
    n = len(rows[0])
    whole = [r for r in rows[1:] if len(r) == n]
    assert len(rows) - 1 - len(whole) <= 1, f"{f}: more than one torn row"
    assert whole, f"{f}: no complete row"
    text = {rows[0].index(c) for c in ("qp_status", "event") if c in rows[0]}
    for r in whole: [float(x) for i, x in enumerate(r) if i not in text]
for x in d.glob("*.xmf"):
    root = ET.parse(x).getroot()
    for item in root.iter("DataItem"):
        if item.get("Format") == "HDF":
            h5, path = item.text.strip().split(":")
            with h5py.File(d / h5, "r") as h: assert path in h, f"{x.name}: {item.text} missing"
with h5py.File(d / "checkpoint.h5", "r") as h: step = int(h["/state/step"][0])
print(f"ok: outputs readable; checkpoint at step {step}")
PY
"$bin" run "$tmp/loop.toml" --out "$tmp/r" "${opts[@]}" --restart "$tmp/r/checkpoint.h5" > "$tmp/restart.log" 2>&1 || { tail -5 "$tmp/restart.log"; fail "restart after SIGKILL"; }
/usr/bin/python3 - "$tmp/r" <<'PY' || exit 1
import csv, sys
d = sys.argv[1]
h = list(csv.reader(open(f"{d}/history.csv"))); c = list(csv.reader(open(f"{d}/control.csv")))
steps = [int(float(r[0])) for r in h[1:]]; samples = [int(r[0]) for r in c[1:]]
assert steps == list(range(25)), f"history steps after restart: {steps}"
assert samples == list(range(13)), f"control samples after restart: {samples}"
print("ok: the restart from the surviving checkpoint completed the run (25 rows, 13 samples)")
PY
