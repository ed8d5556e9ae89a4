#!/usr/bin/env bash
# [initial] fields in steady mode: a solve starts from the field file of an earlier run on the
# same mesh (here TMR's NACA 0012 113x33 at alpha = 10 deg with the plain Roe flux, from the
# converged flow with Rieper's low-Mach fix) and needs fewer pseudo-time steps than from the
# freestream (measured: 30 against 48; 30 against 87 with the solver before session 30), to the
# same forces, its 10 orders counted from the freestream's density residual; a file of another
# mesh, a missing file and the key in an unsteady case are clear input errors (exit code 2).
source "$(dirname "$0")/common.bash" "$@"
airfoil="$src/cases/verification/naca0012_225x65.toml"
grid="$src/../shared/data/tmr/naca0012_113x33.msh"
run() { "$bin" run "$airfoil" --set mesh.file="$grid" --set steady.max_iterations=150 "$@"; }
run --out "$tmp/rieper" > "$tmp/rieper.log" 2>&1 || fail "Rieper run: $(tail -3 "$tmp/rieper.log")"
fields=$(ls "$tmp"/rieper/flow_*.h5 | grep -v topology | tail -1)
[ -f "$fields" ] || fail "no field file in $tmp/rieper"
run --set numerics.low_mach_fix=none --set output.fields=false --out "$tmp/free" \
  > "$tmp/free.log" 2>&1 || fail "plain Roe from the freestream: $(tail -3 "$tmp/free.log")"
run --set numerics.low_mach_fix=none --set output.fields=false --set initial.fields="$fields" \
  --out "$tmp/cont" > "$tmp/cont.log" 2>&1 || fail "plain Roe from Rieper: $(tail -3 "$tmp/cont.log")"
grep -q "^initial state: $fields (orders counted from the freestream" "$tmp/cont.log" ||
  fail "the start file is not reported: $(head -3 "$tmp/cont.log")"
/usr/bin/python3 - "$tmp" <<'PY' || fail "continuation"
import csv, sys
d = sys.argv[1]
def res(run):
    hist = list(csv.DictReader(open(f"{d}/{run}/history.csv")))
    total = [r for r in csv.DictReader(open(f"{d}/{run}/forces.csv")) if r["tag"] == "total"][0]
    return int(hist[-1]["Inner_Iter"]), float(hist[-1]["Relative_Drop"]), float(total["CL"]), float(total["CD"])
(nf, df, clf, cdf), (nc, dc, clc, cdc) = res("free"), res("cont")
assert df <= 1e-10 and dc <= 1e-10, f"drops {df}, {dc}"
assert nc < nf, f"from the Rieper flow: {nc} steps, from the freestream {nf}"
assert abs(clc - clf) <= 1e-6 * abs(clf), f"CL {clc} against {clf}"
assert abs(cdc - cdf) <= 1e-6 * cdf, f"CD {cdc} against {cdf}"
print(f"ok: {nc} steps from the Rieper flow against {nf} from the freestream; CL {clc:.6f}, CD {cdc:.6f}")
PY
# Another mesh: the 225x65 grid with the 113x33 fields.
"$bin" run "$airfoil" --set initial.fields="$fields" \
  --out "$tmp/bad" > "$tmp/bad.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "fields of another mesh: exit code $rc, expected 2"
grep -q "(initial.fields): .*not this mesh" "$tmp/bad.log" || fail "no 'not this mesh' error: $(cat "$tmp/bad.log")"
# A missing file.
run --set initial.fields="$tmp/none.h5" --out "$tmp/bad2" > "$tmp/bad2.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "missing file: exit code $rc, expected 2"
grep -q "initial.fields" "$tmp/bad2.log" || fail "the missing-file error does not name the key: $(cat "$tmp/bad2.log")"
# Unsteady mode does not take the key.
"$bin" check "$src/cases/verification/cylinder_re100.toml" --set initial.fields="$fields" \
  > "$tmp/bad3.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "unsteady case with initial.fields: exit code $rc, expected 2"
grep -q "initial.fields" "$tmp/bad3.log" || fail "$(cat "$tmp/bad3.log")"
echo "ok: input errors named"
