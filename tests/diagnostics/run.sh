#!/usr/bin/env bash
# Runs `maherp check` on diagnostics test files and compares the output with the expected files.
#
#   tests/diagnostics/run.sh MAHERP [FILE.task...]      (no FILE: every tests/diagnostics/*.task)
#
# For X.task the text output (stderr, then stdout: the diagnostics, then the summary line) must
# equal X.expected byte for byte; when X.json.expected exists, the `--json` output must equal it.
# A first line `// check-flags: FLAGS` adds FLAGS (e.g. --werror) to both runs. A first line
# `// compile-flags: FLAGS` runs `maherp compile FLAGS X.task -o OUT` instead of `check`, for the
# diagnostics of lowering; OUT is a temporary file, written as TABLES in the output.
# The exit status must be 1 when an error is printed and 0 otherwise; anything else (2, 3, a
# crash) always fails.
#
# Independently of the expected files, each X.task carries marks, comments written by hand:
#   // error CODE           the output has error[CODE] at the line the mark is on
#   // warning CODE         the same for warning[CODE]
#   ... at line N           (after the code) at line N instead (a line that cannot hold a comment)
#   ..., no output          the diagnostic is not printed with the file's check-flags (e.g. -q
#                           hides warnings), but is at that line without them
# The code in the file name must have a mark, and an empty output needs a "no output" mark.
#
# With MAHERP_UPDATE_EXPECTED=1 the expected files are rewritten from the actual output instead
# (X.json.expected only when it exists: create it empty to start one); review the diff. The marks
# are still checked. Under CI (CI=true) the switch is refused: set at all, every run fails.
set -u

if [ "${CI:-}" = true ] && [ -n "${MAHERP_UPDATE_EXPECTED+set}" ]; then
  echo "FAIL: MAHERP_UPDATE_EXPECTED is set while CI=true: CI compares with the expected files," \
    "it never rewrites them; unset MAHERP_UPDATE_EXPECTED" >&2
  exit 1
fi

if [ $# -lt 1 ]; then
  echo "usage: $0 MAHERP [FILE.task...]" >&2
  exit 2
fi
maherp=$1
shift
case "$maherp" in /*) ;; *) maherp="$PWD/$maherp" ;; esac

root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root" || exit 2

files=()
if [ $# -eq 0 ]; then
  for f in tests/diagnostics/*.task; do files+=("$f"); done
else
  for f in "$@"; do
    f=${f#"$root"/}
    files+=("$f")
  done
fi

update=${MAHERP_UPDATE_EXPECTED:-0}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failed=0

fail() {
  echo "FAIL $1: $2" >&2
  failed=1
}

# check_marks FILE TEXT-OUTPUT [FLAGS...]: the marks of FILE (see the header) against its output.
check_marks() {
  local file=$1 text=$2 name code marks line rest mark_line kind mcode named=0 quiet=0
  shift 2
  name=$(basename "$file" .task)
  code=${name%%-*}
  marks=$(grep -anoE '// (error|warning) [EW][0-9]{4}( at line [0-9]+)?(, no output)?' "$file")
  while IFS= read -r line; do
    [ -n "$line" ] || continue
    mark_line=${line%%:*}
    rest=${line#*:// }
    kind=${rest%% *}
    rest=${rest#* }
    mcode=${rest:0:5}
    case "$rest" in *" at line "*) mark_line=$(sed -E 's/.* at line ([0-9]+).*/\1/' <<< "$rest") ;; esac
    [ "$mcode" = "$code" ] && named=1
    local want="^$file:$mark_line:[0-9]+: $kind\\[$mcode\\]"
    case "$rest" in
      *", no output"*)
        quiet=1
        if grep -qE "^$file:$mark_line:[0-9]+: [a-z]+\\[$mcode\\]" "$text"; then
          fail "$file" "$kind $mcode at line $mark_line is marked 'no output' but is printed"
        fi
        local plain
        plain=$(mktemp "$tmp/plain.XXXXXX")
        "$maherp" check "$file" > "$plain" 2>&1
        if ! grep -qE "$want" "$plain"; then
          fail "$file" "without its check-flags, no $kind[$mcode] at line $mark_line (marked 'no output')"
        fi
        ;;
      *)
        if ! grep -qE "$want" "$text"; then
          fail "$file" "no $kind[$mcode] at line $mark_line, as its mark says"
        fi
        ;;
    esac
  done <<< "$marks"
  if [ "$named" = 0 ]; then
    fail "$file" "no '// error $code' or '// warning $code' mark for the code its name gives"
  fi
  if [ ! -s "$text" ] && [ "$quiet" = 0 ]; then
    fail "$file" "the output is empty but no mark says 'no output'"
  fi
}

for f in "${files[@]}"; do
  if [ ! -f "$f" ]; then
    fail "$f" "no such file"
    continue
  fi
  flags=()
  command=check
  first=$(head -n 1 "$f" | tr -d '\r')
  case "$first" in
    "// check-flags:"*) read -r -a flags <<< "${first#// check-flags:}" ;;
    "// compile-flags:"*)
      command=compile
      read -r -a flags <<< "${first#// compile-flags:}"
      flags+=(-o "$tmp/tables")
      ;;
  esac
  expected=${f%.task}.expected

  "$maherp" "$command" "${flags[@]}" "$f" > "$tmp/out" 2> "$tmp/err"
  rc=$?
  cat "$tmp/err" "$tmp/out" | sed "s|$tmp/tables|TABLES|g" > "$tmp/text"
  if grep -q '^[^ ].*: error\[' "$tmp/text"; then want=1; else want=0; fi
  if [ "$rc" -ne "$want" ]; then
    fail "$f" "exit status $rc, expected $want"
  fi
  check_marks "$f" "$tmp/text" "${flags[@]}"

  if [ "$update" = 1 ]; then
    if ! cmp -s "$tmp/text" "$expected"; then
      cp "$tmp/text" "$expected"
      echo "updated $expected"
    fi
  elif [ ! -f "$expected" ]; then
    fail "$f" "$expected is missing (run with MAHERP_UPDATE_EXPECTED=1 to create it, then review it)"
  elif ! cmp -s "$expected" "$tmp/text"; then
    fail "$f" "text output differs from $expected"
    diff -u "$expected" "$tmp/text" | sed 's/^/    /' >&2
  fi

  json=${f%.task}.json.expected
  if [ -f "$json" ]; then
    "$maherp" "$command" --json "${flags[@]}" "$f" > "$tmp/json" 2> "$tmp/jerr"
    jrc=$?
    if [ "$jrc" -ne "$want" ]; then
      fail "$f" "--json: exit status $jrc, expected $want"
    fi
    if [ -s "$tmp/jerr" ]; then
      fail "$f" "--json printed on stderr: $(head -c 200 "$tmp/jerr")"
    fi
    if [ "$update" = 1 ]; then
      if ! cmp -s "$tmp/json" "$json"; then
        cp "$tmp/json" "$json"
        echo "updated $json"
      fi
    elif ! cmp -s "$json" "$tmp/json"; then
      fail "$f" "--json output differs from $json"
      diff -u "$json" "$tmp/json" | sed 's/^/    /' >&2
    fi
  fi
done

exit $failed
