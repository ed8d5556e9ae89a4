#!/usr/bin/env bash
# Side by side with the OpenFOAM peer (issue 4, Performance): runs ours on the peer's meshes
# (../shared/data/peer/, case cases/peer/naca4412_small.toml) and prints, per run, the median wall
# time per step over the settled part (t > 20), the Newton and GMRES iterations per step, and the
# mean CL and CD over t = 20..30 against OpenFOAM 1912's figures from the peer's README.
#   tools/peer_compare.sh [MESH...] [--threads N] [--out DIR]
#     MESH: small (default), medium; --threads: OpenMP threads (default 1); DIR: runs/peer
#   tools/peer_compare.sh --report [--settled T] DIR...   only the figures of existing run
#     directories; the settled part is t > T (default 20; 1 for cases/peer/naca4412_medium.toml,
#     which starts from the small mesh's settled flow)
# Needs build/bleedfoil (tools/run.sh or tools/test.sh builds it). A 40-unit run on the small mesh
# takes ~10 min on this machine with one thread.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
py=/usr/bin/python3
report() {
  $py - "$@" <<'PY'
import csv, statistics, sys
settled_from = 20.0
args = sys.argv[1:]
if args[:1] == ["--settled"]:
    settled_from = float(args[1])
    args = args[2:]
# OpenFOAM 1912 rhoPimpleFoam + SA on this machine (../shared/data/peer/README.md).
peer = {"small": dict(cells=20756, s_per_step_1=0.449, cl=1.3885, cd=0.0890),
        "medium": dict(cells=81264, s_per_step_1=3.21, s_per_step_2=1.91)}
for d in args:
    rows = list(csv.DictReader(open(f"{d}/history.csv")))
    t = [float(r["Cur_Time"]) for r in rows]
    wall = [float(r["Time(sec)"]) for r in rows]
    per = [(t[i], wall[i] - wall[i - 1], int(r["Newton_Iterations"]), int(r["Linear_Solver_Iterations"]))
           for i, r in enumerate(rows) if i > 0]
    settled = [p for p in per if p[0] > settled_from + 1e-9]
    win = [r for r in rows if 20.0 - 1e-9 <= float(r["Cur_Time"]) <= 30.0 + 1e-9]
    mesh = "medium" if "medium" in d else "small"
    print(f"{d}: {len(rows) - 1} steps to t = {t[-1]:.2f}, wall {wall[-1]:.0f} s")
    if not settled:
        print(f"  (did not reach t > {settled_from:g}: no settled figures)")
        continue
    med = statistics.median(p[1] for p in settled)
    print(f"  per step, t > {settled_from:g}: median {med:.3f} s ({len(settled)} steps), "
          f"Newton median {statistics.median(p[2] for p in settled):g}, "
          f"GMRES median {statistics.median(p[3] for p in settled):g}")
    print(f"  OpenFOAM 1912 on 1 core: {peer[mesh]['s_per_step_1']} s per step "
          f"(ours / OpenFOAM = {med / peer[mesh]['s_per_step_1']:.2f})")
    if not win:
        print("  (does not cover t = 20..30: no mean CL, CD)")
        continue
    cl = statistics.fmean(float(r["CL"]) for r in win)
    cd = statistics.fmean(float(r["CD"]) for r in win)
    line = f"  mean over t = 20..30 ({len(win)} rows): CL {cl:.4f}, CD {cd:.4f}"
    if "cl" in peer[mesh]:
        line += (f"; OpenFOAM CL {peer[mesh]['cl']}, CD {peer[mesh]['cd']} "
                 f"({100 * (cl / peer[mesh]['cl'] - 1):+.1f} %, {100 * (cd / peer[mesh]['cd'] - 1):+.1f} %)")
    print(line)
    last = [float(r["CL"]) for r in rows if float(r["Cur_Time"]) > t[-1] - 10.0]
    print(f"  CL peak-to-peak over the last 10 units: {max(last) - min(last):.2e}")
PY
}
if [ "${1:-}" = "--report" ]; then shift; report "$@"; exit; fi
meshes=(); threads=1; out=$here/runs/peer
while [ $# -gt 0 ]; do
  case $1 in
    --threads) threads=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    small|medium) meshes+=("$1"); shift ;;
    *) echo "peer_compare.sh: unknown argument '$1'; allowed: small, medium, --threads N, --out DIR, --report DIR..." >&2; exit 2 ;;
  esac
done
[ ${#meshes[@]} -gt 0 ] || meshes=(small)
dirs=()
for m in "${meshes[@]}"; do
  d=$out/$m-t$threads
  "$here/build/bleedfoil" run "$here/cases/peer/naca4412_small.toml" --threads "$threads" --out "$d" \
    --set mesh.file="$here/../shared/data/peer/naca4412_${m}_2d.msh" --set case.name="peer-naca4412-$m"
  dirs+=("$d")
done
report "${dirs[@]}"
