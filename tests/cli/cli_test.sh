#!/usr/bin/env bash
# Command-line behaviour of maherp: exit codes, atomic writes, fmt modes, explain.
# usage: cli_test.sh MAHERP SOURCE_DIR
set -u
maherp=$1
src=$2
source "$(dirname "$0")/expect.sh"

expect_rc 0 "check of the bundled tasks" "$maherp" check "$src"/tasks/*.task
expect_rc 2 "no arguments" "$maherp"
expect_rc 2 "unknown command" "$maherp" frobnicate
expect_rc 2 "unknown flag" "$maherp" check --frobnicate "$src/tasks/handover.task"
expect_rc 2 "missing file" "$maherp" check "$tmp/missing.task"
expect_rc 2 "a directory" "$maherp" check "$tmp"
expect_rc 0 "--help" "$maherp" check --help
expect_grep "$tmp/out" "usage: maherp check" "check --help prints usage"

printf 'task t {\n  sampling 100;\n  level 0 m { label a; }\n}\n' >"$tmp/bad.task"
expect_rc 1 "a task with errors" "$maherp" check "$tmp/bad.task"
expect_grep "$tmp/err" "bad.task:2:12: error\[E0104\]" "located error"
expect_rc 1 "errors with --json" "$maherp" check --json "$tmp/bad.task"
expect_grep "$tmp/out" '"code": "E0104"' "JSON diagnostics"
expect_grep "$tmp/out" '"errors": 1' "JSON error count"
# both a readable file with errors and an unreadable one: the I/O error wins
expect_rc 2 "errors and a missing file" "$maherp" check "$tmp/bad.task" "$tmp/missing.task"

printf 'task t { sampling 1 s; level 0 m { label a; } transitions { initial : a 1; a -> end 1; } }\n' >"$tmp/warn.task"
expect_rc 0 "warnings only" "$maherp" check "$tmp/warn.task"
expect_grep "$tmp/err" "W0210" "the warning is printed"
expect_rc 1 "--werror" "$maherp" check --werror "$tmp/warn.task"
expect_rc 0 "-q hides warnings" "$maherp" check -q "$tmp/warn.task"
if [[ -s "$tmp/err" ]]; then echo "FAIL: -q printed something"; failures=$((failures + 1)); else passes=$((passes + 1)); fi

# fmt: --check, stdout, -i (atomic, idempotent)
expect_rc 1 "fmt --check of an unformatted file" "$maherp" fmt --check "$tmp/warn.task"
expect_rc 0 "fmt to stdout" "$maherp" fmt "$tmp/warn.task"
cp "$tmp/out" "$tmp/formatted.task"
expect_rc 0 "fmt --check of formatted output" "$maherp" fmt --check "$tmp/formatted.task"
cp "$tmp/warn.task" "$tmp/inplace.task"
expect_rc 0 "fmt -i" "$maherp" fmt -i "$tmp/inplace.task"
if cmp -s "$tmp/inplace.task" "$tmp/formatted.task"; then passes=$((passes + 1)); else
  echo "FAIL: fmt -i differs from fmt"; failures=$((failures + 1)); fi
expect_rc 1 "fmt of a file with syntax errors" "$maherp" fmt "$src/tests/cli/syntax-error.task"
expect_rc 2 "fmt --check with -i" "$maherp" fmt --check -i "$tmp/warn.task"
for t in "$src"/tasks/*.task; do
  expect_rc 0 "bundled $(basename "$t") is formatted" "$maherp" fmt --check "$t"
done

# explain
expect_rc 0 "explain" "$maherp" explain "$src/tasks/handover.task" --composite hand_over
expect_grep "$tmp/out" "witness scenario" "explain prints a witness"
expect_grep "$tmp/out" "r before p" "explain lists implied relations"
expect_rc 2 "explain of an unknown composite" "$maherp" explain "$src/tasks/handover.task" --composite nope
expect_rc 0 "explain --json" "$maherp" explain --json "$src/tasks/handover.task"
expect_grep "$tmp/out" '"witness"' "explain JSON"
expect_rc 1 "explain of a task with errors" "$maherp" explain "$tmp/bad.task"

# tables in the binary encoding: compile, sample, convert both ways
same_file() {  # same_file A B DESCRIPTION
  if cmp -s "$1" "$2"; then passes=$((passes + 1)); else
    echo "FAIL: $3: $(basename "$1") and $(basename "$2") differ"; failures=$((failures + 1)); fi
}
ho="$src/tasks/handover.task"
expect_rc 0 "compile to JSON" "$maherp" compile -q "$ho" -o "$tmp/ho.json"
expect_rc 0 "compile --format binary" "$maherp" compile -q "$ho" -o "$tmp/ho.bin" --format binary
if [[ "$(head -c 8 "$tmp/ho.bin")" == MAHERPTB ]]; then passes=$((passes + 1)); else
  echo "FAIL: the binary tables do not begin with their magic"; failures=$((failures + 1)); fi
expect_rc 0 "compile --format json" "$maherp" compile -q "$ho" -o "$tmp/ho2.json" --format json
same_file "$tmp/ho.json" "$tmp/ho2.json" "--format json is the default"
expect_rc 2 "compile --format of a bad value" "$maherp" compile "$ho" -o "$tmp/x.tables" --format yaml
if [[ -e "$tmp/x.tables" ]]; then echo "FAIL: a bad --format wrote a file"; failures=$((failures + 1)); else passes=$((passes + 1)); fi
expect_rc 0 "sample from JSON tables" "$maherp" sample -q "$tmp/ho.json" --seed 7 --duration 60s -o "$tmp/from_json.intervals.json"
expect_rc 0 "sample from binary tables" "$maherp" sample -q "$tmp/ho.bin" --seed 7 --duration 60s -o "$tmp/from_bin.intervals.json"
same_file "$tmp/from_json.intervals.json" "$tmp/from_bin.intervals.json" "sampling either encoding with one seed"
expect_rc 0 "convert binary -> json" "$maherp" convert "$tmp/ho.bin" -o "$tmp/back.json"
same_file "$tmp/ho.json" "$tmp/back.json" "binary -> json gives the compiled JSON"
expect_rc 0 "convert json -> binary" "$maherp" convert -q "$tmp/ho.json" -o "$tmp/again.bin" --format binary
same_file "$tmp/ho.bin" "$tmp/again.bin" "json -> binary gives the compiled binary"
expect_rc 2 "convert --format of a bad value" "$maherp" convert "$tmp/ho.bin" -o "$tmp/y" --format xml
expect_rc 2 "convert of a missing file" "$maherp" convert "$tmp/missing.bin" -o "$tmp/y"
expect_rc 2 "convert without -o" "$maherp" convert "$tmp/ho.bin"
cp "$tmp/ho.bin" "$tmp/corrupt.bin"
byte=$(od -An -tu1 -j200 -N1 "$tmp/ho.bin" | tr -d ' ')  # flip one bit of byte 200
printf "\\x$(printf %02x $((byte ^ 1)))" | dd of="$tmp/corrupt.bin" bs=1 seek=200 conv=notrunc 2>/dev/null
cp "$tmp/ho.json" "$tmp/kept.json"
expect_rc 1 "convert of a corrupted binary file" "$maherp" convert "$tmp/corrupt.bin" -o "$tmp/kept.json"
expect_grep "$tmp/err" "checksum mismatch: the file is corrupted" "the corruption is reported"
same_file "$tmp/ho.json" "$tmp/kept.json" "a failed convert leaves the output as it was"
expect_rc 1 "sample from a corrupted binary file" "$maherp" sample "$tmp/corrupt.bin" --seed 1 --duration 1s -o "$tmp/z.json"
head -c 100 "$tmp/ho.bin" >"$tmp/cut.bin"
expect_rc 1 "convert of a truncated binary file" "$maherp" convert "$tmp/cut.bin" -o "$tmp/z.json"
expect_grep "$tmp/err" "file ends inside the payload" "the truncation is reported"

echo "$passes passed, $failures failed"
[[ $failures -eq 0 ]]
