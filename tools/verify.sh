#!/usr/bin/env bash
# Verification studies -> docs/verification.md.
#   tools/verify.sh [--force] [--list] [STUDY...]      (no STUDY: all registered studies)
#   tools/verify.sh --index    only reassemble docs/verification.md from the stored sections
#   tools/verify.sh --report STUDY...  rerun only the report over the runs stored in
#                              docs/verification/<study>/runs (after a study finished in parts,
#                              by hand); the section says so, and no stamp is written
# Each study runs on its own; a study whose stored results are current (same hash of its
# binary, inputs and command) is skipped. Results live next to the document, in
# docs/verification/<study>/: stamp (the hash), results, section.md (its part of the document,
# with the command, the time and the figures), run.log. docs/verification.md is then assembled
# from the section.md of every registered study.
#
# Environment: BLEEDFOIL_VERIFY_BUILD (build directory, default build-verify), per-study
# settings (e.g. BLEEDFOIL_MMS_LEVELS=8,16,32,64,128) that enter the hash.
#
# Adding a study: write a function study_<name> that sets
#   title    one line for the heading
#   about    a paragraph: what is solved, what is compared, the reference
#   targets  build targets it needs
#   inputs   files whose content decides whether the results are current
#   run      the command (array), run from the repository root, writing into $out
#   report   the command (array) that writes $out/section.md from the results
# and append <name> to `studies`.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BLEEDFOIL_VERIFY_BUILD:-$here/build-verify}
docs=$here/docs/verification
export OPENBLAS_NUM_THREADS=1

studies=(mms cylinder naca0012 naca4412 naca4412_grid)

