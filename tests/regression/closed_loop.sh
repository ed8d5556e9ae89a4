#!/usr/bin/env bash
# The closed loop in the runner (tests/data/channel_loop.toml: a coarse NACA 4412 with the bleed
# channel, laminar, PCAC with variable-rate forgetting from t = 0.12, the channel moving):
#  1. u = u_init = 0 up to control.start_time, within [u_min, u_max] always; one control.csv row
#     per sample (every 2 steps); the sensor value in control.csv is the history's at that time.
#  2. 24 steps in one go equal 12 steps + --restart + 12 steps bit for bit, in history.csv and
#     control.csv (RLS updates with lambda < 1 on both sides of the restart; the uninterrupted run
#     writes no checkpoint at step 12 and keeps its factorization, the restart rebuilds it).
#  3. A restart whose [control] section changed is refused (exit 2, naming the file).
#  4. [initial] from_case: the runner produces the open-channel flow first (a sibling run
#     directory), starts at t = 0 from its final state, and reuses it the second time.
source "$(dirname "$0")/common.bash" "$@"
cp "$src/tests/data/channel_loop.toml" "$tmp/loop.toml"
run() { local log=$1; shift; "$bin" run "$@" > "$log" 2>&1 || { tail -5 "$log"; fail "run $*"; }; }
run "$tmp/full.log" "$tmp/loop.toml" --out "$tmp/full" --set output.newton_log=true --set output.checkpoint_every=1000
run "$tmp/p1.log" "$tmp/loop.toml" --out "$tmp/part" --set time.t_end=0.36
cp "$tmp/part/checkpoint.h5" "$tmp/half.h5"
run "$tmp/p2.log" "$tmp/loop.toml" --out "$tmp/part" --restart "$tmp/half.h5"
/usr/bin/python3 - "$tmp/full" "$tmp/part" <<'PY' || exit 1
import csv, math, sys
def rows(d, f):
    return list(csv.reader(open(f"{d}/{f}")))
h, c = rows(sys.argv[1], "history.csv"), rows(sys.argv[1], "control.csv")
H = h[0]; col = lambda name: [float(r[H.index(name)]) for r in h[1:]]
t, u, p = col("Cur_Time"), col("u"), col("p[sensor]")
assert len(h) == 26, f"history rows {len(h) - 1}, expected 25"
assert all(0.0 <= x <= 0.5 for x in u), "u outside [0, 0.5]"
assert all(x == 0.0 for x, tt in zip(u, t) if tt <= 0.12 + 1e-12), "u moved before start_time"
assert max(u) > 0.1, "the controller never moved the channel"
C = c[0]
assert len(c) == 14, f"control rows {len(c) - 1}, expected 13 (t = 0, 0.06, ..., 0.72)"
lam = [float(r[C.index("lambda")]) for r in c[1:]]
assert min(lam[1:6]) < 1 and min(lam[7:]) < 1, f"lambda < 1 on both sides of the restart: {lam}"
for r in c[1:]:
    k = int(r[0]); assert abs(float(r[1]) - 0.06 * k) < 1e-12
    assert float(r[C.index("y")]) == p[2 * k], f"sample {k}: y differs from the history"
for f in ("history.csv", "control.csv"):
    a, b = rows(sys.argv[1], f), rows(sys.argv[2], f)
    assert a[0] == b[0], f"{f}: headers differ"
    drop = a[0].index("Time(sec)") if "Time(sec)" in a[0] else None
    strip = lambda rr: [x[:drop] + x[drop + 1:] if drop is not None else x for x in rr[1:]]
    assert len(a) == len(b), f"{f}: {len(a)} vs {len(b)} rows"
    for i, (x, y) in enumerate(zip(strip(a), strip(b))):
        assert x == y, f"{f} row {i} differs:\n{x}\n{y}"
nl = list(csv.DictReader(open(f"{sys.argv[1]}/newton.csv")))
assert sorted({int(r["step"]) for r in nl}) == list(range(1, 25)), "newton.csv: not every step"
assert sum(int(r["gmres"]) for r in nl) == sum(col("Linear_Solver_Iterations")), "newton.csv GMRES"
s13 = [r for r in nl if r["step"] == "13" and r["iteration"] != "0"]
assert s13 and s13[0]["refactored"] == "0", "the uninterrupted run refactored at step 13 (the restart step): the comparison would not test the kept factorization"
print(f"ok: 24 steps = 12 + restart + 12 to the last digit; u in [{min(u)}, {max(u)}]; "
      f"lambda min {min(lam):.4f}")
