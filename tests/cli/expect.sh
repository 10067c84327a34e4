# Shared by the command-line behaviour scripts: a scratch folder, pass/fail counters and the two
# checks they make. Sourced after `maherp` and `src` are set.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
passes=0

expect_rc() {  # expect_rc WANT DESCRIPTION COMMAND...
  local want=$1 what=$2
  shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [[ $got -ne $want ]]; then
    echo "FAIL: $what: exit $got, expected $want"
    sed 's/^/  | /' "$tmp/err" | head -5
    failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}
expect_grep() {  # expect_grep FILE PATTERN DESCRIPTION
  if grep -q -- "$2" "$1"; then passes=$((passes + 1)); else
    echo "FAIL: $3: '$2' not found in $(basename "$1")"
    sed 's/^/  | /' "$1" | head -5
    failures=$((failures + 1))
  fi
}
