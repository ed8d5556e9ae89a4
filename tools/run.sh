#!/usr/bin/env bash
# Install what is missing, build Release in build/, then run a case.
#   tools/run.sh [CASE.toml] [extra bleedfoil run options]
# No argument: the headline case, cases/naca4412-bleed/pcaci.toml.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/tools/setup.sh" "$here/build"
case_file=${1:-$here/cases/naca4412-bleed/pcaci.toml}
shift || true
name=$(basename "$(dirname "$case_file")")-$(basename "$case_file" .toml)
out=$here/runs/$name
# Threads: bleedfoil run itself defaults to one OpenMP thread; here one per core unless the
# options name --threads (the level-1 cases' Schwarz preconditioner runs its two subdomains
# concurrently, docs/performance.md). OMP_NUM_THREADS set by the caller is respected.
threads=()
if [[ " $* " != *" --threads"* && -z "${OMP_NUM_THREADS:-}" ]]; then
  threads=(--threads "$(nproc)")
fi
"$here/build/bleedfoil" run "$case_file" --out "$out" "${threads[@]}" "$@"

# The plots, from the run directory (Python tools with Debian's numpy/matplotlib/h5py):
#   closed loop: results.png (y with r, e, u, lambda) and the study's Figures 4-6 for this
#                controller (fig4-pi.png, fig5-pcac.png or fig6-pcaci.png; Figure 6 draws the
#                errors of the sibling PI and PCAC runs too when they exist), results.md (table);
#   every run:   fields-channel.png (Mach and pressure near the channel, last field output).
py=/usr/bin/python3
plots=()
if [ -f "$out/control.csv" ]; then
  runs=("$out")
  for kind in pi pcac pcaci; do  # sibling runs of the same family, e.g. quick-pi next to quick-pcaci
    sib=${out%-pi}; sib=${sib%-pcaci}; sib=${sib%-pcac}-$kind
    [ "$sib" != "$out" ] && [ -f "$sib/control.csv" ] && runs+=("$sib")
  done
  "$py" "$here/tools/results.py" "${runs[@]}" --out "$out/results.png" --figures "$out" \
    > "$out/results.md"
  plots+=("$out/results.png" "$out/results.md")
fi
last_fields=$(ls "$out"/flow_[0-9]*.h5 2>/dev/null | tail -1 || true)
if [ -n "$last_fields" ]; then
  "$py" "$here/tools/plot_fields.py" "$last_fields" --out "$out/fields-channel.png" > /dev/null
  plots+=("$out/fields-channel.png")
fi
ls "$out"/fig[456]-*.png > /dev/null 2>&1 && plots+=("$out"/fig[456]-*.png)
echo "plots: ${plots[*]:-none}"
