#!/usr/bin/env bash
# Install what is missing, build Release in build/, run the test suite; then build with
# address+undefined sanitizers in build-asan/ and run the unit tests there.
#   tools/test.sh [ctest args...]      (BLEEDFOIL_NO_ASAN=1 skips the sanitizer pass)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export OPENBLAS_NUM_THREADS=1
"$here/tools/setup.sh" "$here/build"
(cd "$here/build" && ctest --output-on-failure -j2 "$@")
if [ "${BLEEDFOIL_NO_ASAN:-0}" != "1" ]; then
  # Only the unit-test executables are built with the sanitizers (the executable and the
  # verification programs are exercised in the Release pass above).
  units=(test_core test_mesh test_ale test_linalg test_io test_control test_flow test_app
         replay_config replay_gmsh replay_checkpoint)
  BLEEDFOIL_TARGETS="${units[*]}" "$here/tools/setup.sh" "$here/build-asan" -DBLEEDFOIL_SANITIZE=ON \
    -DBLEEDFOIL_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
  (cd "$here/build-asan" && ASAN_OPTIONS=detect_leaks=1 ctest --output-on-failure -j2 -L unit "$@")
fi
