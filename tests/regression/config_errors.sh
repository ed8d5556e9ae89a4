#!/usr/bin/env bash
# Every config error path: the documented message, exit code 2, and nothing written.
#   config_errors.sh BLEEDFOIL_BINARY SOURCE_DIR
set -u
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; passes=0

expect() {  # expect NAME "expected substring" -- command...
  local name=$1 want=$2; shift 3
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL $name: exit code $rc, expected 2"; echo "$out"; fails=$((fails+1)); return; fi
  if ! grep -qF -- "$want" <<<"$out"; then echo "FAIL $name: message lacks: $want"; echo "got: $out"; fails=$((fails+1)); return; fi
  if [ -e "$tmp/out" ]; then echo "FAIL $name: output directory was written"; fails=$((fails+1)); rm -rf "$tmp/out"; return; fi
  passes=$((passes+1))
}

good='[case]
mode = "steady"
name = "t"'
printf '%s\nnmae = "x"\n' "$good" >"$tmp/unknown.toml"
expect unknown_key "unknown.toml:4:1: case.nmae: unknown key" -- "$bin" mesh "$tmp/unknown.toml" --out "$tmp/out"
printf '[case]\nnmae = "t"\n' >"$tmp/misspelt.toml"
expect misspelling "case.name: required key is missing (is 'nmae' a misspelling of it?)" -- "$bin" mesh "$tmp/misspelt.toml" --out "$tmp/out"
printf '[case]\nname = 3\n' >"$tmp/type.toml"
expect wrong_type "type.toml:2:8: case.name: expected a string, got a integer" -- "$bin" mesh "$tmp/type.toml" --out "$tmp/out"
printf '[case\nname = 3\n' >"$tmp/malformed.toml"
expect malformed "malformed.toml:1:" -- "$bin" mesh "$tmp/malformed.toml" --out "$tmp/out"
expect missing_file "$tmp/nope.toml: cannot open the configuration file" -- "$bin" mesh "$tmp/nope.toml" --out "$tmp/out"
printf '%s\n' "$good" >"$tmp/good.toml"
expect bad_set "--set case: expected key.path=value" -- "$bin" mesh "$tmp/good.toml" --set case --out "$tmp/out"
expect set_unknown "--set case.nam=x: case.nam: unknown key (did you mean 'name'?)" -- "$bin" run "$tmp/good.toml" --set case.nam=x --out "$tmp/out"
full="$2/cases/naca4412-bleed/quick-open.toml"
expect bad_threads "--threads: Value 0 not in range 1 to 1024" -- "$bin" run "$full" --threads 0 --out "$tmp/out"
expect unknown_option "The following arguments were not expected: 2 --thread" -- "$bin" run "$full" --thread 2 --out "$tmp/out"
expect unknown_command "A subcommand is required" -- "$bin" frob
expect out_of_range "--set mesh.level=9: mesh.level: value 9 is out of range; allowed: [0, 3]" -- "$bin" mesh "$full" --set mesh.level=9 --out "$tmp/out"
expect bad_choice "flow.physics: unknown value \"ranse\"" -- "$bin" check "$full" --set flow.physics=ranse
expect interpolate_alone "initial.mesh: needs from_case (the case whose flow is interpolated); allowed: set initial.from_case" -- "$bin" check "$2/cases/naca4412-bleed/open.toml" --set initial.from_case=
expect interpolate_value "initial.mesh: unknown value \"nearest\"" -- "$bin" check "$2/cases/naca4412-bleed/open.toml" --set initial.mesh=nearest
expect unmapped_tag "channel_aft" -- "$bin" check "$full" --set bc.channel_aft.type=wal
expect point_vortex_unsteady "bc.farfield.point_vortex: the point-vortex far field takes the lift of the current steady iterate; unsteady runs do not feed it; allowed: false in unsteady mode" -- "$bin" run "$full" --set bc.farfield.point_vortex=true --out "$tmp/out"
expect point_vortex_relaxation "bc.farfield.point_vortex_relaxation: value 0 is out of range; allowed: (0, 1]" -- "$bin" run "$2/cases/verification/naca0012_225x65.toml" --set bc.farfield.point_vortex_relaxation=0 --out "$tmp/out"
sed 's/^\[bc.farfield\]/[bc.far]/' "$full" > "$tmp/badtag.toml"
expect tag_not_in_mesh "far" -- "$bin" mesh "$tmp/badtag.toml" --out "$tmp/out"
# The closed loop: a controller needs the plunge and a setpoint; a setpoint needs a controller.
loop="$2/cases/naca4412-bleed/quick-pcaci.toml"
sed -e '/^r_in = /d' -e '/^r_out = /d' -e 's/^type = "blended_plunge"/type = "none"/' "$loop" > "$tmp/noplunge.toml"
expect control_without_plunge 'control: the controller drives the bleed channel: it needs motion.type = "blended_plunge", not "none"' -- "$bin" run "$tmp/noplunge.toml" --out "$tmp/out"
sed '/^\[setpoint\]/,$d' "$loop" > "$tmp/nosetpoint.toml"
expect control_without_setpoint "setpoint: a [control] case needs a [setpoint] table" -- "$bin" run "$tmp/nosetpoint.toml" --out "$tmp/out"
sed '/^\[control\]/,/^\[setpoint\]/{/^\[setpoint\]/!d}' "$loop" > "$tmp/nocontrol.toml"
expect setpoint_without_control "setpoint: only with a [control] section" -- "$bin" run "$tmp/nocontrol.toml" --out "$tmp/out"
expect setpoint_kind "setpoint.kind: unknown value" -- "$bin" run "$loop" --set setpoint.kind=ramp --out "$tmp/out"
echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
