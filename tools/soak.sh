#!/usr/bin/env bash
# Soak test (issue 7): STEPS flow steps of the quick PCACi case with random (seeded) setpoint
# steps, run twice from the same initial flow:
#   full/       uninterrupted;
#   restarted/  stopped and continued with --restart every EVERY steps.
# Checks that the restarted history.csv and control.csv equal the uninterrupted ones (every
# column except the wall time "Time(sec)"), and reports the resident memory of the uninterrupted
# run over time (sampled from /proc every 10 s into full/rss.csv) and the peak RSS of every
# restarted segment. Memory counts as flat when the RSS at the end exceeds the RSS after the
# first segment by less than 5 % (+ 8 MiB for allocator slack). The uninterrupted run writes no
# checkpoint before its end (output.checkpoint_every = STEPS): it keeps its preconditioner
# factorization across the restart steps, while every restarted segment rebuilds the one its
# checkpoint kept (/policy/preconditioner), so equality tests exactly that.
#
# usage: tools/soak.sh [STEPS=5000] [SEED=1] [EVERY=500] [OUT=runs/soak]
#        tools/soak.sh --compare [OUT=runs/soak]
# SOAK_SECONDS=N (environment) stops both runs with SIGTERM after N seconds and compares the
# steps both reached; --compare only compares what OUT holds (e.g. after the runs were stopped).
# A partial comparison says so and how many steps it covers.
# The two runs go in parallel (one core each, OMP_NUM_THREADS=1). The initial flow is
# runs/naca4412-bleed-quick-open/checkpoint.h5, produced first when it is missing.
# Results: OUT/summary.txt; exit 0 when both checks hold, 1 when a check fails or a run fails (the
# steps both runs reached are still compared and reported).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
compare_only=0
if [ "${1:-}" = "--compare" ]; then compare_only=1; shift; set -- "" "" "" "${1:-}"; fi
steps=${1:-5000}
seed=${2:-1}
every=${3:-500}
out=$(realpath -m "${4:-$here/runs/soak}")
bin=$here/build/bleedfoil
py=/usr/bin/python3
summary() {
  $py - "$out" "$steps" "$1" <<'PY' | tee "$out/summary.txt"
import csv, re, sys
out, steps, wall = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
try:
    steps = round(float(re.search(r'(?m)^t_end = (.*)$', open(f"{out}/soak.toml").read()).group(1)) / 0.03)
except Exception:
    pass
ok = True
def table(path):
    rows = list(csv.reader(open(path)))
    head = rows[0]
    drop = head.index("Time(sec)") if "Time(sec)" in head else None
    return head, [[v for i, v in enumerate(r) if i != drop] for r in rows[1:] if len(r) == len(head)]
n_common = None
for name in ("history.csv", "control.csv"):
    ha, a = table(f"{out}/full/{name}")
    hb, b = table(f"{out}/restarted/{name}")
    n = min(len(a), len(b))
    same = ha == hb and a[:n] == b[:n]
    diff = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), None)
    print(f"{name}: {len(a)} rows uninterrupted, {len(b)} restarted; the first {n}: "
          + ("identical (all columns but Time(sec))" if same else f"DIFFERENT from row {diff}"))
    ok &= same
    if name == "history.csv":
        n_common = n - 1  # steps 1..n-1 after row 0
partial = n_common < steps
print(f"steps compared: {n_common} of {steps}" + (" (PARTIAL: the runs were stopped before the end)" if partial else ""))
# Restart steps where the uninterrupted run reused a factorization made before the restart (its
# step s + 1 made none): there equality needs the checkpoint's kept factorization.
try:
    hist = list(csv.DictReader(open(f"{out}/full/history.csv")))
    segs = list(csv.DictReader(open(f"{out}/restarted/segments.csv")))
    rs = [int(x["last_step"]) for x in segs[:-1] if int(x["last_step"]) + 1 < len(hist)]
    kept = [s for s in rs if int(hist[s + 1]["Factorizations"]) == 0]
    print(f"restart steps: {len(rs)}; at {len(kept)} of them the uninterrupted run kept an earlier "
          f"factorization ({', '.join(map(str, kept)) or 'none'})")
