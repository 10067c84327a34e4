#!/usr/bin/env bash
# Command-line behaviour of sample --evidence, filter and render on the filter's output.
# usage: filter_cli_test.sh MAHERP SOURCE_DIR
set -u
maherp=$1
src=$2
source "$(dirname "$0")/expect.sh"
expect_absent() {  # expect_absent FILE DESCRIPTION
  if [[ -e "$1" ]]; then echo "FAIL: $2: $(basename "$1") was written"; failures=$((failures + 1)); else passes=$((passes + 1)); fi
}

expect_rc 0 "compile coffee" "$maherp" compile -q "$src/tasks/coffee.task" -o "$tmp/c.json"
expect_rc 0 "sample with evidence" "$maherp" sample "$tmp/c.json" --seed 4 --duration 8s \
  -o "$tmp/truth.json" --evidence "$tmp/e.csv" --evidence-noise margin=3,sd=1
expect_grep "$tmp/out" "synthetic evidence, margin=3 sd=1, 800 samples" "sample reports the evidence"
expect_rc 0 "the same seed again" "$maherp" sample -q "$tmp/c.json" --seed 4 --duration 8s \
  -o "$tmp/truth2.json" --evidence "$tmp/e2.csv" --evidence-noise margin=3,sd=1
if cmp -s "$tmp/e.csv" "$tmp/e2.csv" && cmp -s "$tmp/truth.json" "$tmp/truth2.json"; then
  passes=$((passes + 1)); else echo "FAIL: same seed, different bytes"; failures=$((failures + 1)); fi
expect_grep "$tmp/e.csv" "^t,reach_cup," "evidence header"
expect_grep "$tmp/e.csv" "^799," "evidence has 800 rows"
expect_rc 2 "--evidence-noise without --evidence" "$maherp" sample "$tmp/c.json" --seed 1 \
  --duration 1s -o "$tmp/x.json" --evidence-noise margin=1
expect_rc 2 "a bad noise spec" "$maherp" sample "$tmp/c.json" --seed 1 --duration 1s \
  -o "$tmp/x.json" --evidence "$tmp/x.csv" --evidence-noise margin=-1
expect_absent "$tmp/x.json" "a bad noise spec"

expect_rc 0 "filter with a truth" "$maherp" filter "$tmp/c.json" --evidence "$tmp/e.csv" \
  -o "$tmp/out.json" --truth "$tmp/truth.json" --horizon 2s
expect_grep "$tmp/out" "800 samples filtered in .* mode" "filter says which mode ran"
expect_grep "$tmp/out" "frame-acc" "filter prints scores"
expect_grep "$tmp/out.json" '"version": 2' "filter writes version 2"
expect_grep "$tmp/out.json" '"name": "inferred"' "inferred track"
expect_grep "$tmp/out.json" '"name": "predicted"' "predicted track"
expect_grep "$tmp/out.json" '"name": "truth"' "truth track"
expect_grep "$tmp/out.json" '"(ended)"' "stream blocks"
expect_rc 0 "render the filter's output" "$maherp" render "$tmp/out.json" -o "$tmp/out.png"
expect_rc 0 "filter --mode factorised --smooth" "$maherp" filter "$tmp/c.json" --evidence "$tmp/e.csv" \
  -o "$tmp/f.json" --mode factorised --smooth
expect_grep "$tmp/out" "in factorised mode" "forced factorised"

# Bad evidence: located errors, exit 1, nothing written.
sed '1s/,pour//' "$tmp/e.csv" | cut -d, -f1-10 >"$tmp/missing.csv"
expect_rc 1 "evidence without a label column" "$maherp" filter "$tmp/c.json" --evidence "$tmp/missing.csv" -o "$tmp/bad.json"
expect_grep "$tmp/err" "missing.csv:1:.*no column for level-0 label 'pour'" "missing column located"
expect_absent "$tmp/bad.json" "bad evidence"
sed '3s/^1,[^,]*,/1,nan,/' "$tmp/e.csv" >"$tmp/nan.csv"
expect_rc 1 "evidence with NaN" "$maherp" filter "$tmp/c.json" --evidence "$tmp/nan.csv" -o "$tmp/bad.json"
expect_grep "$tmp/err" "nan.csv:3:3: 'nan' is not a number (NaN)" "NaN located"
sed '4d' "$tmp/e.csv" >"$tmp/gap.csv"
expect_rc 1 "evidence with a missing sample" "$maherp" filter "$tmp/c.json" --evidence "$tmp/gap.csv" -o "$tmp/bad.json"
expect_grep "$tmp/err" "gap.csv:4:1: t = 2 is missing" "missing t located"
expect_absent "$tmp/bad.json" "bad evidence"
expect_rc 2 "unknown mode" "$maherp" filter "$tmp/c.json" --evidence "$tmp/e.csv" -o "$tmp/bad.json" --mode fast
expect_rc 2 "no evidence" "$maherp" filter "$tmp/c.json" -o "$tmp/bad.json"
expect_rc 2 "unreadable evidence" "$maherp" filter "$tmp/c.json" --evidence "$tmp/none.csv" -o "$tmp/bad.json"
expect_absent "$tmp/bad.json" "bad usage"

# Recognition improves as the noise falls (level-0 frame accuracy, fixed seeds, 10 s).
for task in handover reaching; do
  "$maherp" compile -q "$src/tasks/$task.task" -o "$tmp/$task.json"
  accs=()
  for margin in 0 0.5 2; do
    "$maherp" sample -q "$tmp/$task.json" --seed 2 --duration 10s -o "$tmp/nt.json" \
      --evidence "$tmp/ne.csv" --evidence-noise "margin=$margin,sd=1"
    "$maherp" filter "$tmp/$task.json" --evidence "$tmp/ne.csv" --truth "$tmp/nt.json" \
      -o "$tmp/nf.json" --composite-samples 0 >"$tmp/scores.txt"
    accs+=("$(awk '$1 == 0 && NF == 8 {print $2}' "$tmp/scores.txt")")
  done
  echo "  $task: level-0 frame accuracy at margin 0, 0.5, 2: ${accs[*]}"
  if awk -v a="${accs[0]}" -v b="${accs[1]}" -v c="${accs[2]}" 'BEGIN {exit !(a < b && b <= c && a != "")}'; then
    passes=$((passes + 1))
  else
    echo "FAIL: $task: frame accuracy at margins 0, 0.5, 2 is ${accs[*]}, not rising"
    failures=$((failures + 1))
  fi
done

echo "filter cli: $passes passed, $failures failed"
((failures == 0))
