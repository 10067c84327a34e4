#!/bin/sh
# Packages the extension as a .vsix with @vscode/vsce: copies the extension into a scratch folder
# with the production node_modules (vscode-languageclient) and runs `vsce package` there.
#   package.sh [OUT.vsix] [NODE_MODULES]   (defaults: ./maherp-task-VERSION.vsix, ./node_modules)
set -eu
ext=$(cd "$(dirname "$0")/.." && pwd)
version=$(node -p "require('$ext/package.json').version")
out=${1:-$ext/maherp-task-$version.vsix}
modules=${2:-$ext/node_modules}
if [ ! -d "$modules/@vscode/vsce" ]; then
  echo "package.sh: no $modules/@vscode/vsce; run 'npm ci' in $ext first" >&2
  exit 2
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cp -r "$ext/package.json" "$ext/package-lock.json" "$ext/extension.js" "$ext/language-configuration.json" \
  "$ext/README.md" "$ext/.vscodeignore" "$ext/syntaxes" "$ext/snippets" "$scratch/"
# The production packages only (no registry needed): the paths npm lists for them.
root=$(dirname "$modules")
(cd "$root" && npm ls --omit=dev --all --parseable 2>/dev/null) | while read -r dir; do
  rel=${dir#"$root"/}
  [ "$rel" = "$dir" ] && continue  # the root package itself
  [ -e "$scratch/$rel" ] && continue  # copied with the package it is nested in
  mkdir -p "$scratch/$(dirname "$rel")"
  cp -r "$dir" "$scratch/$rel"
done
case $out in /*) ;; *) out=$(pwd)/$out ;; esac
(cd "$scratch" && node "$modules/@vscode/vsce/vsce" package --allow-missing-repository --skip-license -o "$out")
# The package must hold the manifest, the grammar and the language client.
unzip -l "$out" | grep -q 'extension/syntaxes/task.tmLanguage.json'
unzip -l "$out" | grep -q 'extension/node_modules/vscode-languageclient/'
echo "package.sh: wrote $out"
