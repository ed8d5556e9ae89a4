#!/usr/bin/env bash
# The laminar cylinder at Re = 100 (cases/verification/cylinder_re100.toml), runs into
# OUT/l<level>-dt<dt>/ with logs OUT/l<level>-dt<dt>.log, two at a time (one thread each,
# bleedfoil's default):
#   phase 1, from the impulsive start, 200 time units: level 1 at dt 0.05 | level 1 at dt 0.1,
#            then level 0 at dt 0.1 (the last two are the coarse references of the table);
#   phase 2, level 2 (144,230 cells) at dt 0.05 | at dt 0.1, 100 time units each, started from
#            the final level-1 dt-0.05 flow interpolated onto level 2 ([initial] mesh =
#            "interpolate"), which skips the ~110 time units the shedding takes to grow.
# tools/verify_cylinder.py reads them (tools/verify.sh cylinder does both).
#   tools/cylinder_study.sh OUT [BINARY]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:?usage: tools/cylinder_study.sh OUT [BINARY]}
bin=${2:-$here/build/bleedfoil}
out=$(mkdir -p "$out" && cd "$out" && pwd)
case_file=$here/cases/verification/cylinder_re100.toml
run() {  # run LEVEL DT [--set ...]
  local d=$out/l$1-dt$2
  local level=$1 dt=$2
  shift 2
  rm -rf "$d"
  "$bin" run "$case_file" --out "$d" --set mesh.level="$level" --set time.dt="$dt" "$@" \
    > "$d.log" 2>&1
}
from_level1() {  # from_level1 DT: level 2 from the level-1 dt-0.05 flow
  run 2 "$1" --set time.t_end=100 --set initial.from_case="$case_file" \
    --set initial.mesh=interpolate --set initial.checkpoint="$out/l1-dt0.05/checkpoint.h5"
}
rc=0
run 1 0.05 &
fine=$!
{ run 1 0.1 && run 0 0.1; } &
coarse=$!
wait $fine || rc=1
if [ $rc = 0 ]; then
  from_level1 0.05 &
  l2a=$!
  wait $coarse || rc=1
  from_level1 0.1 || rc=1
  wait $l2a || rc=1
else
  wait $coarse || true
fi
exit $rc