PY
out=$("$bin" run "$tmp/loop.toml" --out "$tmp/other" --set control.horizon=12 --restart "$tmp/half.h5" 2>&1)
rc=$?
[ $rc -eq 2 ] || { echo "$out"; fail "changed [control]: exit $rc, expected 2"; }
echo "$out" | grep -q "half.h5.*control" || { echo "$out"; fail "message does not name the file and [control]"; }
echo "ok: changed controller refused: $(echo "$out" | tail -1)"
# [initial] from_case.
sed -e '/^\[control\]/,$d' -e 's/^name = "channel-loop"/name = "channel-open"/' -e 's/^t_end = .*/t_end = 0.12/' \
  "$tmp/loop.toml" > "$tmp/open.toml"
printf '\n[output]\nfields = false\n' >> "$tmp/open.toml"
cp "$tmp/loop.toml" "$tmp/ctl.toml"
printf '\n[initial]\nfrom_case = "open.toml"\n' >> "$tmp/ctl.toml"
run "$tmp/i1.log" "$tmp/ctl.toml" --out "$tmp/runs/ctl" --set time.t_end=0.18
grep -q "running .*open.toml" "$tmp/i1.log" || { cat "$tmp/i1.log"; fail "the open case was not run first"; }
[ -f "$tmp/runs/channel-open/checkpoint.h5" ] || fail "no runs/channel-open/checkpoint.h5"
run "$tmp/i2.log" "$tmp/ctl.toml" --out "$tmp/runs/ctl2" --set time.t_end=0.18
grep -q "running" "$tmp/i2.log" && { cat "$tmp/i2.log"; fail "the open case ran again"; }
/usr/bin/python3 - "$tmp/runs" <<'PY' || exit 1
import csv, sys
rd = lambda f: list(csv.reader(open(f)))
o, a, b = (rd(f"{sys.argv[1]}/{d}/history.csv") for d in ("channel-open", "ctl", "ctl2"))
p = lambda h, i: h[i + 1 if i >= 0 else i][h[0].index("p[sensor]")]
t = lambda h, i: float(h[i + 1][h[0].index("Cur_Time")])
assert t(a, 0) == 0.0 and abs(t(a, 6) - 0.18) < 1e-12, "times do not count from 0"
assert p(a, 0) == p(o, -1), f"first sensor value {p(a, 0)} is not the open run's last {p(o, -1)}"
strip = lambda h: [r[:-1] for r in h[1:]]
assert strip(a) == strip(b), "two runs from the same initial state differ"
print(f"ok: initial state from the open run (sensor {p(a, 0)}), reused on the second run")
PY
# [initial] mesh = "interpolate" and a chain of initial states: fine.toml (a finer surface
# spacing) starts from open.toml's final flow interpolated onto its mesh; ctl3.toml (fine's mesh)
# starts from fine.toml, so the runner produces open, then fine, then runs the loop. Without
# mesh = "interpolate" the other mesh is refused.
sed -e 's/^name = "channel-open"/name = "channel-fine"/' -e 's/^surface_spacing = 0.03/surface_spacing = 0.02/' \
  "$tmp/open.toml" > "$tmp/fine.toml"
