#!/usr/bin/env bash
# TMR NACA 0012 validation runs (docs/verification-targets.md section 2), one thread each:
#   the 225x65 grid at alpha = 10 (the same-grid twin of CFL3D run with TMR's input) and at
#   alpha = 0 and 15 (for the figures),
#   the 225x65 grid split once (449x129 nodes, 57,344 cells, new wall nodes projected onto
#   TMR's scaled 0012) at alpha = 0, 10 and 15 (against CFL3D on 897x257).
# Usage: tools/naca0012_study.sh OUT_DIR BLEEDFOIL_BINARY
# Each run writes OUT_DIR/<name>/ (forces.csv, surface.csv, history.csv) and OUT_DIR/<name>.time
# (wall seconds of the run, from bash's clock) and OUT_DIR/<name>.rc (0 converged, 3 not: the
# forces of the last iterate are still written, and the report says so).
set -euo pipefail
out=$1
bin=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
case_file=$here/cases/verification/naca0012_225x65.toml
mkdir -p "$out"
run() {  # run NAME --set ...
  local name=$1
  shift
  local t0=$SECONDS
  local rc=0
  OMP_NUM_THREADS=1 "$bin" run "$case_file" --set output.fields=false "$@" --out "$out/$name" \
    > "$out/$name.log" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 3 ]; then
    echo "naca0012_study: run $name failed with exit code $rc (see $out/$name.log)" >&2
    exit 1
  fi
  echo $((SECONDS - t0)) > "$out/$name.time"
  echo "$rc" > "$out/$name.rc"
  tail -n 2 "$out/$name.log"
}
run g225-a10
for a in 0 15; do
  run "g225-a$a" --set "flow.alpha_deg=$a" --set steady.max_iterations=150
done
for a in 0 10 15; do
  run "g449-a$a" --set mesh.split=1 --set mesh.import_body=naca0012_tmr --set "flow.alpha_deg=$a" \
    --set steady.max_iterations=150
done
