#!/usr/bin/env bash
# The laminar cylinder at Re = 100 on two meshes (levels 0 and 1) and two time steps (0.1, 0.05):
# four runs of cases/verification/cylinder_re100.toml into OUT/l<level>-dt<dt>/, two at a time
# (one thread each, bleedfoil's default). tools/verify_cylinder.py reads them (tools/verify.sh cylinder does both).
#   tools/cylinder_study.sh OUT [BINARY]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:?usage: tools/cylinder_study.sh OUT [BINARY]}
bin=${2:-$here/build/bleedfoil}
run() {  # run LEVEL DT
  local d=$out/l$1-dt$2
  "$bin" run "$here/cases/verification/cylinder_re100.toml" --out "$d" \
    --set mesh.level="$1" --set time.dt="$2" > "$d.log" 2>&1
}
mkdir -p "$out"
pids=()
for cfg in "0 0.1" "0 0.05" "1 0.1" "1 0.05"; do
  run $cfg &
  pids+=($!)
  if [ ${#pids[@]} -eq 2 ]; then wait "${pids[0]}"; pids=("${pids[1]}"); fi
done
rc=0
for p in "${pids[@]}"; do wait "$p" || rc=1; done
exit $rc
