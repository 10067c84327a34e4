#!/usr/bin/env bash
# Builds the libFuzzer targets and runs each with its corpus, merging new inputs back into it.
#
#   scripts/fuzz.sh [MINUTES] [NAME...]
#
# Every tests/fuzz/fuzz_NAME.cpp is a target (or only the NAMEs given); its corpus is
# tests/fuzz/corpus/NAME/, its dictionary, when there is one, tests/fuzz/NAME.dict, and extra
# libFuzzer flags, when there are any, tests/fuzz/NAME.options (one per line, # comments). Each target
# runs for MINUTES minutes (default 10), or until MAHERP_FUZZ_RUNS executions when that is set,
# under `nice -n 10`, with new inputs kept in a scratch folder. Afterwards the corpus is minimised:
# libFuzzer -merge=1 with -use_counters=0 picks, from the corpus and the new inputs, a small set
# that reaches every code edge any of them reaches; the generated inputs (named by their SHA-1)
# become that set, hand-written seeds (any other name) always stay. MINUTES 0 only minimises.
# Crashes, leaks, timeouts and sanitizer reports are written to build/fuzz/findings/NAME/.
# Prints per target the executions, the run's CPU seconds, executions per CPU second and per
# second, inputs merged and findings; exits 1 when any target found something.
set -euo pipefail
cd "$(dirname "$0")/.."

minutes=${1:-10}
[[ $# -gt 0 ]] && shift
if ! [[ "$minutes" =~ ^[0-9]+([.][0-9]+)?$ ]]; then  # 0: minimise the corpora only
  echo "usage: $0 [MINUTES] [NAME...]" >&2
  exit 2
fi
seconds=$(awk -v m="$minutes" 'BEGIN { s = int(m * 60); print (s < 1 ? 1 : s) }')
runs=${MAHERP_FUZZ_RUNS:--1}

MAHERP_WITH_FUZZ=1 scripts/install-deps.sh
launcher=()
# A compiler cache helps repeated local runs; the build is correct without one.
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake --preset fuzz "${launcher[@]}" >/dev/null
cmake --build --preset fuzz -j "$(nproc 2>/dev/null || echo 2)"

names=("$@")
if ((${#names[@]} == 0)); then
  for src in tests/fuzz/fuzz_*.cpp; do
    n=$(basename "$src" .cpp)
    names+=("${n#fuzz_}")
  done
fi

status=0
summary=()
for name in "${names[@]}"; do
  exe=build/fuzz/tests/fuzz/fuzz_$name
  corpus=tests/fuzz/corpus/$name
  findings=build/fuzz/findings/$name
  if [[ ! -x $exe ]]; then
    echo "fuzz: no target $exe (is tests/fuzz/fuzz_$name.cpp there?)" >&2
    exit 2
  fi
  mkdir -p "$corpus" "$findings"
  scratch=$(mktemp -d)
  dict=()
  [[ -f tests/fuzz/$name.dict ]] && dict=(-dict="tests/fuzz/$name.dict")
  extra=()
  if [[ -f tests/fuzz/$name.options ]]; then
    while read -r opt; do extra+=("$opt"); done < <(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "tests/fuzz/$name.options")
  fi
  log=$findings/run.log
  echo "fuzz: $name for $seconds s (runs limit $runs), corpus $corpus" >&2
  # New inputs go to the scratch folder (the first one named); the corpus is only read.
  rc=0
  cpu=0
  if [[ $minutes != 0 ]]; then
    set +e
    # The run's CPU time (user + system, all threads): on a shared machine the executions per CPU
    # second say what the target costs, the executions per second what the machine gave it.
    TIMEFORMAT='%U %S'
    cpu=$( { time nice -n 10 "$exe" "${dict[@]}" "${extra[@]}" -max_total_time="$seconds" -runs="$runs" -timeout=30 \
      -print_final_stats=1 -artifact_prefix="$findings/" "$scratch" "$corpus" > "$log" 2>&1; } 2>&1 )
    rc=$?
    set -e
    cpu=$(awk '{ printf "%.1f", $1 + $2 }' <<< "$cpu")
  else
    : > "$log"
  fi
  before=$(find "$corpus" -type f | wc -l)
  cover=$(mktemp -d)
  nice -n 10 "$exe" -merge=1 -use_counters=0 "$cover" "$corpus" "$scratch" >> "$log" 2>&1 || true
  seeds=$(find "$corpus" -type f ! -regex '.*/[0-9a-f]\{40\}' -exec sha1sum {} + | cut -c1-40)
  for f in "$corpus"/*; do
    n=$(basename "$f")
    if [[ $n =~ ^[0-9a-f]{40}$ && ! -e $cover/$n ]]; then rm -f "$f"; fi
  done
  for f in "$cover"/*; do
    n=$(basename "$f")
    [[ -e $f && ! -e $corpus/$n ]] || continue
    grep -qx "$n" <<< "$seeds" || cp "$f" "$corpus/$n"
  done
  after=$(find "$corpus" -type f | wc -l)
  rm -rf "$scratch" "$cover"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  per_cpu=$(awk -v e="${execs:-0}" -v c="$cpu" 'BEGIN { if (c > 0) printf "%.0f", e / c; else print "-" }')
  line="$name: ${execs:-0} executions, $cpu CPU s, $per_cpu exec per CPU s, ${speed:-0} exec/s, corpus $before -> $after inputs, exit $rc"
  if [[ $rc -ne 0 ]]; then
    line+=" -- FINDING: see $log and $findings/"
    status=1
  fi
  summary+=("$line")
  echo "fuzz: $line" >&2
done

echo "fuzz summary (${seconds} s per target):"
printf '  %s\n' "${summary[@]}"
exit $status
