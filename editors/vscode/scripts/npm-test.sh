#!/bin/sh
# Runs one of the extension's npm-based tests for CTest: installs the locked npm packages into
# WORK_DIR (once), then runs the test. Exits 77 (CTest's SKIP_RETURN_CODE) when node or npm is
# missing or the packages cannot be installed (no registry), so the test shows as skipped.
#   npm-test.sh WORK_DIR SOURCE_DIR grammar|package
set -eu
work=$1
src=$2
what=$3
ext=$src/editors/vscode
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "SKIPPED: node or npm is not installed" >&2
  exit 77
fi
mkdir -p "$work"
if [ ! -d "$work/node_modules" ] || ! cmp -s "$ext/package-lock.json" "$work/package-lock.json"; then
  cp "$ext/package.json" "$ext/package-lock.json" "$work/"
  if ! (cd "$work" && npm ci --no-audit --no-fund --loglevel=error >npm-ci.log 2>&1); then
    echo "SKIPPED: 'npm ci' failed (no npm registry?); see $work/npm-ci.log" >&2
    rm -rf "$work/node_modules"
    exit 77
  fi
fi
case $what in
  grammar) NODE_PATH=$work/node_modules exec node "$ext/test/grammar-test.js" "$src" ;;
  package) exec sh "$ext/scripts/package.sh" "$work/maherp-task.vsix" "$work/node_modules" ;;
  *) echo "unknown test '$what'" >&2; exit 2 ;;
esac
