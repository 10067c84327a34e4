#!/usr/bin/env bash
# Installs maherp to a temporary prefix, builds examples/load_tables and examples/filter_online
# against the installed package (find_package(maherp), maherp::runtime) and runs them on a
# compiled task: install/export keep working.
#
# usage: scripts/test-install.sh [BUILD_DIR]   (default build/dev; it must be configured and built,
#                                               including the maherp executable)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build/dev}"
[[ "$build" = /* ]] || build="$root/$build"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
cmake -S "$root/examples/load_tables" -B "$tmp/example" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log"
cmake --build "$tmp/example" -j2 > "$tmp/build.log"

"$tmp/prefix/bin/maherp" compile "$root/tasks/handover.task" -o "$tmp/handover.tables.json" -q
"$tmp/example/load_tables" "$tmp/handover.tables.json" > "$tmp/out.txt"
grep -q '^task handover:' "$tmp/out.txt"
grep -q ' level 0 ' "$tmp/out.txt"
# A broken file is rejected with the field and exit code 1.
sed 's/"maherp.tables"/"maherp.other"/' "$tmp/handover.tables.json" > "$tmp/bad.json"
if "$tmp/example/load_tables" "$tmp/bad.json" 2> "$tmp/err.txt"; then
  echo "test-install: a file of another format was accepted" >&2
  exit 1
fi
grep -q '/format' "$tmp/err.txt"

# The on-line filter example: binary tables, synthetic evidence, one step per sample.
cmake -S "$root/examples/filter_online" -B "$tmp/filter_online" -G Ninja \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release > "$tmp/configure2.log"
cmake --build "$tmp/filter_online" -j2 > "$tmp/build2.log"
"$tmp/prefix/bin/maherp" compile "$root/tasks/handover.task" -o "$tmp/handover.tables.bin" \
  --format binary -q
"$tmp/prefix/bin/maherp" sample "$tmp/handover.tables.bin" --seed 3 --duration 5s \
  -o "$tmp/truth.json" --evidence "$tmp/evidence.csv" -q
"$tmp/filter_online/filter_online" "$tmp/handover.tables.bin" "$tmp/evidence.csv" > "$tmp/online.txt"
grep -q '^task handover: exact mode' "$tmp/online.txt"
grep -q '^t =   4.00 s  right_hand: ' "$tmp/online.txt"
grep -q '^250 samples, log p(X) = ' "$tmp/online.txt"
echo "test-install: ok ($(head -1 "$tmp/out.txt"); $(tail -1 "$tmp/online.txt"))"
