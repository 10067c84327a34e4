#!/usr/bin/env bash
# The main job: builds maherp, checks and compiles every bundled task, samples 30 s of each with
# synthetic evidence, runs the filter on that evidence and renders truth, inferred, predicted and
# beliefs in one chart, and draws the witness scenario of every composite. Results go to out/.
set -euo pipefail
cd "$(dirname "$0")"

scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)

cmake --preset app >/dev/null
cmake --build --preset app -j "$jobs"
maherp=build/app/cli/maherp
mkdir -p out

# The Python module (built above when python3-dev and pybind11-dev are installed): a maherp.pth in
# the user site of `python3` (and of the Python it was built for) puts build/app/python on the
# path, so that `python3 -c "import maherp"` works; MAHERP_PYTHON_USER_SITE=0 leaves the user
# site alone (then use PYTHONPATH=build/app/python).
python=$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' build/app/CMakeCache.txt 2>/dev/null || true)
if [[ -d build/app/python/maherp && -n "$python" ]]; then
  echo "== python"
  if [[ "${MAHERP_PYTHON_USER_SITE:-1}" == 1 ]]; then
    for py in python3 "$python"; do
      command -v "$py" >/dev/null || continue
      site=$("$py" -m site --user-site 2>/dev/null) || continue
      [[ -f "$site/maherp.pth" && $(cat "$site/maherp.pth") == "$PWD/build/app/python" ]] && continue
      mkdir -p "$site" && echo "$PWD/build/app/python" >"$site/maherp.pth"
      echo "  import     $site/maherp.pth -> $PWD/build/app/python"
    done
  else
    echo "  import     PYTHONPATH=$PWD/build/app/python python3 -c 'import maherp'"
  fi
  PYTHONPATH="$PWD/build/app/python" "$python" examples/python/filter_demo.py tasks/coffee.task \
    --seconds 30 --seed 1 --out out/python | sed 's/^/  /'
fi

echo "== check"
"$maherp" check tasks/*.task

for task in tasks/*.task; do
  name=$(basename "$task" .task)
  echo "== $name"
  "$maherp" compile "$task" -o "out/$name.tables.json" -q
  echo "  tables     out/$name.tables.json"
  "$maherp" convert "out/$name.tables.json" -o "out/$name.tables.bin" --format binary -q
  echo "  binary     out/$name.tables.bin (same tables, fast to load)"
  "$maherp" sample "out/$name.tables.json" --seed 1 --duration 30s -o "out/$name.intervals.json"
  echo "  sample     out/$name.intervals.json (30 s, seed 1)"
  "$maherp" render "out/$name.intervals.json" -o "out/$name.png"
  echo "  timeline   out/$name.png"
  "$maherp" sample "out/$name.tables.json" --seed 1 --duration 30s -o "out/$name.truth.json" \
    --evidence "out/$name.evidence.csv" --evidence-noise margin=1,sd=1 -q
  echo "  evidence   out/$name.evidence.csv (synthetic: margin=1, sd=1, seed 1)"
  # Composite beliefs without a closed form are Monte Carlo estimates costing tens of
  # milliseconds or more per sample (docs/filter.md); the main job leaves those strips out.
  "$maherp" filter "out/$name.tables.json" --evidence "out/$name.evidence.csv" \
    --truth "out/$name.truth.json" -o "out/$name.filter.json" --horizon 2s \
    --composite-samples 0 | sed 's/^/    /'
  "$maherp" render "out/$name.filter.json" -o "out/$name.filter.png" \
    --title "$name: truth, inferred, predicted, beliefs"
  echo "  filter     out/$name.filter.json, chart out/$name.filter.png"
  "$maherp" explain "$task" --png-dir "out/$name.witness" -q >"out/$name.explain.txt"
  echo "  witnesses  out/$name.witness/*.png (explanation in out/$name.explain.txt)"
done

# The shipped D-0 forecaster on a test trajectory of the shipped sample (docs/models.md), once the
# trained models are in models/reaching/.
if [[ -f models/reaching/forecaster-D-0.safetensors ]]; then
  echo "== forecast"
  "$maherp" forecast models/reaching/forecaster-D-0.safetensors --data models/reaching/test-sample \
    --label I_to_B --traj 0 --stride 25 --png out/forecast-I_to_B.png | sed 's/^/    /'
  echo "  forecast   out/forecast-I_to_B.png (forecaster-D-0, I_to_B test trajectory 0: 50 steps every 25 samples)"
fi

# The paper's evaluation in quick mode (docs/evaluation.md): the shipped models over a small
# simulated off-grid set; `scripts/reproduce-paper.sh` without --quick is the full run.
echo "== evaluation (quick)"
scripts/reproduce-paper.sh --quick out/reproduce "$maherp" | sed 's/^/  /'
echo "  report     out/reproduce/report/report.md"
