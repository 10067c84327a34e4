#!/bin/sh
# `maherp train` end to end: exit codes and messages on bad input, a tiny run, and Ctrl-C
# (SIGINT) during training leaving no model file behind.
# usage: cli_checks.sh MAHERP WORKDIR
maherp=$1
work=$2
rm -rf "$work" && mkdir -p "$work" || exit 1
subcommand=train
. "$(dirname "$0")/../../cli/expect_exit.sh"
"$maherp" simulate --out "$work/data" --labels I_to_A --per-label 10 --noise 0 -q || { echo "FAIL: simulate"; exit 1; }
small="--window 40 --horizon 10 --stride 20 --d-model 8 --heads 2 --layers 1 --ffn 16"
tiny="$small -q"
expect 2 "usage: maherp train" 
# The maherp tool's argument reader words the generic errors, as for every other command.
expect 2 "unknown option '--frobnicate'" forecaster --data "$work/data" -o "$work/m" --frobnicate 1
expect 2 "epochs: must be a whole number in 0..100000, not 'many'" forecaster --data "$work/data" -o "$work/m" --epochs many
expect 2 "option '--data' needs a value" forecaster -o "$work/m" --data
expect 2 "train takes one of forecaster, classifier or baseline" --data "$work/data" -o "$work/m"
expect 2 "-o MODEL is required" forecaster --data "$work/data"
expect 1 "unknown predictor kind 'lstm'" lstm --data "$work/data" -o "$work/m"
expect 1 "$work/nowhere" forecaster --data "$work/nowhere" -o "$work/m"
expect 1 "no label 'I_to_B'" forecaster --data "$work/data" --labels I_to_B -o "$work/m"
expect 1 "W + P = 300 is longer" forecaster --data "$work/data" --window 250 --horizon 50 -o "$work/m"
[ -e "$work/m" ] && { echo "FAIL: a failed run wrote $work/m"; fail=1; }
# A corrupt data set: the checksum of its q array no longer matches.
cp -r "$work/data" "$work/corrupt" && printf 'x' | dd of="$work/corrupt/I_to_A/q.f64" bs=1 seek=100 conv=notrunc 2>/dev/null
expect 1 "q.f64" forecaster --data "$work/corrupt" -o "$work/m" $tiny
expect 0 "wrote $work/ok.safetensors" forecaster --data "$work/data" -o "$work/ok.safetensors" --epochs 1 $tiny
[ -s "$work/ok.safetensors" ] || { echo "FAIL: no model written"; fail=1; }
# --init: a model of other sizes is refused with the file's name and what differs; one of the same
# sizes is the starting point (no epoch: its weights unchanged, best epoch 0).
expect 2 "needs global, per-label or sqrt" forecaster --data "$work/data" -o "$work/m" --loss-weighting cubic
expect 2 "option --target needs difference or second-difference, not 'jerk'" forecaster --data "$work/data" -o "$work/m" --target jerk
expect 2 "option --delta-scaling needs global or per-label, not 'per-joint'" forecaster --data "$work/data" -o "$work/m" --delta-scaling per-joint
expect 1 "needs --loss-weighting global" forecaster --data "$work/data" -o "$work/m" --delta-scaling per-label --loss-weighting sqrt $tiny
expect 2 "option --lr-schedule needs constant or cosine, not 'step'" forecaster --data "$work/data" -o "$work/m" --lr-schedule step
# The model file's spellings are not the command line's.
expect 2 "option --target needs difference or second-difference, not 'second_difference'" forecaster --data "$work/data" -o "$work/m" --target second_difference
expect 2 "option --loss-weighting needs global, per-label or sqrt, not 'sqrt_per_label'" forecaster --data "$work/data" -o "$work/m" --loss-weighting sqrt_per_label
expect 1 "unknown baseline 'ridge' (dct_ridge or constant_velocity)" baseline --data "$work/data" -o "$work/m" --baseline ridge
expect 1 "ok.safetensors: the --init model has target difference where this training has second_difference" forecaster \
  --data "$work/data" -o "$work/m" --init "$work/ok.safetensors" --target second-difference $tiny
expect 1 "ok.safetensors: the --init model has d_model 8 where this training has 16" forecaster --data "$work/data" \
  -o "$work/m" --init "$work/ok.safetensors" --window 40 --horizon 10 --d-model 16 --heads 2 --layers 1 --ffn 16 -q
[ -e "$work/m" ] && { echo "FAIL: a refused --init wrote $work/m"; fail=1; }
expect 0 "from $work/ok.safetensors, validation loss" forecaster --data "$work/data" -o "$work/tuned.safetensors" \
  --init "$work/ok.safetensors" --epochs 0 --loss-weighting sqrt --learning-rate 1e-4 $tiny
expect 0 "validation I_to_A (1 trajectories)" forecaster --data "$work/data" -o "$work/tuned.safetensors" \
  --init "$work/ok.safetensors" --epochs 1 --lr 1e-4 $tiny
# SIGINT while training: exit 1, "interrupted", no file, no temporary.
# A background job of a non-interactive shell starts with SIGINT ignored, and the tool installs
# its handler only once running: wait for its first epoch line (not a fixed sleep, which a loaded
# machine outlasts) so that the signal cannot arrive before the handler.
"$maherp" train forecaster --data "$work/data" -o "$work/int.safetensors" --epochs 100000 --patience 100000 $small \
  >"$work/out.txt" 2>"$work/err.txt" &
pid=$!
trap 'kill $pid 2>/dev/null' EXIT  # never leave it running if this script is stopped
waited=0
until grep -q "^epoch 1/" "$work/err.txt" || [ $waited -ge 300 ]; do sleep 1; waited=$((waited + 1)); done
kill -INT $pid
wait $pid
rc=$?
[ "$rc" -eq 1 ] || { echo "FAIL: interrupted training exited $rc"; cat "$work/err.txt"; fail=1; }
grep -q "interrupted: nothing written" "$work/err.txt" || { echo "FAIL: no interruption message"; cat "$work/err.txt"; fail=1; }
[ -e "$work/int.safetensors" ] && { echo "FAIL: interrupted training wrote a model"; fail=1; }
ls -a "$work" | grep -q '\.tmp\.' && { echo "FAIL: a temporary file was left behind"; fail=1; }
[ $fail -eq 0 ] && echo "all maherp train checks passed"
exit $fail
