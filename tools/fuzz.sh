#!/usr/bin/env bash
# Build the libFuzzer harnesses of tests/fuzz in build-fuzz/ (clang, ASan + UBSan, coverage
# instrumentation of every module) and run each one for SECONDS (default 600):
#   tools/fuzz.sh [SECONDS] [HARNESS...]        harnesses: config gmsh checkpoint (default: all)
# Each harness starts from its seed corpus tests/fuzz/corpus/<harness>/ and grows a working corpus
# in build-fuzz/fuzz/corpus/<harness>/ (kept between runs). Prints, per harness, the coverage
# (libFuzzer's final "cov:" and "ft:"), the corpus growth, the executions (and per second) and the
# peak RSS; a dictionary (see dict_for) guides the mutations. A crash, leak, timeout (10 s per
# input) or out-of-memory (2 GB) leaves its input in build-fuzz/fuzz/artifacts/<harness>/ and
# makes the script exit non-zero after the remaining harnesses ran.
# Environment: BLEEDFOIL_JOBS (build parallelism, default 2), BLEEDFOIL_FUZZ_ARGS (extra
# libFuzzer arguments).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$here/build-fuzz
seconds=${1:-600}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -eq 0 ] && harnesses=(config gmsh checkpoint)
case $seconds in
  '' | *[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, got '$seconds'" >&2; exit 2 ;;
esac
for h in "${harnesses[@]}"; do
  [ -f "$here/tests/fuzz/$h.cpp" ] || {
    echo "fuzz.sh: unknown harness '$h' (allowed: config gmsh checkpoint)" >&2; exit 2; }
done

if ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: installing clang (libFuzzer)"
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends clang >/dev/null
fi

if [ ! -f "$build/CMakeCache.txt" ]; then
  # OpenMP off: the harnesses are single-threaded and libomp is not needed.
  CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DBLEEDFOIL_FUZZ=ON -DBLEEDFOIL_TESTS=ON -DBLEEDFOIL_BENCH=OFF -DBLEEDFOIL_OPENMP=OFF \
    >"$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
  rm -f "$build.configure.log"
fi
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
ninja -C "$build" -j"${BLEEDFOIL_JOBS:-2}" "${targets[@]}"

# Dictionaries: tests/fuzz/<harness>.dict when there is one; the config harness gets one made
# from docs/config.md (generated from the parsers): every key, every choice word as a TOML
# string, every table header and a "#set key.path=" override prefix per key.
dict_for() {
  local h=$1
  if [ "$h" = config ]; then
    local out=$build/fuzz/config.dict
    awk -F'|' '
      function q(s) { gsub(/\\/, "\\\\", s); gsub(/"/, "\\\"", s); return "\"" s "\"" }
      /^## `\[/ { t = $0; sub(/^## `\[/, "", t); sub(/\]`.*/, "", t); sub(/<tag>/, "wall", t)
                  print q("[" t "]") }
      /^\| `/ {
        k = $2; gsub(/[ `]/, "", k); sub(/<tag>/, "wall", k); n = split(k, part, ".")
        print q(part[n]); print q("#set " k "=")
        ty = $3; gsub(/^ +| +$/, "", ty); al = $5
        if (ty == "string" && al !~ /any string/) {
          m = split(al, w, ",")
          for (i = 1; i <= m; i++) { x = w[i]; gsub(/^ +| +$/, "", x); print q("\"" x "\"") }
        }
      }' "$here/docs/config.md" | sort -u >"$out"
    echo "$out"
  elif [ -f "$here/tests/fuzz/$h.dict" ]; then
    echo "$here/tests/fuzz/$h.dict"
  fi
}

export OPENBLAS_NUM_THREADS=1
failed=0
summary=()
for h in "${harnesses[@]}"; do
  corpus=$build/fuzz/corpus/$h
  artifacts=$build/fuzz/artifacts/$h
  log=$build/fuzz/$h.log
  mkdir -p "$corpus" "$artifacts"
  seeds=$(find "$here/tests/fuzz/corpus/$h" -type f | wc -l)
  before=$(find "$corpus" -type f | wc -l)
  echo "== fuzz_$h: ${seconds} s, $seeds seed(s), working corpus $before unit(s)"
  dict=$(dict_for "$h")
  dict_arg=()
  [ -n "$dict" ] && dict_arg=(-dict="$dict")
  rc=0
  # shellcheck disable=SC2086
  "$build/fuzz/fuzz_$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict_arg[@]}" ${BLEEDFOIL_FUZZ_ARGS:-} \
    "$corpus" "$here/tests/fuzz/corpus/$h" >"$log" 2>&1 || rc=$?
  after=$(find "$corpus" -type f | wc -l)
  final=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$final")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$final")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
  # libFuzzer's own corpus (seeds + working corpus, after its reduction): at start and at the end.
  corp0=$(grep -E '^#[0-9]+[[:space:]]+INITED' "$log" | sed -n 's/.* corp: \([0-9]*\)\/.*/\1/p' | head -1)
  corp1=$(sed -n 's/.* corp: \([0-9]*\)\/.*/\1/p' <<<"$final")
  line="fuzz_$h: cov ${cov:-?} ft ${ft:-?}, corpus ${corp0:-?} -> ${corp1:-?} units"
  line="$line (working corpus $before -> $after files),"
  line="$line ${execs:-?} executions (${rate:-?}/s), peak RSS ${rss:-?} MB"
  if [ "$rc" -ne 0 ]; then
    failed=1
    line="$line, FAILED (exit $rc): see $log"
    echo "-- fuzz_$h failed; the report (stack of the crash) is in $log:"
    grep -E 'ERROR: |SUMMARY: |fuzz_[a-z]+: |Test unit written|#[0-9]+ in ' "$log" | head -40 || true
  fi
  echo "$line"
  summary+=("$line")
done
echo "== summary"
printf '%s\n' "${summary[@]}"
exit "$failed"
