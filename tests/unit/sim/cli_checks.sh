#!/bin/sh
# Exit codes and messages of `maherp simulate` on bad input, and no half-written data set.
# usage: cli_checks.sh MAHERP WORKDIR
maherp=$1
work=$2
rm -rf "$work" && mkdir -p "$work" || exit 1
subcommand=simulate
. "$(dirname "$0")/../../cli/expect_exit.sh"
expect 2 "unknown label 'I_to_Z'" --out "$work/a" --labels I_to_A,I_to_Z --per-label 1
expect 2 "--per-label: must be a whole number in 1..1000000, not '0'" --out "$work/a" --per-label 0
expect 2 "--per-label: must be a whole number in 1..1000000, not '-3'" --out "$work/a" --per-label -3
expect 2 "--per-label: must be a whole number in 1..1000000, not 'many'" --out "$work/a" --per-label many
expect 2 "at most 1000" --out "$work/a" --per-label 1001
expect 2 "--threads: must be a whole number in 1..1024, not '0'" --out "$work/a" --threads 0
expect 2 "--noise: must be comma-separated whole numbers in 0..100, not '0,120'" --out "$work/a" --noise 0,120
expect 2 "--noise: level 10 is given twice" --out "$work/a" --noise 0,10,10
expect 2 "--centre-a: must be 3 comma-separated numbers, not '0.1,0.2'" --out "$work/a" --centre-a 0.1,0.2
expect 2 "--labels: must be a comma-separated list with no empty item" --out "$work/a" --labels I_to_A,,I_to_B
expect 2 "unknown label 'I_to_Q'" --preview "$work/p.png" --preview-label I_to_Q
expect 2 "is not a directory" --out "$work/missing/deeper/a" --per-label 1
expect 1 "unreachable" --out "$work/a" --labels I_to_A --per-label 1 --centre-a 0.9,0,0
expect 2 "give -o DIR" --per-label 1
mkdir -p "$work/full" && touch "$work/full/x"
expect 2 "not an empty directory" --out "$work/full" --per-label 1
[ -e "$work/a" ] && { echo "FAIL: a failed run left $work/a behind"; fail=1; }
ls -a "$work" | grep -q '\.tmp-' && { echo "FAIL: a temporary directory was left behind"; fail=1; }
expect 0 "wrote D-0" --out "$work/ok" --labels I_to_C --per-label 1 --noise 0,10
[ -f "$work/ok/manifest.json" ] || { echo "FAIL: no manifest written"; fail=1; }
# -o, --output and --out name the same option: the same data set, byte for byte.
expect 0 "wrote D-0" -o "$work/ok-o" --labels I_to_C --per-label 1 --noise 0,10
expect 0 "wrote D-0" --output "$work/ok-output" --labels I_to_C --per-label 1 --noise 0,10
expect 0 "wrote D-0" --output="$work/ok-eq" --labels I_to_C --per-label 1 --noise 0,10
for d in ok-o ok-output ok-eq; do
  cmp -s "$work/ok/manifest.json" "$work/$d/manifest.json" || { echo "FAIL: $d differs from --out"; fail=1; }
  cmp -s "$work/ok/I_to_C/q.f64" "$work/$d/I_to_C/q.f64" || { echo "FAIL: $d/q.f64 differs from --out"; fail=1; }
done
"$maherp" simulate --help >/dev/null || { echo "FAIL: --help"; fail=1; }
exit $fail
