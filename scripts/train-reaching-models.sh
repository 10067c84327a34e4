#!/usr/bin/env bash
# Trains the predictors shipped in models/reaching/ (docs/models.md, "Shipped models"): the
# label-conditioned Transformer forecaster, the two baselines and the four classifiers of the
# paper, on D-0 and on D-0-10-30, with `maherp train` on one thread and fixed seeds.
#
# usage: scripts/train-reaching-models.sh [--quick] DATA_DIR OUT_DIR [MAHERP]
#   DATA_DIR  written by `maherp simulate -o DATA_DIR --noise 0,10,30` (D-0 and D-0-10-30)
#   OUT_DIR   receives the model files and, in OUT_DIR/reports/, each command's test-split report
#   MAHERP    the maherp executable (default build/release/cli/maherp; maherp-train beside it)
#   --quick   tiny stand-in models (few trajectories, one epoch) with the same names, in seconds
#   MODELS="name ..." in the environment trains only those (e.g. to run two queues side by side)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
quick=0
if [[ "${1:-}" == "--quick" ]]; then quick=1; shift; fi
if [[ $# -lt 2 ]]; then
  sed -n 6,10p "${BASH_SOURCE[0]}" >&2
  exit 2
fi
data="$1"
out="$2"
maherp="${3:-$root/build/release/cli/maherp}"
mkdir -p "$out/reports"

# The sizes were chosen to fit the training budget of a 2-core machine (docs/models.md).
if [[ $quick == 1 ]]; then
  common=(--max-trajectories 6 --epochs 1 -q)
  f_d0=(--stride 50)
  f_mix=(--stride 50)
  c_d0=(--stride 50)
  c_mix=(--stride 50)
else
  common=()
  f_d0=(--stride 20 --epochs 8 --patience 3 --target second-difference --delta-scaling per-label --lr-schedule cosine)
  f_mix=(--stride 60 --epochs 4 --patience 3 --target second-difference --delta-scaling per-label --lr-schedule cosine)
  c_d0=(--stride 20 --epochs 6 --patience 3)
  c_mix=(--stride 60 --epochs 6 --patience 3)
fi

train() {  # name, then the arguments of maherp train
  local name="$1"
  shift
  if [[ -n "${MODELS:-}" && " $MODELS " != *" $name "* ]]; then return 0; fi
  echo "== $name: maherp train $*" | tee "$out/reports/$name.txt"
  local start=$SECONDS
  /usr/bin/time -f "cpu %U user %S system, wall %e s, max rss %M KB" \
    "$maherp" train "$@" --seed 1 --threads 1 -o "$out/$name.safetensors" \
    >>"$out/reports/$name.txt" 2>&1
  echo "   done in $((SECONDS - start)) s"
  grep -v '^epoch' "$out/reports/$name.txt" | tail -n 30
}

classifier_sets=("I_to_ABC:I_to_A,I_to_B,I_to_C" "A_to_BC:A_to_B,A_to_C" "B_to_AC:B_to_A,B_to_C"
                 "C_to_AB:C_to_A,C_to_B")

# Most needed first: the D-0 forecaster and classifiers, the baselines, then D-0-10-30.
train forecaster-D-0 forecaster --data "$data" --dataset D-0 "${common[@]}" "${f_d0[@]}"
for set in "${classifier_sets[@]}"; do
  train "classifier-${set%%:*}-D-0" classifier --data "$data" --dataset D-0 --labels "${set#*:}" \
    "${common[@]}" "${c_d0[@]}"
done
for ds in D-0 D-0-10-30; do
  train "ridge-$ds" baseline --baseline dct_ridge --data "$data" --dataset "$ds" "${common[@]}"
  train "constant-velocity-$ds" baseline --baseline constant_velocity --data "$data" \
    --dataset "$ds" "${common[@]}"
done
for set in "${classifier_sets[@]}"; do
  train "classifier-${set%%:*}-D-0-10-30" classifier --data "$data" --dataset D-0-10-30 \
    --labels "${set#*:}" "${common[@]}" "${c_mix[@]}"
done
train forecaster-D-0-10-30 forecaster --data "$data" --dataset D-0-10-30 "${common[@]}" "${f_mix[@]}"
echo "all models in $out"
