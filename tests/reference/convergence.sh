#!/usr/bin/env bash
# Mesh convergence of the CalculiX reference: the linear force at 5 mm, centre and (15, 10) mm,
# on mesh levels 1-4 (each cached by its deck's hash, so a second run is instant).
#   tests/reference/convergence.sh [build/release/apps/beatsim]
set -euo pipefail
exe=${1:-build/release/apps/beatsim}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-6s %-8s %-12s %s\n" level tip force_N change_from_previous
for tip in 0,0 15,10; do
  prev=""
  for level in 1 2 3 4; do
    "$exe" reference --tip "$tip" --depth 5 --level "$level" --no-field -o "$tmp/r.csv" >/dev/null 2>"$tmp/err" ||
      { cat "$tmp/err"; exit 2; }
    f=$(tail -1 "$tmp/r.csv" | cut -d, -f2)
    change=$([ -n "$prev" ] && awk -v a="$f" -v b="$prev" 'BEGIN { printf "%+.3f %%", 100 * (a / b - 1) }' || echo "")
    printf "%-6s %-8s %-12s %s\n" "$level" "$tip" "$f" "$change"
    prev=$f
  done
done
