#!/usr/bin/env bash
# Every shipped case validates (`bleedfoil check`), and the standalone controller cases run.
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
passes=0; fails=0
for f in "$src"/cases/naca4412-bleed/*.toml "$src"/cases/verification/*.toml "$src"/cases/peer/*.toml; do
  [ -f "$f" ] && grep -q "^\[case\]" "$f" || continue
  if out=$("$bin" check "$f" 2>&1); then passes=$((passes+1)); else echo "FAIL check $f"; echo "$out" | tail -3; fails=$((fails+1)); fi
done
for f in "$src"/cases/control/*.toml; do
  for t in pcac pcaci pi; do
    if out=$("$bin" control "$f" --set control.type=$t --out "$tmp/$(basename "$f" .toml)-$t" 2>&1); then passes=$((passes+1))
    else
      # PI is not expected to stabilise the unstable plant (docs/control.md): exit 3 there is the documented outcome.
      if [ "$t" = pi ] && [ "$(basename "$f")" = unstable.toml ]; then passes=$((passes+1)); else
        echo "FAIL control $f type=$t"; echo "$out" | tail -3; fails=$((fails+1)); fi
    fi
  done
done
echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
