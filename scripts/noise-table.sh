#!/usr/bin/env bash
# Level-0 frame accuracy of `maherp filter` on synthetic evidence against the noise margin, for
# every bundled task: 30 s sampled with seed 1, evidence margin=M,sd=1, Markdown table on stdout.
#
# usage: scripts/noise-table.sh [MAHERP]   (default build/app/cli/maherp)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
maherp="${1:-$root/build/app/cli/maherp}"
margins=(0 0.25 0.5 1 2 4)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
printf '| task |'; for m in "${margins[@]}"; do printf ' M = %s |' "$m"; done; printf '\n'
printf '|---|'; for _ in "${margins[@]}"; do printf -- '---|'; done; printf '\n'
for task in "$root"/tasks/*.task; do
  name=$(basename "$task" .task)
  "$maherp" compile -q "$task" -o "$tmp/t.json"
  printf '| %s |' "$name"
  for m in "${margins[@]}"; do
    "$maherp" sample -q "$tmp/t.json" --seed 1 --duration 30s -o "$tmp/truth.json" \
      --evidence "$tmp/e.csv" --evidence-noise "margin=$m,sd=1"
    "$maherp" filter "$tmp/t.json" --evidence "$tmp/e.csv" --truth "$tmp/truth.json" \
      -o "$tmp/f.json" --composite-samples 0 >"$tmp/scores.txt"
    printf ' %s |' "$(awk '$1 == 0 && NF == 8 {print $2}' "$tmp/scores.txt")"
  done
  printf '\n'
done
