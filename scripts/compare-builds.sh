#!/usr/bin/env bash
# Checks that two builds of the `maherp` executable behave identically, byte for byte, on every
# bundled task (tasks/*.task), the diagnostics corpus and the reaching evaluation: the same
# commands run with both builds into OUT_DIR/old/ and OUT_DIR/new/, then every file they wrote,
# the stdout and stderr of every command and every exit status are compared (docs/testing.md,
# "Comparing two builds"). Meant for refactorings that must not change behaviour.
#
# usage: scripts/compare-builds.sh OLD_MAHERP NEW_MAHERP [OUT_DIR]
#   OUT_DIR  where old/ and new/ go (default: a fresh temporary folder, removed when everything
#            is identical and kept, its path printed, otherwise; an OUT_DIR given is always kept)
#
# Inputs (tasks, models, data sets) are those of the checkout this script is in, for both builds.
# Every command runs with OUT_DIR/old (or OUT_DIR/new) as its working directory and relative
# paths only, so that the paths the commands print and record are the same for both builds.
# Exit status: 0 everything identical, 1 some difference, 2 bad usage.
set -euo pipefail

if [[ $# -lt 2 || $# -gt 3 ]]; then
  echo "usage: $0 OLD_MAHERP NEW_MAHERP [OUT_DIR]" >&2
  exit 2
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
absolute() { (cd "$(dirname "$1")" && echo "$PWD/$(basename "$1")"); }
for exe in "$1" "$2"; do
  [[ -f "$exe" && -x "$exe" ]] || { echo "compare-builds: '$exe' is not an executable" >&2; exit 2; }
done
old_exe="$(absolute "$1")"
new_exe="$(absolute "$2")"
if [[ $# -eq 3 ]]; then
  out="$3"
  mkdir -p "$out"
  out="$(cd "$out" && pwd)"
  keep=1
else
  out="$(mktemp -d "${TMPDIR:-/tmp}/maherp-compare.XXXXXX")"
  keep=0
fi

# The same locale and time zone for both builds (sorting below, any formatting that follows them).
export LC_ALL=C TZ=UTC
start=$SECONDS

# Each side's working directory links to the inputs it reads; the links are not compared
# (`find -type f` below does not follow them).
for side in old new; do
  rm -rf "${out:?}/$side"
  mkdir -p "$out/$side/inputs"
  ln -s "$root/tasks" "$out/$side/tasks"
  ln -s "$root/models" "$out/$side/models"
  ln -s "$root/tests/diagnostics" "$out/$side/inputs/diagnostics"
done

# Normalises a captured stdout or stderr in place. What may legitimately differ between the two
# builds' runs, and nothing else:
#   - the absolute path of the side's own working directory (OUT_DIR/old vs OUT_DIR/new), should a
#     command print a path it resolved, becomes <OUT>;
#   - the absolute path of this checkout (where the input links point) becomes <ROOT>;
#   - the path of the executable itself (OLD_MAHERP vs NEW_MAHERP) becomes maherp: `maherp train`
#     names the maherp-train it looks for beside the executable (its absolute path) when that is
#     missing, and other messages might name the executable.
# Times are not normalised here: no command run below prints a clock reading. `filter`,
# `forecast`, `explain`, `sample`, `render`, `check`, `fmt`, `compile`, `convert` and `simulate`
# print none (the filter has no --no-timing because it prints no timings), and `eval` runs with
# --no-timing, which reads no clock at all (every time in its report is 0).
# The side's folder and the executable come first: either may lie inside this checkout.
literal() { printf '%s' "$1" | sed 's/[][\\.*^$#]/\\&/g'; } # a path as a sed pattern
normalise() { # FILE SIDE_DIR EXE
  sed -i -e "s#$(literal "$2")#<OUT>#g; s#$(literal "$3")#maherp#g; s#$(literal "$root")#<ROOT>#g" "$1"
}

# run SIDE GROUP NAME ARGS...: runs one maherp command of GROUP for SIDE (old or new) in that
# side's working directory; its stdout, stderr and exit status go to GROUP/cmd/NAME.{stdout,
# stderr,status}. A failing command does not stop the script: its status is compared like the
# rest.
failed=()
run() {
  local side=$1 group=$2 name=$3
  shift 3
  local dir="$out/$side" exe
  [[ $side == old ]] && exe=$old_exe || exe=$new_exe
  local log="$dir/$group/cmd/$name"
  mkdir -p "$dir/$group/cmd"
  local status=0
  (cd "$dir" && "$exe" "$@") </dev/null >"$log.stdout" 2>"$log.stderr" || status=$?
  echo "$status" >"$log.status"
  normalise "$log.stdout" "$dir" "$exe"
  normalise "$log.stderr" "$dir" "$exe"
  if [[ $status != 0 && $side == old ]]; then failed+=("$group/$name ($status)"); fi
  return 0
}

# compare GROUP: compares OUT_DIR/old/GROUP with OUT_DIR/new/GROUP file by
# file and prints one summary line, then the differences.
differences=0
compare() {
  local group=$1 files n=0 bad=0 f side
  files="$(for side in old new; do (cd "$out/$side" && find "$group" -type f 2>/dev/null) || true; done | sort -u)"
  local report=""
  while IFS= read -r f; do
    [[ -n "$f" ]] || continue
    n=$((n + 1))
    local a="$out/old/$f" b="$out/new/$f"
    if [[ ! -f "$a" || ! -f "$b" ]]; then
      bad=$((bad + 1))
      report+="  $f: only in $([[ -f "$a" ]] && echo old || echo new)"$'\n'
    elif ! cmp -s "$a" "$b"; then
      bad=$((bad + 1))
      # cmp and diff exit 1 on a difference: `|| true` keeps set -e and pipefail from ending the
      # script there. Text files get the first lines of their diff (cut to 200 columns).
      report+="  $f: $( (cmp "$a" "$b" 2>&1 || true) | head -n 1 | sed "s#$(literal "$out/")##g")"$'\n'
      if grep -Iq . "$a" && grep -Iq . "$b"; then
        report+="$( (diff "$a" "$b" || true) | head -n 12 | cut -c 1-200 | sed 's/^/      /')"$'\n'
      fi
    fi
  done <<<"$files"
  if [[ $bad == 0 ]]; then
    printf '%-12s %4d files identical\n' "$group" "$n"
  else
    printf '%-12s %4d files compared, %d differ\n' "$group" "$n" "$bad"
    printf '%s' "$report"
    differences=$((differences + bad))
  fi
}

# The command line surface: the top-level help and version, every command's help.
cli_group() {
  local side=$1 c
  run "$side" cli help --help
  run "$side" cli version --version
  for c in allen check compile convert eval explain filter fmt forecast lsp render sample simulate train; do
    run "$side" cli "help-$c" "$c" --help
  done
}

# Every command of run.sh on one task, and the filter's other options.
task_group() {
  local side=$1 name=$2 task="tasks/$2.task" d=$2
  run "$side" "$d" check check "$task"
  run "$side" "$d" check-json check --json "$task"
  run "$side" "$d" fmt fmt "$task"
  run "$side" "$d" fmt-check fmt --check "$task"
  run "$side" "$d" compile-json compile "$task" -o "$d/tables.json"
  run "$side" "$d" compile-binary compile "$task" -o "$d/tables.bin" --format binary
  run "$side" "$d" convert-binary convert "$d/tables.json" -o "$d/converted.bin" --format binary
  run "$side" "$d" convert-json convert "$d/converted.bin" -o "$d/converted.json"
  run "$side" "$d" explain explain "$task" --png-dir "$d/witness"
  run "$side" "$d" explain-json explain "$task" --json
  # As run.sh: 30 s of the prior, its chart; then 30 s with synthetic evidence (also read from
  # the binary tables, which must give the same bytes).
  run "$side" "$d" sample sample "$d/tables.json" --seed 1 --duration 30s -o "$d/intervals.json"
  run "$side" "$d" render-sample render "$d/intervals.json" -o "$d/intervals.png"
  run "$side" "$d" sample-evidence sample "$d/tables.json" --seed 1 --duration 30s \
    -o "$d/truth.json" --evidence "$d/evidence.csv" --evidence-noise margin=1,sd=1
  run "$side" "$d" sample-evidence-binary sample "$d/tables.bin" --seed 1 --duration 30s \
    -o "$d/truth-from-binary.json" --evidence "$d/evidence-from-binary.csv" \
    --evidence-noise margin=1,sd=1
  local common=(--evidence "$d/evidence.csv" --truth "$d/truth.json" --horizon 2s)
  # The filter on the 30 s evidence without the Monte Carlo composite beliefs (as run.sh), in the
  # automatic mode, forced factorised, smoothed and with a fixed lag.
  run "$side" "$d" filter filter "$d/tables.json" "${common[@]}" -o "$d/filter.json" \
    --composite-samples 0
  run "$side" "$d" filter-factorised filter "$d/tables.json" "${common[@]}" \
    -o "$d/filter-factorised.json" --composite-samples 0 --mode factorised
  run "$side" "$d" filter-smooth filter "$d/tables.json" "${common[@]}" \
    -o "$d/filter-smooth.json" --composite-samples 0 --smooth
  run "$side" "$d" filter-lag filter "$d/tables.json" "${common[@]}" \
    -o "$d/filter-lag.json" --composite-samples 0 --lag 25
  # The default 200 composite samples cost up to a minute on 30 s of assembly or coffee, so they
  # run on 5 s of evidence (a few seconds per task).
  run "$side" "$d" sample-5s sample "$d/tables.json" --seed 1 --duration 5s \
    -o "$d/truth-5s.json" --evidence "$d/evidence-5s.csv" --evidence-noise margin=1,sd=1
  run "$side" "$d" filter-composite filter "$d/tables.json" --evidence "$d/evidence-5s.csv" \
    --truth "$d/truth-5s.json" --horizon 2s -o "$d/filter-composite.json"
  # Forced exact mode builds the product chain (3 million states for coffee, 8 million for
  # assembly: about 7 s and 40 s, the latter with 2 GB) and grows dearer with every sample, so it
  # runs on 1 s of evidence.
  run "$side" "$d" sample-1s sample "$d/tables.json" --seed 1 --duration 1s \
    -o "$d/truth-1s.json" --evidence "$d/evidence-1s.csv" --evidence-noise margin=1,sd=1
  run "$side" "$d" filter-exact filter "$d/tables.json" --evidence "$d/evidence-1s.csv" \
    --truth "$d/truth-1s.json" --horizon 2s -o "$d/filter-exact.json" --composite-samples 0 \
    --mode exact
  local f
  for f in filter filter-factorised filter-smooth filter-lag filter-composite filter-exact; do
    run "$side" "$d" "render-$f" render "$d/$f.json" -o "$d/$f.png" \
      --title "$name: truth, inferred, predicted, beliefs"
  done
}

# The diagnostics corpus: every error and warning message, as text and JSON (status 1 expected).
diagnostics_group() {
  local side=$1
  local files=()
  mapfile -t files < <(cd "$out/$side" && printf '%s\n' inputs/diagnostics/*.task)
  run "$side" diagnostics check check "${files[@]}"
  run "$side" diagnostics check-json check --json "${files[@]}"
}

# The shipped forecaster on a test trajectory of the shipped sample, as run.sh runs it.
forecast_group() {
  local side=$1
  run "$side" forecast forecast forecast models/reaching/forecaster-D-0.safetensors \
    --data models/reaching/test-sample --label I_to_B --traj 0 --stride 25 \
    --png forecast/forecast-I_to_B.png
}

# The evaluation in quick mode (scripts/reproduce-paper.sh --quick) at smaller settings: a
# simulated off-grid set of 5 trajectories per label (the fewest that give each label a test
# trajectory: the test fraction is 0.1), the shipped models, short strides, 2 end-to-end reaches.
eval_group() {
  local side=$1
  run "$side" eval simulate simulate -o eval/data --per-label 5 --noise 0,10,30 \
    --targets uniform --seed 3 --threads 1 -q
  run "$side" eval preview simulate --preview eval/preview.png
  run "$side" eval eval eval all --data eval/data --dataset D-0,D-0-10-30 --models models/reaching \
    --other-data -o eval/report --stride 10 --class-stride 5 --reaches 2 --table-reaches 1 \
    --loop-stride 10 --dynamics ridge --task tasks/reaching.task --no-timing -q
}

echo "compare-builds: old $old_exe"
echo "                new $new_exe"
echo "                out $out"
for side in old new; do cli_group "$side"; done
compare cli
for task in "$root"/tasks/*.task; do
  name=$(basename "$task" .task)
  for side in old new; do task_group "$side" "$name"; done
  compare "$name"
done
for side in old new; do diagnostics_group "$side"; done
compare diagnostics
notes=()
if [[ -f "$root/models/reaching/forecaster-D-0.safetensors" ]]; then
  for side in old new; do forecast_group "$side"; done
  compare forecast
else
  notes+=("forecast and eval skipped: no shipped models in models/reaching/")
fi
if [[ -f "$root/models/reaching/forecaster-D-0.safetensors" ]]; then
  if [[ $("$old_exe" eval --help 2>&1 || true) == *--no-timing* &&
        $("$new_exe" eval --help 2>&1 || true) == *--no-timing* ]]; then
    for side in old new; do eval_group "$side"; done
    compare eval
  else
    notes+=("eval skipped: a build has no 'eval --no-timing', so its reports hold clock readings")
  fi
fi

# Commands that failed in the old build. The diagnostics corpus fails on purpose (status 1), and
# `train --help` fails where the build has no training component; anything else here means a
# command line of this script no longer fits the old build, which hides what it should have
# compared (both builds failing alike counts as identical).
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "nonzero exit status in the old build: ${failed[*]}"
fi
for n in "${notes[@]+"${notes[@]}"}"; do echo "note: $n"; done
if [[ $differences == 0 ]]; then
  echo "identical ($((SECONDS - start)) s)"
  [[ $keep == 1 ]] || rm -rf "$out"
  exit 0
fi
echo "$differences files differ ($((SECONDS - start)) s); outputs kept in $out"
exit 1
