#!/usr/bin/env bash
# Open a run's XDMF field series in ParaView (headless pvpython) and check that it reads what we
# wrote: times, cells, cell types, moving coordinates and every cell array (tools/check_paraview.py).
#   tools/check_paraview.sh [RUN_DIR ...]     (default: runs/naca4412-bleed-quick-pcaci)
# Installs Debian's paraview (about 440 MB) when pvpython is missing; not part of .ci/run.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if ! command -v pvpython >/dev/null; then
  echo "check_paraview: installing Debian's paraview (pvpython)"
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    paraview python3-paraview python3-h5py python3-numpy >/dev/null
fi
[ $# -gt 0 ] || set -- "$here/runs/naca4412-bleed-quick-pcaci"
for d in "$@"; do
  [ -d "$d" ] || { echo "check_paraview: $d: no such run directory" >&2; exit 2; }
done
exec pvpython --force-offscreen-rendering "$here/tools/check_paraview.py" "$@"
