#!/usr/bin/env bash
# Install what is missing, build Release in build/, then run a case.
#   tools/run.sh [CASE.toml] [extra bleedfoil run options]
# No argument: the headline case, cases/naca4412-bleed/pcaci.toml.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/tools/setup.sh" "$here/build"
export OPENBLAS_NUM_THREADS=1
# One OpenMP thread unless asked otherwise: on this 2-core machine two threads were not faster on
# the level-0 bleed case (first Newton iterate 2.19 s against 1.68 s), and the impulsive first step
# took 395 s against 22.6 s (docs/time-and-ale.md).
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
case_file=${1:-$here/cases/naca4412-bleed/pcaci.toml}
shift || true
name=$(basename "$(dirname "$case_file")")-$(basename "$case_file" .toml)
out=$here/runs/$name
exec "$here/build/bleedfoil" run "$case_file" --out "$out" "$@"
