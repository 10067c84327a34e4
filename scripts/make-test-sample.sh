#!/usr/bin/env bash
# Cuts the small shipped test sample (models/reaching/test-sample/) out of a full reaching data set.
#
#   scripts/make-test-sample.sh SOURCE_DIR [OUT_DIR] [PER_LABEL]
#
# Takes, per label, the first PER_LABEL (default 3) trajectories of SOURCE_DIR's test split and
# writes them as a data set of its own in the maherp.dataset format (docs/datasets.md): the
# joint angles at every noise level of the source (q, noise_amplitude), wrist paths and targets;
# the other arrays (velocities, muscle states, solver figures) are left out. Every trajectory of
# the sample is in its test split, and the manifest's checksums are recomputed (FNV-1a 64). The
# source indices are kept in the manifest's "summary". SOURCE_DIR is only read; OUT_DIR (default
# models/reaching/test-sample) is replaced as a whole, through a temporary folder and a rename.
# Needs bash, jq, od and dd.
set -euo pipefail

if [[ $# -lt 1 || $# -gt 3 ]]; then
  echo "usage: $0 SOURCE_DIR [OUT_DIR] [PER_LABEL]" >&2
  exit 2
fi
src=$1
out=${2:-$(dirname "$0")/../models/reaching/test-sample}
per=${3:-3}
manifest=$src/manifest.json
[[ -f $manifest ]] || { echo "make-test-sample: $manifest: no such file" >&2; exit 1; }
[[ $per =~ ^[1-9][0-9]*$ ]] || { echo "make-test-sample: PER_LABEL must be a positive whole number, not '$per'" >&2; exit 2; }
command -v jq >/dev/null || { echo "make-test-sample: needs jq (apt-get install jq)" >&2; exit 1; }

# 64-bit FNV-1a of a file's bytes, as the manifest writes it (bash arithmetic wraps modulo 2^64).
fnv1a64() {
  local h=$((0xcbf29ce484222325)) b
  for b in $(od -An -v -tu1 "$1"); do h=$(((h ^ b) * 0x100000001b3)); done
  printf 'fnv1a64:%016x' "$h"
}

samples=$(jq -r '.samples' "$manifest")
mapfile -t labels < <(jq -r '.labels[]' "$manifest")
mapfile -t levels < <(jq -r '.noise.levels[]' "$manifest")

parent=$(dirname "$out")
mkdir -p "$parent"
tmp=$(mktemp -d "$parent/.test-sample.XXXXXX")
chmod 755 "$tmp"
trap 'rm -rf "$tmp"' EXIT

arrays='[]'
test_split='{}'
sources='{}'
# Copies trajectories `picks` of one array (record = bytes per trajectory) into the sample.
cut_array() {  # label name noise record_bytes shape_tail_json
  local label=$1 name=$2 noise=$3 record=$4 tail=$5
  local file
  file=$(jq -r --arg l "$label" --arg n "$name" --argjson p "$noise" \
    '.arrays[] | select(.label == $l and .name == $n and .noise == $p) | .file' "$manifest")
  [[ -n $file ]] || { echo "make-test-sample: $manifest has no array '$name' (noise $noise) for '$label'" >&2; exit 1; }
  mkdir -p "$tmp/$label"
  : > "$tmp/$file"
  local k
  for k in "${picks[@]}"; do
    dd if="$src/$file" bs="$record" skip="$k" count=1 status=none >> "$tmp/$file"
  done
  local got=$(($(stat -c %s "$tmp/$file")))
  if ((got != record * ${#picks[@]})); then
    echo "make-test-sample: $src/$file is shorter than its manifest says" >&2
    exit 1
  fi
  arrays=$(jq -c --arg l "$label" --arg n "$name" --argjson p "$noise" --arg f "$file" \
    --argjson shape "[${#picks[@]}$tail]" --arg c "$(fnv1a64 "$tmp/$file")" \
    '. + [{label: $l, name: $n, noise: $p, file: $f, dtype: "float64", shape: $shape, checksum: $c}]' <<< "$arrays")
}

for label in "${labels[@]}"; do
  mapfile -t picks < <(jq -r --arg l "$label" --argjson n "$per" '.split.test[$l][:$n][]' "$manifest")
  if ((${#picks[@]} < per)); then
    echo "make-test-sample: label '$label' has only ${#picks[@]} test trajectories (wanted $per)" >&2
    exit 1
  fi
  for p in "${levels[@]}"; do
    cut_array "$label" q "$p" $((samples * 3 * 8)) ", $samples, 3"
    ((p == 0)) || cut_array "$label" noise_amplitude "$p" 24 ", 3"
  done
  cut_array "$label" wrist 0 $((samples * 3 * 8)) ", $samples, 3"
  cut_array "$label" target 0 24 ", 3"
  test_split=$(jq -c --arg l "$label" --argjson n "$per" '. + {($l): [range($n)]}' <<< "$test_split")
  sources=$(jq -c --arg l "$label" --argjson k "$(printf '%s\n' "${picks[@]}" | jq -s -c .)" '. + {($l): $k}' <<< "$sources")
done

jq --argjson per "$per" --argjson arrays "$arrays" --argjson test "$test_split" --argjson sources "$sources" \
  --arg from "$(fnv1a64 "$manifest")" '
  .summary = {reaches: ($per * (.labels | length)),
              test_sample: "the first trajectories of each label'"'"'s test split of a full data set, cut by scripts/make-test-sample.sh",
              source_manifest: $from, source_per_label: .per_label, source_indices: $sources}
  | .per_label = $per
  | .split.test = $test
  | .arrays = $arrays' "$manifest" > "$tmp/manifest.json"

rm -rf "$out.old"
[[ -e $out ]] && mv "$out" "$out.old"
mv "$tmp" "$out"
rm -rf "$out.old"
trap - EXIT
echo "make-test-sample: wrote $out ($(du -sh "$out" | cut -f1), $per test trajectories per label)"
