# Shared by the steady verification studies (tools/naca0012_study.sh, naca4412_study.sh,
# naca4412_grid_study.sh);
# source it, then call
#   study_run OUT_DIR BLEEDFOIL CASE_FILE NAME [--set key=value ...]
# One thread, no field output. Writes OUT_DIR/NAME/ (forces.csv, surface.csv, history.csv),
# OUT_DIR/NAME.log, OUT_DIR/NAME.time (wall seconds, bash's clock) and OUT_DIR/NAME.rc
# (0 converged, 3 not: the forces of the last iterate are still written and the reports say so).
# Any other exit code stops the study.
study_run() {
  local out=$1 bin=$2 case_file=$3 name=$4
  shift 4
  local t0=$SECONDS rc=0
  OMP_NUM_THREADS=1 "$bin" run "$case_file" --set output.fields=false "$@" --out "$out/$name" \
    > "$out/$name.log" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 3 ]; then
    echo "study: run $name failed with exit code $rc (see $out/$name.log)" >&2
    exit 1
  fi
  echo $((SECONDS - t0)) > "$out/$name.time"
  echo "$rc" > "$out/$name.rc"
  tail -n 2 "$out/$name.log"
}
