#!/usr/bin/env bash
# selfcal-replay end to end:
#  - on the independent Orekit pass (tests/data, truth 100 m, 5 mrad,
#    -3 mrad; the header's pole coordinates) the biases come back within
#    1 cm and 1e-4 mrad (the issue's target; measured: 0.012 mm, 1.0e-7
#    mrad with EIGEN-6S's time-variable terms at T0; 0.38 mm, 7.3e-6 mrad
#    with the static field);
#  - the same pass with --eop (the shipped finals2000A excerpt) and no
#    pole or UT1 given: the same tolerance, quality "observed";
#  - the same pass through --pipeline --no-refraction --no-outliers
#    --cutoff 15: the same biases in <= 10 iterations;
#  - the JSON report has every documented field and never NaN;
#  - exit codes: 0 ok, 1 bad data, 2 usage, 5 too few data; an unwritable
#    report is an error.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
R="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# value of a "key": number line in the pretty-printed JSON, inside object $1
jget() { awk -v obj="\"$1\":" -v key="\"$2\":" '
  index($0, obj) { inobj = 1; next }
  inobj && index($0, key) { sub(/.*: /, ""); sub(/,$/, ""); print; exit }' "$3"; }
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

"$R" -q --station 40,116,50 --polar-motion 0.105079,0.389075 --json "$tmp/ref.json" \
    data/independent-pass-40n116e-lighttime.csv 2>/dev/null || fail "reference pass: exit $?"
r0=$(jget bias range_m "$tmp/ref.json"); a0=$(jget bias azimuth_mrad "$tmp/ref.json")
e0=$(jget bias elevation_mrad "$tmp/ref.json")
echo "reference pass: R0 $r0 m, A0 $a0 mrad, E0 $e0 mrad"
near "$r0" 100 0.01 || fail "R0 $r0 not within 1 cm of 100 m"
near "$a0" 5 1e-4 || fail "A0 $a0 not within 1e-4 mrad of 5"
near "$e0" -3 1e-4 || fail "E0 $e0 not within 1e-4 mrad of -3"
for k in '"bias"' '"sigma"' '"correlation"' '"names"' '"matrix"' '"state0"' '"t0_utc"' \
         '"ecef"' '"inertial"' '"iterations"' '"converged": true' '"rms"' '"n_used": {' \
         '"n_edited": {' '"model"' '"schema": "selfcal-report/2"' '"gravity": "20x20"' \
         '"light_time": true' '"warnings"'; do
  grep -q "$k" "$tmp/ref.json" || fail "report lacks $k"
done
grep -qi nan "$tmp/ref.json" && fail "NaN in the report"

# the same pass with the Earth orientation from the IERS file (--eop, the
# shipped finals2000A excerpt), no pole or UT1 given: the same tolerance
# (the generator took its Earth orientation from the IERS's finals2000A
# too).  The excerpt's 2026-03-01 line is the pole of the generator's
# header; at T0 (04:06 UTC) the interpolated xp is 3.8e-5 arcsec from it
# (the pole moves ~2e-4 arcsec a day): 1e-4 arcsec allowed
"$R" -q --station 40,116,50 --eop "$SELFCAL_SOURCE_DIR/data/eop/finals2000A-2025-12-to-2026-08.all" \
    --json "$tmp/eop.json" data/independent-pass-40n116e-lighttime.csv 2>"$tmp/eop.err" \
  || fail "reference pass --eop: exit $?: $(cat "$tmp/eop.err")"
[ -s "$tmp/eop.err" ] && fail "--eop warned on observed values: $(cat "$tmp/eop.err")"
r0=$(jget bias range_m "$tmp/eop.json"); a0=$(jget bias azimuth_mrad "$tmp/eop.json")
e0=$(jget bias elevation_mrad "$tmp/eop.json")
echo "reference pass, --eop: R0 $r0 m, A0 $a0 mrad, E0 $e0 mrad"
near "$r0" 100 0.01 || fail "--eop: R0 $r0 not within 1 cm of 100 m"
near "$a0" 5 1e-4 || fail "--eop: A0 $a0 not within 1e-4 mrad of 5"
near "$e0" -3 1e-4 || fail "--eop: E0 $e0 not within 1e-4 mrad of -3"
grep -q '"eop_quality": "observed"' "$tmp/eop.json" || fail "--eop: quality not reported"
xp=$(awk '/"polar_motion_arcsec"/ { getline; sub(/,$/, ""); print $1; exit }' "$tmp/eop.json")
near "$xp" 0.105079 1e-4 || fail "--eop: xp $xp, the file's 2026-03-01 value is 0.105079"

# the same pass through the pipeline with refraction and outliers off and a
# 15-degree cut-off (issue 12 saw this command stop after 30 iterations
# 120 m / 40 mrad off on an independent pass of its own; on this pass the
# estimator converged before too, in 4 iterations): the same answer,
# converged in at most 10 iterations
"$R" -q --station 40,116,50 --polar-motion 0.105079,0.389075 --pipeline --no-refraction \
    --no-outliers --cutoff 15 --json "$tmp/pipe.json" \
    data/independent-pass-40n116e-lighttime.csv 2>/dev/null || fail "pipeline, cut-off 15: exit $?"
r0=$(jget bias range_m "$tmp/pipe.json"); a0=$(jget bias azimuth_mrad "$tmp/pipe.json")
e0=$(jget bias elevation_mrad "$tmp/pipe.json")
# the first round alone (from the pass's own orbit; the later rounds start
# from the previous solution and take one or two)
"$R" -q --station 40,116,50 --polar-motion 0.105079,0.389075 --pipeline --no-refraction \
    --no-outliers --cutoff 15 --prep pipeline.iterations=1 --json "$tmp/pipe1.json" \
    data/independent-pass-40n116e-lighttime.csv 2>/dev/null || fail "one round: exit $?"
it=$(grep -m1 '"iterations":' "$tmp/pipe1.json" | tr -dc '0-9')
echo "reference pass, pipeline, cut-off 15: R0 $r0 m, A0 $a0 mrad, E0 $e0 mrad, $it iterations"
near "$r0" 100 0.01 || fail "cut-off 15: R0 $r0 not within 1 cm of 100 m"
near "$a0" 5 1e-4 || fail "cut-off 15: A0 $a0 not within 1e-4 mrad of 5"
near "$e0" -3 1e-4 || fail "cut-off 15: E0 $e0 not within 1e-4 mrad of -3"
[ "$it" -ge 1 ] && [ "$it" -le 10 ] || fail "cut-off 15: $it iterations"

# a pass too short to calibrate: 30 s of the reference pass -> exit 5, a report without NaN
head -n 43 data/independent-pass-40n116e-lighttime.csv > "$tmp/short.csv"
sed -n '3000,3300p' data/independent-pass-40n116e-lighttime.csv >> "$tmp/short.csv"
set +e
"$R" -q --station 40,116,50 --json "$tmp/short.json" "$tmp/short.csv" 2>"$tmp/err"; st=$?
set -e
[ "$st" -eq 5 ] || fail "short pass: exit $st, want 5"
grep -q "arc too short" "$tmp/err" || fail "short pass: no reason given: $(cat "$tmp/err")"
grep -qi nan "$tmp/short.json" && fail "NaN in the short-pass report"

# bad data (NaN in a line) -> 1 with file:line; usage -> 2
sed '50s/,[0-9.]*$/,nan/' data/independent-pass-40n116e-lighttime.csv > "$tmp/nan.csv"
set +e
"$R" -q --station 40,116,50 "$tmp/nan.csv" 2>"$tmp/err"; st=$?
set -e
[ "$st" -eq 1 ] || fail "NaN line: exit $st, want 1"
grep -q "nan.csv:50" "$tmp/err" || fail "NaN line: message does not name file:line: $(cat "$tmp/err")"
for args in "--gravity nine" "--sigma 1,2" "--no-such-option x" "" "--station 40,116 x.csv"; do
  set +e
  # shellcheck disable=SC2086
  "$R" $args >/dev/null 2>&1; st=$?
  set -e
  [ "$st" -eq 2 ] || fail "usage '$args': exit $st, want 2"
done
set +e
"$R" -q --station 40,116,50 --json /nonexistent/dir/r.json \
    data/independent-pass-40n116e-lighttime.csv 2>/dev/null; st=$?
set -e
[ "$st" -ne 0 ] || fail "unwritable report accepted"
"$R" --help | grep -q "Exit status" || fail "--help lacks the exit codes"
echo "sh_replay: OK"