except (OSError, KeyError, ValueError) as e:
    print(f"restart steps: not determined ({e})")
rss = list(csv.DictReader(open(f"{out}/full/rss.csv")))
seg = list(csv.DictReader(open(f"{out}/restarted/segments.csv")))
if rss:
    first_seg = int(seg[0]["last_step"]) if seg else 0
    base = next((r for r in rss if int(r["rows"]) >= first_seg), rss[-1])
    end = rss[-1]
    grow = int(end["VmRSS_kB"]) - int(base["VmRSS_kB"])
    flat = int(end["VmRSS_kB"]) <= 1.05 * int(base["VmRSS_kB"]) + 8192
    print(f"uninterrupted RSS: {int(base['VmRSS_kB'])/1024:.1f} MiB after {base['rows']} steps, "
          f"{int(end['VmRSS_kB'])/1024:.1f} MiB after {end['rows']} steps (growth {grow/1024:+.1f} MiB), "
          f"peak {int(end['VmHWM_kB'])/1024:.1f} MiB: " + ("flat" if flat else "GROWING"))
    ok &= flat
if seg:
    peaks = [int(s["peak_rss_kB"]) for s in seg]
    print(f"restarted segments completed: {len(seg)}, peak RSS first {peaks[0]/1024:.1f} MiB, last "
          f"{peaks[-1]/1024:.1f} MiB, max {max(peaks)/1024:.1f} MiB")
print(f"wall time {wall} s for both runs in parallel; " + ("PASS" if ok else "FAIL") + (" (partial)" if partial else ""))
sys.exit(0 if ok else 1)
PY
}
if [ $compare_only -eq 1 ]; then
  summary 0
  exit $?
fi
[ -x "$bin" ] || { echo "soak: $bin not built; run tools/test.sh or tools/run.sh first" >&2; exit 2; }
case $steps$every in *[!0-9]*) echo "soak: STEPS and EVERY must be positive integers" >&2; exit 2 ;; esac
[ "$steps" -gt 0 ] && [ "$every" -gt 0 ] || { echo "soak: STEPS and EVERY must be > 0" >&2; exit 2; }
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
mkdir -p "$out"
# Every segment runs the same executable, even if build/ is rebuilt meanwhile.
cp "$bin" "$out/bleedfoil"
bin=$out/bleedfoil
initial=$here/runs/naca4412-bleed-quick-open/checkpoint.h5

# The case: quick-pcaci.toml with the initial flow named explicitly and a seeded random
# sequence of setpoint steps (changes from the sensor value at t = 0.6 between -0.11 and
# -0.01, i.e. inside the measured authority of 0.12, held for 3 to 12 time units).
$py - "$here/cases/naca4412-bleed/quick-pcaci.toml" "$out/soak.toml" "$seed" "$steps" \
  "$here/cases/naca4412-bleed/quick-open.toml" "$initial" "$every" <<'PY'
import random, re, sys
src, dst, seed, steps, open_case, initial, every = sys.argv[1:]
text = open(src).read()
rng = random.Random(int(seed))
t_end = int(steps) * 0.03
times, values, t = [], [], 0.6
while True:
    times.append(round(t, 2))
    values.append(round(rng.uniform(-0.11, -0.01), 4))
    t += rng.uniform(3.0, 12.0)
    if t >= t_end:
        break
text = re.sub(r'(?ms)^\[initial\].*?(?=^\[)', f'[initial]\nfrom_case = "{open_case}"\ncheckpoint = "{initial}"\n\n', text)
text = re.sub(r'(?ms)^\[setpoint\].*\Z', '[setpoint]\nkind = "steps"\nreference = "initial"\n'
              f'times = {times}\nvalues = {values}\n', text)
