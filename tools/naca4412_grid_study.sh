#!/usr/bin/env bash
# Steady grid-convergence runs of the plant's airfoil without its channel (issue 3, item 4):
# cases/verification/naca4412_re1e5.toml on levels 0, 1 and 2 of our mesher, one thread each.
# Usage: tools/naca4412_grid_study.sh OUT_DIR BLEEDFOIL_BINARY  (outputs: tools/steady_study_lib.sh)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=tools/steady_study_lib.sh
. "$here/tools/steady_study_lib.sh"
study_begin "$1" "$2"
for level in 0 1 2; do
  study_run "$here/cases/verification/naca4412_re1e5.toml" "l$level" --set "mesh.level=$level"
done