printf '\n[initial]\nfrom_case = "open.toml"\nmesh = "interpolate"\n' >> "$tmp/fine.toml"
sed -e 's/^surface_spacing = 0.03/surface_spacing = 0.02/' "$tmp/loop.toml" > "$tmp/ctl3.toml"
printf '\n[initial]\nfrom_case = "fine.toml"\n' >> "$tmp/ctl3.toml"
run "$tmp/i3.log" "$tmp/ctl3.toml" --out "$tmp/runs/ctl3" --set time.t_end=0.06
grep -q "running .*fine.toml" "$tmp/i3.log" || { cat "$tmp/i3.log"; fail "fine.toml was not run first"; }
grep -q "interpolated onto this mesh's" "$tmp/i3.log" || { cat "$tmp/i3.log"; fail "no interpolation reported"; }
/usr/bin/python3 - "$tmp/runs" <<'PY' || exit 1
import csv, sys
rd = lambda f: list(csv.reader(open(f)))
o, f, c = (rd(f"{sys.argv[1]}/{d}/history.csv") for d in ("channel-open", "channel-fine", "ctl3"))
col = lambda h, name, i: float(h[i + 1 if i >= 0 else i][h[0].index(name)])
assert col(f, "Cur_Time", 0) == 0.0 and col(c, "Cur_Time", 0) == 0.0, "times do not count from 0"
# The interpolated forces: near the open run's last values (the interpolation error on the
# two meshes), but not equal (another mesh; the sensor's wall-layer cells are the same on both,
# so its value is only checked to be close).
for name, lo, hi in (("p[sensor]", 0.0, 2e-2), ("CL", 1e-6, 5e-2), ("CD", 1e-6, 5e-2)):
    a, b = col(o, name, -1), col(f, name, 0)
    assert lo <= abs(a - b) < hi, f"{name}: open's last {a}, fine's first {b} (allowed |diff| {lo} .. {hi})"
assert col(c, "p[sensor]", 0) == col(f, "p[sensor]", -1), "ctl3 does not start from fine's last state"
print(f"ok: open -> fine (interpolated: CL {col(o, 'CL', -1)} -> {col(f, 'CL', 0)}, CD "
      f"{col(o, 'CD', -1)} -> {col(f, 'CD', 0)}) -> loop")
PY
cp "$tmp/loop.toml" "$tmp/ctl4.toml"
sed -i 's/^surface_spacing = 0.03/surface_spacing = 0.02/' "$tmp/ctl4.toml"
printf '\n[initial]\nfrom_case = "open.toml"\n' >> "$tmp/ctl4.toml"
out=$("$bin" run "$tmp/ctl4.toml" --out "$tmp/runs/ctl4" --set time.t_end=0.06 2>&1)
rc=$?
[ $rc -eq 2 ] || { echo "$out"; fail "another mesh without interpolate: exit $rc, expected 2"; }
echo "$out" | grep -q 'initial.from_case.*\[mesh\] section differs.*interpolate' || { echo "$out"; fail "message does not name [mesh] and the interpolate option"; }
echo "ok: another mesh without initial.mesh = \"interpolate\" refused"
# A plugged channel (mesh.channel.plug) from the open flow, interpolated: the producer's [bc]
# tables must be this case's, the extra [bc.channel_plug] is allowed (its mesh has that tag and
# the producer's has not); a changed [bc.channel_fore] is refused naming the table.
cp "$tmp/loop.toml" "$tmp/plug.toml"
sed -i -e 's/^name = "channel-loop"/name = "channel-plug"/' \
  -e 's/^\[mesh.channel\]/[mesh.channel]\nplug = true/' -e 's/^\[bc.farfield\]/[bc.channel_plug]\ntype = "wall"\n[bc.farfield]/' \
  "$tmp/plug.toml"
printf '\n[initial]\nfrom_case = "open.toml"\nmesh = "interpolate"\n' >> "$tmp/plug.toml"
run "$tmp/i5.log" "$tmp/plug.toml" --out "$tmp/runs/plug" --set time.t_end=0.06
grep -q "channel plugged" "$tmp/i5.log" || { cat "$tmp/i5.log"; fail "the plug was not reported"; }
grep -q "Bleed_Mdot" "$tmp/runs/plug/history.csv" && fail "a plugged channel wrote bleed-flow columns"
echo "ok: plugged channel started from the open flow (interpolated)"
sed -i '/^\[bc.channel_fore\]/{n;s/type = "wall"/type = "symmetry"/}' "$tmp/plug.toml"
out=$("$bin" run "$tmp/plug.toml" --out "$tmp/runs/plug2" --set time.t_end=0.06 2>&1)
rc=$?
[ $rc -eq 2 ] || { echo "$out"; fail "changed [bc.channel_fore]: exit $rc, expected 2"; }
echo "$out" | grep -q 'initial.from_case.*\[bc.channel_fore\] table differs' || { echo "$out"; fail "message does not name [bc.channel_fore]"; }
echo "ok: a changed producer boundary table refused"