text = re.sub(r'(?m)^name = ".*"$', 'name = "soak"', text, count=1)
text = re.sub(r'(?m)^t_end = .*$', f't_end = {t_end!r}', text, count=1)
text += f'\n[output]\nfields_every = 0\ncheckpoint_every = {steps}\n'
open(dst, 'w').write(text)
print(f"soak case: {dst}: {steps} steps to t = {t_end:g}, {len(times)} setpoint steps (seed {seed})")
PY
"$bin" check "$out/soak.toml" > /dev/null

if [ ! -s "$initial" ]; then
  echo "soak: producing the initial flow ($initial)"
  "$bin" run "$here/cases/naca4412-bleed/quick-open.toml" --out "$(dirname "$initial")" \
    > "$out/open.log" 2>&1
fi

rm -rf "$out/full" "$out/restarted" "$out/deadline"
mkdir -p "$out/full" "$out/restarted"
start=$(date +%s)
# Uninterrupted run, its memory sampled every 10 s.
(
  "$bin" run "$out/soak.toml" --out "$out/full" > "$out/full/run.log" 2>&1 &
  pid=$!
  echo "wall_s,rows,VmRSS_kB,VmHWM_kB" > "$out/full/rss.csv"
  while kill -0 $pid 2> /dev/null; do
    rss=$(awk '/VmRSS/{r=$2} /VmHWM/{h=$2} END{print r","h}' /proc/$pid/status 2> /dev/null || true)
    rows=$(($({ wc -l < "$out/full/history.csv"; } 2> /dev/null || echo 1) - 1))
    [ -n "$rss" ] && [ "$rss" != "," ] && echo "$(($(date +%s) - start)),$rows,$rss" >> "$out/full/rss.csv"
    sleep 10
  done
  wait $pid
) &
full_job=$!
# The same run in segments of EVERY steps, each continued from the last checkpoint.
(
  echo "segment,first_step,last_step,wall_s,peak_rss_kB" > "$out/restarted/segments.csv"
  done_steps=0
  seg=0
  while [ $done_steps -lt "$steps" ] && [ ! -e "$out/deadline" ]; do
    next=$((done_steps + every))
    [ $next -gt "$steps" ] && next=$steps
    t_end=$($py -c "print(repr($next * 0.03))")
    args=(run "$out/soak.toml" --out "$out/restarted" --set "time.t_end=$t_end")
    [ $done_steps -gt 0 ] && args+=(--restart "$out/restarted/checkpoint.h5")
    t0=$(date +%s)
    /usr/bin/time -f "%M" -o "$out/restarted/time.txt" "$bin" "${args[@]}" \
      >> "$out/restarted/run.log" 2>&1
    echo "$seg,$((done_steps + 1)),$next,$(($(date +%s) - t0)),$(tail -1 "$out/restarted/time.txt")" \
      >> "$out/restarted/segments.csv"
    done_steps=$next
    seg=$((seg + 1))
  done
) &
seg_job=$!
if [ "${SOAK_SECONDS:-0}" -gt 0 ]; then
  (
    sleep "$SOAK_SECONDS"
    touch "$out/deadline"
    pkill -TERM -f "^$bin run $out/soak.toml" || true
  ) &
  deadline_job=$!
fi
rc=0
wait $full_job || { echo "soak: the uninterrupted run failed (see $out/full/run.log)"; rc=1; }
wait $seg_job || { echo "soak: a restarted segment failed (see $out/restarted/run.log)"; rc=1; }
[ -n "${deadline_job:-}" ] && kill "$deadline_job" 2> /dev/null || true
if [ $rc -ne 0 ]; then
  # Still compare what both runs wrote before the failure (the figures say how far they agree).
  echo "soak: FAIL (a run failed); comparing the steps both reached:"
  summary $(($(date +%s) - start)) || true
  exit 1
fi

summary $(($(date +%s) - start))
