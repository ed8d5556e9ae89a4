#!/usr/bin/env bash
# TMR NACA 0012 validation runs (docs/verification-targets.md section 2), one thread each:
#   the 225x65 grid at alpha = 10 (the same-grid twin of CFL3D run with TMR's input) and at
#   alpha = 0 and 15 (for the figures),
#   the 225x65 grid split once (449x129 nodes, 57,344 cells, new wall nodes projected onto
#   TMR's scaled 0012) at alpha = 0, 10 and 15 (against CFL3D on 897x257).
# Usage: tools/naca0012_study.sh OUT_DIR BLEEDFOIL_BINARY  (outputs: tools/steady_study_lib.sh)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=tools/steady_study_lib.sh
. "$here/tools/steady_study_lib.sh"
study_begin "$1" "$2"
case_file=$here/cases/verification/naca0012_225x65.toml
study_run "$case_file" g225-a10
for a in 0 15; do
  study_run "$case_file" "g225-a$a" --set "flow.alpha_deg=$a" --set steady.max_iterations=150
done
for a in 0 10 15; do
  study_run "$case_file" "g449-a$a" --set mesh.split=1 --set mesh.import_body=naca0012_tmr \
    --set "flow.alpha_deg=$a" --set steady.max_iterations=150
done
