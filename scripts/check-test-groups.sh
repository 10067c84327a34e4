#!/usr/bin/env bash
# Checks that the test groups which drop out when their tools are missing are there on a machine
# that has those tools: the training parity tests (libtorch), the Python module's tests (NumPy and
# pytest) and the VS Code grammar test (node, npm and the npm registry). Run after the build and
# the tests (./test.sh), on their build folder:
#
#   scripts/check-test-groups.sh BUILD_DIR
#
# Prints per group whether it is present, left out for want of a tool (and which), or missing
# though the machine could run it; exits 1 when a group is missing, 2 on bad usage.
set -uo pipefail

if [[ $# -ne 1 || ! -f $1/CMakeCache.txt ]]; then
  echo "usage: $0 BUILD_DIR (a configured build folder, e.g. build/dev)" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
missing=()
# `ctest -N` rewrites Testing/Temporary/LastTest.log, the record of the last test run read below:
# kept aside first and put back at the end.
last_log=$build/Testing/Temporary/LastTest.log
saved_log=$(mktemp)
if [[ -f $last_log ]]; then
  cp "$last_log" "$saved_log"
  trap 'cp "$saved_log" "$last_log"; rm -f "$saved_log"' EXIT
else
  trap 'rm -f "$saved_log"' EXIT
fi

# The tests CTest has registered in the build folder whose names match REGEX (or with label L).
registered() { ctest --test-dir "$build" -N "$@" 2>/dev/null | sed -n 's/^ *Test *#[0-9]*: //p'; }
cache() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
present() { echo "check-test-groups: $1: present ($2)"; }
absent() { echo "check-test-groups: $1: left out, the machine cannot run it ($2)"; }
fail() {
  echo "check-test-groups: $1: MISSING: ${*:2}" >&2
  missing+=("$1")
}

# Training parity: libtorch is installed (Debian's package, or the Torch CMake found) and the
# training tests (gtest, discovered once built) include the Eigen/libtorch parity tests.
group="training parity (libtorch)"
torch=
if dpkg-query -W -f='${Status}' libtorch-dev 2>/dev/null | grep -q 'install ok installed'; then
  torch="libtorch-dev is installed"
elif [[ -n $(cache Torch_DIR) && $(cache Torch_DIR) != *NOTFOUND* ]]; then
  torch="CMake found Torch in $(cache Torch_DIR)"
fi
parity=$(registered -R '^Parity\.' | wc -l)
if ((parity > 0)); then
  present "$group" "$parity Parity.* tests"
elif [[ -n $torch ]]; then
  fail "$group" "$torch, but no Parity.* test is registered in $build (MAHERP_BUILD_TRAINING is" \
    "'$(cache MAHERP_BUILD_TRAINING)'; registered: $(registered -R '^training' | tr '\n' ' '))"
else
  absent "$group" "libtorch-dev is not installed: MAHERP_WITH_TRAINING=1 scripts/install-deps.sh"
fi

# Python: an interpreter CMake may pick (the one in the cache, python3 on PATH, /usr/bin/python3)
# imports NumPy and pytest, and every python/tests/test_*.py is a registered test (label python).
group="Python tests (pytest)"
python=
for candidate in "$(cache Python3_EXECUTABLE)" "$(command -v python3)" /usr/bin/python3; do
  if [[ -n $candidate && -x $candidate ]] &&
    "$candidate" -c 'import numpy, pytest' 2>/dev/null; then
    python=$candidate
    break
  fi
done
files=$(find "$src/python/tests" -maxdepth 1 -name 'test_*.py' | wc -l)
tests=$(registered -L '^python$' | wc -l)
if ((tests > 0 && tests == files)); then
  present "$group" "$tests of $files test files"
elif [[ -n $python ]]; then
  fail "$group" "$python imports NumPy and pytest, but $tests of the $files python/tests/test_*.py" \
    "files are registered tests in $build (the module also needs python3-dev and pybind11-dev;" \
    "CMake says why at configure time)"
elif ((tests > 0)); then
  fail "$group" "$tests of the $files python/tests/test_*.py files are registered tests in $build"
else
  absent "$group" "no python3 imports both NumPy and pytest:" \
    "apt-get install python3-numpy python3-pytest"
fi

# The VS Code grammar test: it installs the locked npm packages into BUILD_DIR/vscode-npm and
# reports itself skipped when it cannot. The packages are reachable when that install succeeded
# or the registry answers; then the test must be registered and must have had its packages.
group="VS Code grammar test (npm)"
npm_dir=$build/vscode-npm
lock=$src/editors/vscode/package-lock.json
installed=0
if [[ -d $npm_dir/node_modules ]] && cmp -s "$lock" "$npm_dir/package-lock.json"; then
  installed=1
fi
grammar=$(registered -R '^editors/vscode/grammar$' | wc -l)
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  absent "$group" "node or npm is not installed: scripts/install-deps.sh installs them"
elif ((installed == 0)) &&
  ! version=$(timeout 120 npm view vscode-textmate version --fetch-retries=0 2>/dev/null); then
  absent "$group" "the npm registry does not answer 'npm view vscode-textmate version'"
elif ((grammar == 0)); then
  fail "$group" "the npm packages are reachable, but editors/vscode/grammar is not a registered" \
    "test in $build"
elif ((installed == 0)); then
  fail "$group" "the npm registry answers (vscode-textmate $version), but the test's own" \
    "'npm ci' into $npm_dir did not succeed, so it was skipped or never ran (its log, if it" \
    "ran: $npm_dir/npm-ci.log)"
elif awk '/Testing: editors\/vscode\/grammar$/ { on = 1 } on && /^SKIPPED/ { found = 1 }
           on && /"editors\/vscode\/grammar" end time/ { on = 0 } END { exit !found }' \
  "$saved_log"; then
  fail "$group" "its packages are installed, but its last run reported SKIPPED" \
    "($last_log)"
else
  present "$group" "registered, its npm packages installed in $npm_dir"
fi

if ((${#missing[@]} > 0)); then
  list=$(printf '%s; ' "${missing[@]}")
  echo "check-test-groups: missing test groups: ${list%; }" >&2
  exit 1
fi
echo "check-test-groups: no group is missing that this machine can run"
