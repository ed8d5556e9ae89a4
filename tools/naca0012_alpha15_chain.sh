#!/usr/bin/env bash
# TMR NACA 0012 at alpha = 15 deg on our mesher's mesh (cases/verification/naca0012_mesher.toml)
# by continuation in alpha: from the freestream it does not converge (the pseudo-time transient
# stalls the upper surface, docs/verification-steady.md section 3, session 29), so alpha = 10 runs
# first, alpha = 12.5 starts from its flow and alpha = 15 from that one ([initial] fields).
# Measured (session 29, one thread): 57 + 26 + 26 steps, 387 + 227 + 222 s; alpha = 15:
# CL 1.542115 (-0.26 % of CFL3D 897x257's 1.5461), CD 0.021112 (-0.60 % of 0.02124).
# Usage: tools/naca0012_alpha15_chain.sh OUT_DIR BLEEDFOIL_BINARY  (outputs: tools/steady_study_lib.sh)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=tools/steady_study_lib.sh
. "$here/tools/steady_study_lib.sh"
study_begin "$1" "$2"
case_file=$here/cases/verification/naca0012_mesher.toml
last_fields() { ls "$study_out/$1"/flow_*.h5 | grep -v topology | tail -1; }
study_run "$case_file" mesher-a10 --set output.fields=true
[ "$(cat "$study_out/mesher-a10.rc")" = 0 ] || { echo "alpha = 10 did not converge" >&2; exit 1; }
study_run "$case_file" mesher-a12.5 --set output.fields=true --set flow.alpha_deg=12.5 \
  --set initial.fields="$(last_fields mesher-a10)"
[ "$(cat "$study_out/mesher-a12.5.rc")" = 0 ] || { echo "alpha = 12.5 did not converge" >&2; exit 1; }
study_run "$case_file" mesher-a15 --set flow.alpha_deg=15 --set initial.fields="$(last_fields mesher-a12.5)"
