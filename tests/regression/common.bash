# Common set-up of the regression scripts, sourced as their first command:
#   source "$(dirname "$0")/common.bash" "$@"
# (not a test itself: CMake registers tests/regression/*.sh only). Arguments: the bleedfoil
# binary and the source directory. Gives $bin, $src, a scratch directory $tmp removed on exit,
# one OpenMP/BLAS thread (deterministic and fast on the 2-core machine), and fail MESSAGE.
set -u
bin=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
fail() {
  echo "FAIL: $*"
  exit 1
}

# steady_run DIR ARGS...: run a steady case into DIR (log in DIR.log) and fail unless it exited
# cleanly and printed "converged after". Read its figures with tests/regression/steady_result.py.
steady_run() {
  local out=$1
  shift
  "$bin" run "$@" --out "$out" > "$out.log" 2>&1 || fail "run exited non-zero: $(tail -5 "$out.log")"
  grep -q "^converged after" "$out.log" || fail "not converged: $(tail -3 "$out.log")"
}
