#!/usr/bin/env bash
# Command-line behaviour of `maherp forecast` on the shipped test sample with hand-made model files:
# figures against an independent awk computation, bad input (exit 1, nothing written), the plot.
# usage: forecast_cli_test.sh MAHERP SOURCE_DIR
set -u
maherp=$1
src=$2
source "$(dirname "$0")/expect.sh"
expect_absent() {  # expect_absent FILE DESCRIPTION
  if [[ -e "$1" ]]; then echo "FAIL: $2: $(basename "$1") was written"; failures=$((failures + 1)); else passes=$((passes + 1)); fi
}
sample=$src/models/reaching/test-sample

# A model file in the safetensors layout (docs/models.md): 8-byte little-endian header length, the
# JSON header padded with spaces to a multiple of 8, then float32 data.
# write_model OUT HEADER_JSON DATA_HEX (the data as a string of \xNN escapes)
write_model() {
  local header=$2
  while (((${#header} + 8) % 8)); do header+=" "; done
  local n=${#header} le="" i
  for ((i = 0; i < 8; i++)); do le+=$(printf '\\x%02x' $(((n >> (8 * i)) & 255))); done
  printf "$le" >"$1"
  printf '%s' "$header" >>"$1"
  printf "$3" >>"$1"
}
one='\x00\x00\x80\x3f' zero='\x00\x00\x00\x00'
identity="$one$zero$zero$zero$one$zero$zero$zero$one"
# constant_velocity: x̂_{W-1+s} = x_{W-1} + s (x_{W-1} - x_{W-2}); W = 2, P = 3, two labels.
cv_header() {  # cv_header W P
  printf '{"__metadata__":{"architecture":"constant_velocity","labels":"[\\"I_to_A\\",\\"B_to_C\\"]","channels":"[\\"q1\\",\\"q2\\",\\"q3\\"]","window":"%s","horizon":"%s"},"residual_covariance":{"dtype":"F32","shape":[2,3,3],"data_offsets":[0,72]}}' "$1" "$2"
}
write_model "$tmp/cv.safetensors" "$(cv_header 2 3)" "$identity$identity"
write_model "$tmp/cv-long.safetensors" "$(cv_header 200 60)" "$identity$identity"
write_model "$tmp/classifier.safetensors" \
  '{"__metadata__":{"architecture":"transformer_classifier","labels":"[\"a\",\"b\"]","channels":"[\"q1\",\"q2\",\"q3\"]","window":"10"}}' ""

# The reference: constant-velocity forecasts of 3 steps from every start, RMSE and the mean
# per-forecast Pearson correlation per joint, from the raw float64 samples (trajectory K of FILE).
reference() {  # reference FILE K
  od -An -v -tf8 -w24 -j $(($2 * 251 * 24)) -N $((251 * 24)) "$1" | awk '
    { for (j = 1; j <= 3; j++) x[NR - 1, j] = $j; T = NR }
    END {
      for (j = 1; j <= 3; j++) {
        se = 0; n = 0; psum = 0; pn = 0
        for (s = 0; s + 5 <= T; s++) {
          ma = 0; mb = 0
          for (m = 1; m <= 3; m++) {
            p[m] = x[s + 1, j] + m * (x[s + 1, j] - x[s, j]); t[m] = x[s + 1 + m, j]
            se += (p[m] - t[m]) ^ 2; n++; ma += p[m] / 3; mb += t[m] / 3
          }
          sab = 0; saa = 0; sbb = 0
          for (m = 1; m <= 3; m++) { sab += (p[m] - ma) * (t[m] - mb); saa += (p[m] - ma) ^ 2; sbb += (t[m] - mb) ^ 2 }
          if (saa > 0 && sbb > 0) { psum += sab / sqrt(saa * sbb); pn++ }
        }
        printf "q%d %.9g %.9g %d\n", j, sqrt(se / n), (pn ? psum / pn : 0), s
      }
    }'
}
# Compares `maherp forecast`'s table with the reference (float32 inference: relative 1e-3).
compare() {  # compare DESCRIPTION REFERENCE_FILE
  if awk 'NR == FNR { r[$1] = $2; c[$1] = $3; next }
          $1 ~ /^q[123]$/ { seen++; d = $2 - r[$1]; if (d < 0) d = -d; e = $3 - c[$1]; if (e < 0) e = -e
                            if (d > 1e-3 * r[$1] + 1e-7 || e > 1e-3) { print "  " $0 " vs " r[$1] " " c[$1]; bad = 1 } }
          END { exit bad || seen != 3 }' "$2" "$tmp/out"; then
    passes=$((passes + 1))
  else
    echo "FAIL: $1: figures differ from the reference"
    failures=$((failures + 1))
  fi
}

expect_rc 0 "forecast D-0" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --label I_to_A --traj 1
reference "$sample/I_to_A/q.f64" 1 >"$tmp/ref0"
compare "constant velocity on D-0" "$tmp/ref0"
expect_grep "$tmp/out" "forecasts: 247 of 3 steps, window starts every 1 samples" "every window start"
expect_grep "$tmp/out" "I_to_A test trajectory 1 (D-0, trajectory 1, noise 0 %)" "which trajectory"
expect_rc 0 "forecast D-30" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --dataset D-30 --label B_to_C --traj 2
reference "$sample/B_to_C/q_noise30.f64" 2 >"$tmp/ref30"
compare "constant velocity on D-30" "$tmp/ref30"
# In the pooled set, test trajectory 3 + k is trajectory k at the second level (10 %).
expect_rc 0 "forecast D-0-10-30" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --dataset D-0-10-30 \
  --label I_to_A --traj 4 --stride 7
expect_grep "$tmp/out" "I_to_A test trajectory 4 (D-0-10-30, trajectory 1, noise 10 %)" "pooled trajectory"
expect_grep "$tmp/out" "forecasts: 36 of 3 steps, window starts every 7 samples" "stride 7: starts 0..245"

expect_rc 0 "forecast with a plot" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --label I_to_A \
  --traj 0 --stride 10 --png "$tmp/plot.png"
expect_grep "$tmp/out" "wrote $tmp/plot.png" "says where the plot is"
if [[ "$(head -c 8 "$tmp/plot.png" | od -An -tx1 | tr -d ' \n')" == 89504e470d0a1a0a ]]; then
  passes=$((passes + 1)); else echo "FAIL: the plot is not a PNG"; failures=$((failures + 1)); fi

# Bad input: a sentence, exit 1, no plot.
expect_rc 1 "missing model" "$maherp" forecast "$tmp/none.safetensors" --data "$sample" --label I_to_A --traj 0 --png "$tmp/bad.png"
expect_grep "$tmp/err" "none.safetensors" "the missing file is named"
head -c 20 "$tmp/cv.safetensors" >"$tmp/cut.safetensors"
expect_rc 1 "truncated model" "$maherp" forecast "$tmp/cut.safetensors" --data "$sample" --label I_to_A --traj 0 --png "$tmp/bad.png"
expect_grep "$tmp/err" "cut.safetensors: the header length" "truncation explained"
expect_rc 1 "a classifier" "$maherp" forecast "$tmp/classifier.safetensors" --data "$sample" --label I_to_A --traj 0 --png "$tmp/bad.png"
expect_grep "$tmp/err" "is a classifier; maherp forecast runs forecasters" "classifier refused"
expect_rc 1 "label unknown to the model" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --label C_to_A --traj 0 --png "$tmp/bad.png"
expect_grep "$tmp/err" "the model has no label 'C_to_A' (it knows I_to_A, B_to_C)" "model labels listed"
expect_rc 1 "K out of range" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --label I_to_A --traj 3 --png "$tmp/bad.png"
expect_grep "$tmp/err" "label I_to_A has 3 test trajectories in data set D-0 (K from 0 to 2)" "range given"
expect_rc 1 "unknown data set" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --dataset D-50 --label I_to_A --traj 0 --png "$tmp/bad.png"
expect_grep "$tmp/err" "holds no data set 'D-50'" "data sets listed"
expect_rc 1 "trajectory shorter than W + P" "$maherp" forecast "$tmp/cv-long.safetensors" --data "$sample" --label I_to_A --traj 0 --png "$tmp/bad.png"
expect_grep "$tmp/err" "fewer than W + P = 200 + 60 = 260" "length explained"
cp -r "$sample" "$tmp/broken"
printf '\x01' | dd of="$tmp/broken/I_to_A/q.f64" bs=1 seek=100 conv=notrunc status=none
expect_rc 1 "a checksum failure" "$maherp" forecast "$tmp/cv.safetensors" --data "$tmp/broken" --label I_to_A --traj 0 --png "$tmp/bad.png"
expect_grep "$tmp/err" "I_to_A/q.f64" "the bad array is named"
expect_rc 2 "a plot into a missing folder" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --label I_to_A --traj 0 --png "$tmp/no/such/dir/p.png"
expect_absent "$tmp/bad.png" "bad input"
expect_rc 2 "no --traj" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --label I_to_A
expect_rc 2 "a bad stride" "$maherp" forecast "$tmp/cv.safetensors" --data "$sample" --label I_to_A --traj 0 --stride 0
expect_rc 2 "no model" "$maherp" forecast --data "$sample" --label I_to_A --traj 0

echo "forecast_cli: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
