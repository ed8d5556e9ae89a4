#!/usr/bin/env bash
# TMR NACA 4412 trailing-edge separation runs (docs/verification-targets.md section 3), one
# thread each: TMR's 225x65 grid and that grid split once (449x129 nodes, 57,344 cells, new wall
# nodes projected onto the sharp-trailing-edge NACA 4412), alpha = 13.87 deg, against CFL3D on
# 897x257 (CL 1.7210, CD 0.02861).
# Usage: tools/naca4412_study.sh OUT_DIR BLEEDFOIL_BINARY  (outputs: tools/steady_study_lib.sh)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=tools/steady_study_lib.sh
. "$here/tools/steady_study_lib.sh"
study_begin "$1" "$2"
case_file=$here/cases/verification/naca4412_225x65.toml
study_run "$case_file" g225 --set steady.max_iterations=200
study_run "$case_file" g449 --set mesh.split=1 --set mesh.import_body=naca \
  --set steady.max_iterations=200
