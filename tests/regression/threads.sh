#!/usr/bin/env bash
# Thread count of `bleedfoil run`: one OpenMP thread by default (not one per core), OMP_NUM_THREADS
# when set, --threads N above both; the first line of the run says which.
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
passes=0; fails=0
case_file="$src/tests/data/square_unsteady.toml"
check() {  # check NAME "expected first line" -- command...
  local name=$1 want=$2; shift 3
  local out
  if ! out=$("$@" --out "$tmp/$name" --set time.t_end=0.05 2>&1); then
    echo "FAIL $name: run failed"; echo "$out" | tail -3; fails=$((fails+1)); return
  fi
  if [ "$(head -1 <<<"$out")" != "$want" ]; then
    echo "FAIL $name: first line '$(head -1 <<<"$out")', expected '$want'"; fails=$((fails+1)); return
  fi
  passes=$((passes+1))
}
check default "threads: 1 (default; --threads N or OMP_NUM_THREADS to change)" -- env -u OMP_NUM_THREADS "$bin" run "$case_file"
check env "threads: 2 (OMP_NUM_THREADS)" -- env OMP_NUM_THREADS=2 "$bin" run "$case_file"
check option "threads: 2 (--threads)" -- env OMP_NUM_THREADS=1 "$bin" run "$case_file" --threads 2
echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