# --- studies ------------------------------------------------------------------------------------
study_mms() {
  local levels=${BLEEDFOIL_MMS_LEVELS:-8,16,32,64}
  title="Manufactured solutions: observed order of accuracy"
  about="Steady Euler, laminar Navier-Stokes and RANS-SA (SA-noft2, second-order ν̃ convection)
with the manufactured solutions of \`solver/numerics/mms_ns.hpp\` (Roy et al., IJNMF 44, 2004,
scaled) and \`mms_sa.hpp\` (wall distance d = y + 1/2), Dirichlet exact state on all sides of the
unit square, Roe flux, no limiter, converged 12 orders (or to the 1e-15 residual floor) by the
Newton-Krylov solver on each mesh. Families refined by 2: uniform quads, uniform triangles, and
mixed quads/triangles with interior nodes moved by 20 % of the spacing (same logical pattern on
every level). Initial guess: the exact centroid state plus a smooth 5 % perturbation (from the
uniform state the solver fails on 16² Euler triangles: DISABLED_ test in
\`tests/verification/test_mms_order.cpp\`). Error of the cell values against the exact primitive state at the centroid;
L2 = sqrt(Σ A e² / Σ A), h = sqrt(area / cells), p = ln(E_c/E_f) / ln(h_c/h_f). Cases:
\`cases/verification/mms_*.toml\`; code: \`tests/verification/mms_study.*\`; the CI version
(8²–32², 16²–64² for laminar) is \`test_verification\` (ctest label verification). The
\`*_quadratic\` cases are the same solutions with \`numerics.boundary_gradient = \"quadratic\"\`, the
second-order boundary closure (not the default; \`docs/numerics-steady.md\` section 10): with the
default two-point closure the RANS-SA ρ and p stay near 1.7–1.8, the boundary cells carrying an O(1)
truncation error."
  targets=(test_verification)
  inputs=("$build/tests/test_verification" "$here"/cases/verification/mms_*.toml
    "$here/tools/verify_mms.py")
  run=(env "BLEEDFOIL_MMS_STUDY_OUT=$out/results.csv" "BLEEDFOIL_MMS_LEVELS=$levels"
    "BLEEDFOIL_MMS_CASES=mms_euler,mms_laminar,mms_rans_sa,mms_laminar_quadratic,mms_rans_sa_quadratic"
    "$build/tests/test_verification" --gtest_filter=MmsStudy.*)
  report=(/usr/bin/python3 "$here/tools/verify_mms.py" "$out/results.csv" --out "$out/section.md"
    --figures "$out" --figure-link "verification/mms/")
}

study_cylinder() {
  title="Laminar cylinder at Re = 100: vortex shedding"
  about="Laminar Navier-Stokes at M = 0.2, Re = 100 on the diameter, constant viscosity, BDF2 with
the default Newton rule; far-field circle at 50 D (\`cases/verification/cylinder_re100.toml\`).
Three meshes of the generator (quad layers from 0.004 D, 0.002 D, 0.001 D at levels 0, 1, 2,
triangles outside; 9,083, 35,998 and 144,230 cells) and two time steps: levels 0 and 1 start
impulsively and run 200 time units; level 2 runs 100 time units from the final level-1 dt-0.05
flow interpolated onto it (\`tools/cylinder_study.sh\`). Strouhal number from the zero crossings of
CL over the last 10 periods, mean CD and the CL amplitude over the same periods
(\`tools/verify_cylinder.py\`; level 2 counts crossings from t = 30). Judged: level 1 and level 2
at dt = 0.05 (two meshes) and level 2 at dt = 0.1 and 0.05 (two time steps); level 0 and level 1
at dt = 0.1 are the coarse references of the trend. Reference: Park, Kwon & Choi, KSME Int. J.
12(6):1200-1205, 1998 (St 0.165, CD 1.33, CL amplitude 0.33); issue 4 asks for St within 2 %, CD
and CL amplitude within 5 %."
  targets=(bleedfoil)
  inputs=("$build/bleedfoil" "$here/cases/verification/cylinder_re100.toml"
    "$here/tools/cylinder_study.sh" "$here/tools/verify_cylinder.py")
  run=(bash "$here/tools/cylinder_study.sh" "$out/runs" "$build/bleedfoil")
  report=(/usr/bin/python3 "$here/tools/verify_cylinder.py" "$out/runs/l1-dt0.05"
    "$out/runs/l2-dt0.05@30" "$out/runs/l2-dt0.1@30" --reference "$out/runs/l1-dt0.1"
    "$out/runs/l0-dt0.1" --out "$out/section.md")
}

study_naca0012() {
  title="TMR NACA 0012, SA: forces against CFL3D"
  about="Steady RANS-SA (SA-noft2, first-order ν̃ convection like CFL3D), M = 0.15, Re = 6e6,
T = 540 R, Sutherland, on TMR's 225x65 C-grid (far field at 500 c) and on that grid split once
(449x129 nodes, 57,344 cells; the new wall nodes projected onto TMR's scaled 0012), point-vortex
far field (its lift relaxed by 0.5 per iterate), Rieper's low-Mach fix of the Roe flux, Green-Gauss
gradients (\`numerics.gradient = \"hybrid\"\` on this all-quad grid), the
default \`[steady]\` solver converging 10 orders of the density residual from its peak, one thread
(\`cases/verification/naca0012_225x65.toml\`, \`tools/naca0012_study.sh\`). References
(docs/verification-targets.md section 2): CFL3D run with TMR's input on 225x65 (CL 1.0833572,
CD 0.0144087, the same-grid twin) and TMR's CFL3D on 897x257 (α = 0, 10, 15°). Issue 3 asks
for CL within 1 % and CD within 3 % at α = 10° and of the twin, CL within 1.5 % and CD within 4 %
at α = 15°, CD within 3 % at α = 0°."
  targets=(bleedfoil)
  inputs=("$build/bleedfoil" "$here/cases/verification/naca0012_225x65.toml"
    "$here/tools/naca0012_study.sh" "$here/tools/steady_study_lib.sh"
    "$here/tools/steady_study.py" "$here/tools/verify_naca0012.py")
  run=(bash "$here/tools/naca0012_study.sh" "$out/runs" "$build/bleedfoil")
  report=(/usr/bin/python3 "$here/tools/verify_naca0012.py" "$out/runs" --out "$out/section.md"
    --figures "$out" --figure-link "verification/naca0012/")
}

study_naca4412() {
  title="TMR NACA 4412 trailing-edge separation, SA: forces against CFL3D"
  about="Steady RANS-SA (SA-noft2, first-order ν̃ convection like CFL3D), M = 0.09, Re = 1.52e6,
T = 536 R, Sutherland, α = 13.87°, on TMR's 225x65 C-grid and on that grid split once (449x129
nodes, 57,344 cells; the new wall nodes projected onto the sharp-trailing-edge NACA 4412),
point-vortex far field (its lift relaxed by 0.5 per iterate), Rieper's low-Mach fix, Green-Gauss
gradients, the default \`[steady]\` solver converging 10 orders of the density residual from its
peak, one thread (\`cases/verification/naca4412_225x65.toml\`, \`tools/naca4412_study.sh\`).
Reference (docs/verification-targets.md section 3): CFL3D on TMR's 897x257 grid; Cp against
CFL3D and Coles & Wadcock's experiment, upper-surface Cf against CFL3D."
  targets=(bleedfoil)
  inputs=("$build/bleedfoil" "$here/cases/verification/naca4412_225x65.toml"
    "$here/tools/naca4412_study.sh" "$here/tools/steady_study_lib.sh"
    "$here/tools/steady_study.py" "$here/tools/verify_naca4412.py")
  run=(bash "$here/tools/naca4412_study.sh" "$out/runs" "$build/bleedfoil")
  report=(/usr/bin/python3 "$here/tools/verify_naca4412.py" "$out/runs" --out "$out/section.md"
    --figures "$out" --figure-link "verification/naca4412/")
}

study_naca4412_grid() {
  title="NACA 4412 without channel at α = 15°, Re = 1e5, M = 0.2: grid convergence"
  about="The plant's airfoil without its bleed channel, steady RANS-SA with the numerics of the
bleed cases (plain Roe, Green-Gauss gradients in the wall layers, second-order ν̃ convection,
constant viscosity), far field at 100 c with the point vortex, on levels 0, 1 and 2 of our mesher
(each halves every spacing), one thread (\`cases/verification/naca4412_re1e5.toml\`,
\`tools/naca4412_grid_study.sh\`). Richardson extrapolation and the grid convergence index by
Celik et al., J. Fluids Eng. 130(7), 2008 (\`tools/verify_naca4412_grid.py\`). No published
reference: issue 3 asks for the values and their extrapolation."
  targets=(bleedfoil)
  inputs=("$build/bleedfoil" "$here/cases/verification/naca4412_re1e5.toml"
    "$here/tools/naca4412_grid_study.sh" "$here/tools/steady_study_lib.sh"
    "$here/tools/steady_study.py" "$here/tools/verify_naca4412_grid.py")
  run=(bash "$here/tools/naca4412_grid_study.sh" "$out/runs" "$build/bleedfoil")
  report=(/usr/bin/python3 "$here/tools/verify_naca4412_grid.py" "$out/runs" --out "$out/section.md")
}

# --- driver -------------------------------------------------------------------------------------
force=0
index_only=0
report_only=0
selected=()
for a in "$@"; do
  case $a in
    --force) force=1 ;;
    --list) printf '%s\n' "${studies[@]}"; exit 0 ;;
    --index) index_only=1 ;;
    --report) report_only=1 ;;
    -h | --help) sed -n '2,23p' "${BASH_SOURCE[0]}"; exit 0 ;;
    -*) echo "verify.sh: unknown option '$a' (allowed: --force, --list, --index, --report, --help)" >&2; exit 2 ;;
    *)
      if ! declare -F "study_$a" > /dev/null; then
        echo "verify.sh: unknown study '$a'; registered: ${studies[*]}" >&2
        exit 2
      fi
      selected+=("$a") ;;
  esac
done
if [ $report_only = 1 ] && [ ${#selected[@]} = 0 ]; then
  echo "verify.sh: --report needs the studies to report (registered: ${studies[*]})" >&2
  exit 2
fi
[ ${#selected[@]} -gt 0 ] || selected=("${studies[@]}")
[ $index_only = 0 ] || selected=()

if [ ${#selected[@]} -gt 0 ] && [ $report_only = 0 ] && [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBLEEDFOIL_BENCH=OFF > /dev/null
fi

status=0
for s in "${selected[@]}"; do
  out=$docs/$s
  mkdir -p "$out"
  "study_$s"
  [ $report_only = 1 ] || cmake --build "$build" --target "${targets[@]}" -j2
  "study_$s"  # re-evaluate now that the binaries exist (their content enters the hash)
  hash=$( (declare -f "study_$s"; printf '%s\n' "${run[*]}" "${report[*]}"; cat "${inputs[@]}") |
    sha256sum | cut -c1-16)
  if [ $report_only = 1 ]; then
    echo "verify.sh: reporting $s over the stored runs (no stamp)"
    rm -f "$out/stamp"
    rc=0
    (cd "$here" && "${report[@]}") || rc=$?
    {
      printf '## %s\n\n%s\n\n' "$title" "$about"
      printf 'Command (from the repository root):\n\n    %s\n\n' "${run[*]//$here\//}"
      printf 'Report of %s over the runs stored in docs/verification/%s/runs, which were not\n' \
        "$(date -u +%Y-%m-%d)" "$s"
      printf 'made by one execution of this command (their logs say how), so not stamped; report\n'
      printf 'exit status %d; hash of the inputs now %s.\n\n' $rc "$hash"
      cat "$out/section.md"
    } > "$out/section.full.md"
    mv "$out/section.full.md" "$out/section.md"
    [ $rc = 0 ] || status=1
    continue
  fi
  if [ $force = 0 ] && [ -f "$out/stamp" ] && [ "$(cat "$out/stamp")" = "$hash" ] &&
    [ -f "$out/section.md" ]; then
    echo "verify.sh: $s is current ($hash), skipped"
    continue
  fi
  echo "verify.sh: running $s: ${run[*]}"
  rm -f "$out/stamp"
  t0=$(date +%s)
  rc=0
  (cd "$here" && "${run[@]}") > "$out/run.log" 2>&1 || rc=$?
  t1=$(date +%s)
  (cd "$here" && "${report[@]}") || rc=$?
  {
    printf '## %s\n\n%s\n\n' "$title" "$about"
    printf 'Command (from the repository root, %s):\n\n    %s\n\n' "$(date -u +%Y-%m-%d)" \
      "${run[*]//$here\//}"
    printf 'Wall time: %d s on %s (%d cores); exit status %d; hash %s.\n\n' $((t1 - t0)) \
      "$(uname -n)" "$(nproc)" $rc "$hash"
    cat "$out/section.md"
  } > "$out/section.full.md"
  mv "$out/section.full.md" "$out/section.md"
  [ $rc = 0 ] && echo "$hash" > "$out/stamp" || status=1
  echo "verify.sh: $s done in $((t1 - t0)) s (exit $rc)"
done

{
  echo "# Verification"
  echo
  echo "Generated by \`tools/verify.sh\` (do not edit by hand). Each section is one study; rerun"
  echo "\`tools/verify.sh STUDY\` to refresh it (skipped when its binary and inputs are unchanged)."
  echo
  for s in "${studies[@]}"; do
    if [ -f "$docs/$s/section.md" ]; then
      cat "$docs/$s/section.md"
    else
      echo "## $s"
      echo
      echo "Not run yet: \`tools/verify.sh $s\`."
    fi
    echo
  done
} > "$here/docs/verification.md"
echo "verify.sh: wrote docs/verification.md"
exit $status
