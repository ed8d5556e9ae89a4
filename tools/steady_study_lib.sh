# Shared by the steady verification studies (tools/naca0012_study.sh, naca4412_study.sh,
# naca4412_grid_study.sh); their reports read the results with tools/steady_study.py. Source it,
# then call
#   study_begin OUT_DIR BLEEDFOIL        (once: where the runs go, which binary)
#   study_run CASE_FILE NAME [--set key=value ...]
# One thread, no field output. Writes OUT_DIR/NAME/ (forces.csv, surface.csv, history.csv),
# OUT_DIR/NAME.log, OUT_DIR/NAME.time (wall seconds, bash's clock) and OUT_DIR/NAME.rc
# (0 converged, 3 not: the forces of the last iterate are still written and the reports say so).
# Any other exit code stops the study.
study_begin() {
  study_out=$1
  study_bin=$2
  mkdir -p "$study_out"
}

study_run() {
  local case_file=$1 name=$2
  shift 2
  local out=$study_out t0=$SECONDS rc=0
  OMP_NUM_THREADS=1 "$study_bin" run "$case_file" --set output.fields=false "$@" \
    --out "$out/$name" > "$out/$name.log" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 3 ]; then
    echo "study: run $name failed with exit code $rc (see $out/$name.log)" >&2
    exit 1
  fi
  echo $((SECONDS - t0)) > "$out/$name.time"
  echo "$rc" > "$out/$name.rc"
  tail -n 2 "$out/$name.log"
}
