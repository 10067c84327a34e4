# Shared by the POSIX-sh command-line checks (tests/unit/*/cli_checks.sh): `expect CODE PATTERN
# ARGS...` runs `$maherp $subcommand ARGS...` and requires exit status CODE and PATTERN in its output.
# Sourced after `maherp`, `subcommand` and `work` (a scratch folder) are set; sets
# `fail=1` on a mismatch.
fail=0
expect() {  # expect CODE PATTERN ARGS...
  code=$1; pattern=$2; shift 2
  "$maherp" "$subcommand" "$@" >"$work/out.txt" 2>"$work/err.txt"
  rc=$?
  if [ "$rc" -ne "$code" ]; then echo "FAIL: $subcommand $* exited $rc, expected $code"; cat "$work/err.txt"; fail=1; return; fi
  if ! grep -q -- "$pattern" "$work/err.txt" "$work/out.txt"; then
    echo "FAIL: $subcommand $*: no '$pattern' in the output"; cat "$work/err.txt"; fail=1
  fi
}
