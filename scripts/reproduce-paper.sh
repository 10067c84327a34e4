#!/usr/bin/env bash
# Reproduces the MA-HERP paper's evaluation on this machine: simulate the reaching data, train
# the predictors, run `maherp eval all` (docs/evaluation.md).
#
# usage: scripts/reproduce-paper.sh [--quick] [OUT_DIR] [MAHERP]
#   OUT_DIR  receives data/, models/, uniform/ and report/ (default build/reproduce, or
#            build/reproduce-quick with --quick)
#   MAHERP   the maherp executable (default build/release/cli/maherp, else build/dev/cli/maherp)
#   --quick  a few minutes at most: the shipped models of models/reaching/ (stand-ins trained in
#            seconds when there are none) over a small simulated off-grid set, short strides and
#            20 end-to-end reaches
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
quick=0
if [[ "${1:-}" == "--quick" ]]; then quick=1; shift; fi
out="${1:-$root/build/reproduce$([[ $quick == 1 ]] && echo -quick)}"
maherp="${2:-}"
if [[ -z "$maherp" ]]; then
  maherp="$root/build/release/cli/maherp"
  [[ -x "$maherp" ]] || maherp="$root/build/dev/cli/maherp"
fi
[[ -x "$maherp" ]] || { echo "reproduce-paper: no maherp executable at $maherp" >&2; exit 2; }
mkdir -p "$out"
start=$SECONDS
step() { echo "== $* ($((SECONDS - start)) s)"; }

if [[ $quick == 1 ]]; then
  rm -rf "$out/data" "$out/models" "$out/report"
  step "simulate a small off-grid set (20 trajectories per label, targets uniform in the cubes)"
  "$maherp" simulate -o "$out/data" --per-label 20 --noise 0,10,30 --targets uniform --seed 3 \
    --threads 2 -q
  models="$root/models/reaching"
  if [[ ! -f "$models/forecaster-D-0.safetensors" ]]; then
    step "no shipped models in $models: train stand-ins (train-reaching-models.sh --quick)"
    models="$out/models"
    "$root/scripts/train-reaching-models.sh" --quick "$out/data" "$models" "$maherp" >"$out/train.log" 2>&1
  fi
  # The shipped models were trained on the full grid data, so --other-data: this set is one they
  # have never seen (off the grid), which is what the quick run measures.
  sets=D-0
  [[ -f "$models/forecaster-D-0-10-30.safetensors" ]] && sets=D-0,D-0-10-30
  step "eval all ($sets, short strides, 20 end-to-end reaches)"
  "$maherp" eval all --data "$out/data" --dataset "$sets" --models "$models" --other-data \
    -o "$out/report" --stride 10 --class-stride 5 --reaches 20 --table-reaches 15 \
    --loop-stride 10 --dynamics ridge --task "$root/tasks/reaching.task" -q
else
  rm -rf "$out/data" "$out/uniform" "$out/report"
  step "simulate the paper's data (1000 trajectories per label, noise 0, 10, 30 %)"
  "$maherp" simulate -o "$out/data" --noise 0,10,30 --threads 2 -q
  step "simulate the off-grid set (targets uniform inside the cubes)"
  "$maherp" simulate -o "$out/uniform" --per-label 200 --noise 0 --targets uniform --seed 2 --threads 2 -q
  step "train (scripts/train-reaching-models.sh)"
  "$root/scripts/train-reaching-models.sh" "$out/data" "$out/models" "$maherp"
  step "eval all"
  "$maherp" eval all --data "$out/data" --models "$out/models" -o "$out/report" \
    --generalisation "$out/uniform" --task "$root/tasks/reaching.task"
fi
step "done: $out/report/report.md"
