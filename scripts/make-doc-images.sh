#!/usr/bin/env bash
# Regenerates the images in docs/images/ with the project's own commands.
#
# usage: scripts/make-doc-images.sh [BUILD_DIR]     (default build/dev)
# The maherp executable and the timeline tests are taken from BUILD_DIR (built first when it is a
# configured build directory); MAHERP=... and TIMELINE_TESTS=... override the two paths.
# Other parts of the project add their images below, one block per part.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
build=${1:-build/dev}
maherp=${MAHERP:-$build/cli/maherp}
timeline_tests=${TIMELINE_TESTS:-$build/tests/unit/timeline/timeline_tests}
images=docs/images
mkdir -p "$images"

if [[ -z ${MAHERP:-} && -f $build/CMakeCache.txt ]]; then
  cmake --build "$build" --target maherp timeline_tests -j2
fi
[[ -x $maherp ]] || { echo "make-doc-images: no maherp executable at $maherp" >&2; exit 2; }

# ---- Timelines (docs/timelines.md) -----------------------------------------------------------
"$maherp" render examples/intervals/handover.json -o "$images/timeline-handover.png"
"$maherp" render examples/intervals/beliefs.json -o "$images/timeline-beliefs.png"
"$maherp" render examples/intervals/assembly-3min.json -o "$images/timeline-assembly.png"
"$maherp" render examples/intervals/assembly-3min.json --from 60 --to 80 \
  -o "$images/timeline-assembly-crop.png"
"$maherp" render examples/intervals/handover.json --tracks inferred --width 900 \
  --title "handover: inferred only, 900 px" -o "$images/timeline-handover-narrow.png"

# Witness charts: `maherp explain --png` on a bundled task.
"$maherp" explain tasks/coffee.task --composite make_coffee --png "$images/timeline-witness.png" -q >/dev/null

# Evaluation plots have no command of their own yet: the timeline tests draw them from their
# fixtures and leave them in MAHERP_TEST_IMAGES.
if [[ -x $timeline_tests ]]; then
  scratch=$(mktemp -d)
  trap 'rm -rf "$scratch"' EXIT
  MAHERP_TEST_IMAGES=$scratch "$timeline_tests" \
    --gtest_filter='line_plot.lines_are_drawn_in_series_colours:confusion.cells_are_coloured_by_row_share' \
    >/dev/null
  cp "$scratch/plot-accuracy.png" "$images/timeline-plot-accuracy.png"
  cp "$scratch/confusion.png" "$images/timeline-confusion.png"
else
  echo "make-doc-images: no timeline tests at $timeline_tests: witness and plot images left as they are" >&2
fi

# ---- Editors (docs/editors.md) -------------------------------------------------------------
# A real `maherp lsp` session drawn onto the source text (Debian's python3-pil, fonts-dejavu-core).
if /usr/bin/python3 -c 'import PIL' 2>/dev/null; then
  /usr/bin/python3 editors/screenshot/render.py "$maherp" "$root" "$images/editor-diagnostics-hover.png"
else
  echo "make-doc-images: no python3-pil: editor-diagnostics-hover.png left as it is" >&2
fi

echo "make-doc-images: images written to $images/"
