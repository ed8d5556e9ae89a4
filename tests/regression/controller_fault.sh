#!/usr/bin/env bash
# Controller faults never stop the flow run: the closed loop (tests/data/channel_loop.toml) with
# the QP limited to one active-set change (control.qp_max_iterations = 1) fails the QP at some
# samples. The run completes (exit 0, one history row per step); each failed sample is recorded
# in control.csv (qp_status = max_iterations, event "... input held") and the input holds: the
# next sample's u equals this one's, always within [u_min, u_max].
source "$(dirname "$0")/common.bash" "$@"
cp "$src/tests/data/channel_loop.toml" "$tmp/loop.toml"
"$bin" run "$tmp/loop.toml" --out "$tmp/r" --set control.qp_max_iterations=1 > "$tmp/log" 2>&1 \
  || { tail -5 "$tmp/log"; fail "the run stopped (exit $?)"; }
/usr/bin/python3 - "$tmp/r" <<'PY' || exit 1
import csv, sys
d = sys.argv[1]
h = list(csv.DictReader(open(f"{d}/history.csv")))
c = list(csv.DictReader(open(f"{d}/control.csv")))
assert len(h) == 25, f"{len(h)} history rows, expected 25"
failed = [k for k, r in enumerate(c) if r["qp_status"] == "max_iterations"]
assert failed, "no QP failed: the fault was not injected"
for k in failed:
    assert "input held" in c[k]["event"], c[k]["event"]
    if k + 1 < len(c):
        assert float(c[k + 1]["u"]) == float(c[k]["u"]), f"sample {k}: input not held"
assert all(0.0 <= float(r["u"]) <= 0.5 for r in c), "u outside [0, 0.5]"
assert all(r["event"] == "" for k, r in enumerate(c) if k not in failed and r["qp_status"] == "optimal")
print(f"ok: {len(failed)} of {len(c)} samples with a failed QP, input held, run completed")
PY
