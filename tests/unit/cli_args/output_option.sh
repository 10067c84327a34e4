#!/bin/sh
# -o, --output (and --out for simulate) name the same option in every command that writes a file:
# the same bytes whichever is used.
# usage: output_option.sh MAHERP SOURCE_DIR WORKDIR
maherp=$1
src=$2
work=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
fail=0
task="$src/tasks/handover.task"
same() {  # same DESCRIPTION FILE...
  what=$1; shift
  first=$1; shift
  [ -s "$first" ] || { echo "FAIL: $what: $first not written"; fail=1; return; }
  for f in "$@"; do
    cmp -s "$first" "$f" || { echo "FAIL: $what: $f differs from $first"; fail=1; }
  done
}
"$maherp" compile -q "$task" -o "$work/a.json" &&
  "$maherp" compile -q "$task" --output "$work/b.json" &&
  "$maherp" compile -q "$task" --output="$work/c.json" || { echo "FAIL: compile"; fail=1; }
same "compile -o/--output" "$work/a.json" "$work/b.json" "$work/c.json"
"$maherp" convert -q "$work/a.json" -o "$work/a.bin" --format binary &&
  "$maherp" convert -q "$work/a.json" --output "$work/b.bin" --format binary || { echo "FAIL: convert"; fail=1; }
same "convert -o/--output" "$work/a.bin" "$work/b.bin"
"$maherp" sample -q "$work/a.json" --seed 3 --duration 5s -o "$work/a.intervals.json" &&
  "$maherp" sample -q "$work/a.json" --seed 3 --duration 5s --output "$work/b.intervals.json" ||
  { echo "FAIL: sample"; fail=1; }
same "sample -o/--output" "$work/a.intervals.json" "$work/b.intervals.json"
"$maherp" allen --generate --nodes 5 --degree 2 -o "$work/a.csp" &&
  "$maherp" allen --generate --nodes 5 --degree 2 --output "$work/b.csp" || { echo "FAIL: allen"; fail=1; }
same "allen -o/--output" "$work/a.csp" "$work/b.csp"
if "$maherp" render --help >/dev/null 2>&1; then
  "$maherp" render "$work/a.intervals.json" -o "$work/a.png" &&
    "$maherp" render "$work/a.intervals.json" --output "$work/b.png" || { echo "FAIL: render"; fail=1; }
  same "render -o/--output" "$work/a.png" "$work/b.png"
fi
# --out is simulate's alias only.
"$maherp" compile -q "$task" --out "$work/d.json" 2>"$work/err.txt"
[ $? -eq 2 ] && grep -q "unknown option '--out'" "$work/err.txt" ||
  { echo "FAIL: compile --out should be an unknown option"; fail=1; }
exit $fail
