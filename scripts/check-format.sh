#!/usr/bin/env bash
# Checks that every line of C and C++ changed since BASE is formatted as .clang-format says
# (clang-format 14). Only changed lines: most files predate the check and are not formatted.
#
#   scripts/check-format.sh [BASE]     (default: the commit named in .ci/format-base)
#
# The lines that differ between BASE and the working tree (committed or not; untracked files are
# not looked at) go through `git clang-format --diff`. A file renamed since BASE counts with the
# lines edited in it only: git clang-format's own diff has no rename detection and would take a
# moved file for a new one, every line changed. Exits 1, printing the changes clang-format would
# make, when a changed line is not formatted; 2 when the check cannot run.
set -euo pipefail
cd "$(dirname "$0")/.."

extensions=c,cc,cpp,cxx,h,hh,hpp,hxx
base=${1:-$(tr -d '[:space:]' <.ci/format-base)}

# One version: another clang-format formats some constructs differently.
for tool in git-clang-format-14 clang-format-14; do
  if ! command -v "$tool" >/dev/null; then
    echo "check-format: $tool not found (scripts/install-deps.sh installs clang-format-14)" >&2
    exit 2
  fi
done
if ! git rev-parse --verify --quiet "$base^{commit}" >/dev/null; then
  # A shallow clone holds no history to tell changed lines from old ones: say so and check
  # nothing rather than fail every run of such a clone (a full clone must have the base).
  if [[ $(git rev-parse --is-shallow-repository) == true ]]; then
    echo "check-format: skipped: this clone is shallow and lacks the base commit '$base'" \
      "(git fetch --unshallow to check)" >&2
    exit 0
  fi
  echo "check-format: the base commit '$base' is not in this clone" >&2
  exit 2
fi
if ! git merge-base --is-ancestor "$base" HEAD; then
  echo "check-format: the base commit '$base' is not an ancestor of HEAD" >&2
  exit 2
fi

# What to compare with: BASE, with every file renamed since then already under its new name (its
# content as in BASE), as a commit of its own (git clang-format takes commits only).
compare=$(git rev-parse "$base^{commit}")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
renamed=0
GIT_INDEX_FILE=$tmp/index git read-tree "$compare"
while IFS= read -r -d '' status && IFS= read -r -d '' old && IFS= read -r -d '' new; do
  [[ $status == R* ]] || continue
  IFS= read -r -d '' entry < <(git ls-tree -z "$compare" -- "$old")
  meta=${entry%%$'\t'*}  # "MODE blob OBJECT"
  mode=${meta%% *}
  object=${meta##* }
  GIT_INDEX_FILE=$tmp/index git update-index --force-remove -- "$old"
  GIT_INDEX_FILE=$tmp/index git update-index --add --cacheinfo "$mode,$object,$new"
  renamed=$((renamed + 1))
done < <(git diff -M --diff-filter=R --name-status -z "$compare")
if ((renamed > 0)); then
  tree=$(GIT_INDEX_FILE=$tmp/index git write-tree)
  compare=$(GIT_AUTHOR_NAME=check-format GIT_AUTHOR_EMAIL=check-format@localhost \
    GIT_COMMITTER_NAME=check-format GIT_COMMITTER_EMAIL=check-format@localhost \
    git commit-tree "$tree" -p "$compare" -m "$base with the files renamed since then renamed")
fi

# git-clang-format 14 exits 0 whether or not it found something: its output says.
out=$(git-clang-format-14 --binary "$(command -v clang-format-14)" --extensions "$extensions" \
  --diff -q "$compare" --)
if [[ -n $out ]]; then
  printf '%s\n' "$out"
  echo "check-format: lines changed since ${base:0:12} are not formatted: the diff above is what" \
    "clang-format-14 would change there (scripts/check-format.sh | git apply applies it)" >&2
  exit 1
fi
echo "check-format: every C/C++ line changed since ${base:0:12} is formatted ($renamed renamed files)"
