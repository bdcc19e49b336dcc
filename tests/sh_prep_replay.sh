#!/usr/bin/env bash
# sh_prep_replay.sh - the preprocessing pipeline through the tools:
# selfcal-sim makes the seed's pass with what a real radar adds
# (refraction by the ray trace, 2 ms latency, a pointing model, 1 %
# outliers at 20 sigma, two bursts of 5, a 3 s gap, the natural crossing of
# north; Table 1 case 1 biases, seed noise), selfcal-replay --config runs
# the pipeline before the solve.
#  - with the pipeline the biases are within 3 formal sigma of the truth
#    (the independent answer: the simulated biases);
#  - without it (the same file, no --config) E0 is off by more than 10 sigma;
#  - the JSON report carries "preprocessing" with the per-step statistics,
#    and "enabled": false without the pipeline;
#  - configuration errors: FILE:LINE for a bad value in the file (exit 1),
#    an unknown --prep key (exit 2), a bad --prep form (exit 2).
# Run by CTest from tests/ with SELFCAL_BINARY_DIR set.
set -uo pipefail
: "${SELFCAL_BINARY_DIR:?}"
: "${SELFCAL_SOURCE_DIR:?}"
sim="$SELFCAL_BINARY_DIR/tools/selfcal-sim"
rep="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
[ -x "$sim" ] && [ -x "$rep" ] || { echo "FAIL: tools not built"; exit 1; }

"$sim" --station 40,116,50 --epoch 2026-03-01T04:00:00Z \
    --elements 7178137,0.001,98,346.09502,90,287.574175 --span 900 --gravity zonal6 \
    --mask 5 --bias 210,11,-21 --sigma 5,0.14,0.14 --seed 3 --latency 0.002 \
    --refraction 1013.25,15,60 --pointing 0.5,0.3,0.2,30,0.4 --range-scale 20,3 \
    --outliers 0.01,20 --bursts 2,5,20 --gaps 1,3 -o "$tmp/pass.csv" 2>"$tmp/sim.err" \
    || { echo "FAIL: selfcal-sim: $(cat "$tmp/sim.err")"; exit 1; }

# the configuration: the shipped example with this radar's known terms
cp "$SELFCAL_SOURCE_DIR/conf/selfcal.conf.example" "$tmp/radar.conf"
sed -i -e 's/^latency_s = 0$/latency_s = 0.002/' \
       -e 's/^collimation_mrad = 0$/collimation_mrad = 0.5/' \
       -e 's/^nonorth_mrad = 0$/nonorth_mrad = 0.3/' \
       -e 's/^tilt_mrad = 0$/tilt_mrad = 0.2/' -e 's/^tilt_az_deg = 0$/tilt_az_deg = 30/' \
       -e 's/^droop_mrad = 0$/droop_mrad = 0.4/' \
       -e 's/^range_scale_ppm = 0$/range_scale_ppm = 20/' \
       -e 's/^range_offset_m = 0$/range_offset_m = 3/' "$tmp/radar.conf"

"$rep" --gravity zonal6 --config "$tmp/radar.conf" --json "$tmp/on.json" "$tmp/pass.csv" \
    >"$tmp/on.txt" 2>"$tmp/on.err"
rc=$?
[ "$rc" -eq 0 ] || fail "replay --config: exit $rc: $(cat "$tmp/on.err")"
grep -q "3 outliers on: replaced" "$tmp/on.txt" || fail "summary lacks the outlier step"
grep -q "6 refraction on (ray trace)" "$tmp/on.txt" || fail "summary lacks the refraction step"
"$rep" --gravity zonal6 --json "$tmp/off.json" "$tmp/pass.csv" >/dev/null 2>&1

# bias errors in formal sigmas: field NAME of the "bias" and "sigma" objects
sig() { # FILE NAME TRUE -> |bias - true| / sigma
    awk -v name="\"$2\"" -v want="$3" '
        /"bias": \{/ { b = 1 } /"sigma": \{/ { s = 1 }
        b && index($0, name) { sub(/.*: /, ""); sub(/,$/, ""); bias = $0; b = 0 }
        s && index($0, name) { sub(/.*: /, ""); sub(/,$/, ""); sg = $0; s = 0 }
        END { d = bias - want; if (d < 0) d = -d; printf "%.2f\n", d / sg }' "$1"
}
for f in on off; do
    grep -q '"preprocessing"' "$tmp/$f.json" || fail "$f.json lacks \"preprocessing\""
done
for pair in range_m:210 azimuth_mrad:11 elevation_mrad:-21; do
    n=${pair%%:*}; v=${pair#*:}
    e=$(sig "$tmp/on.json" "$n" "$v")
    echo "with the pipeline: $n error $e sigma"
    awk -v e="$e" 'BEGIN { exit !(e <= 3) }' || fail "$n error $e sigma > 3 with the pipeline"
done
e=$(sig "$tmp/off.json" elevation_mrad -21)
echo "without the pipeline: elevation error $e sigma"
awk -v e="$e" 'BEGIN { exit !(e > 10) }' || fail "E0 error $e sigma <= 10 without the pipeline"

# configuration errors
printf '[refraction]\npressure_hpa = 1013\n\n[outliers]\nk_sigma = fast\n' > "$tmp/bad.conf"
"$rep" --config "$tmp/bad.conf" "$tmp/pass.csv" >/dev/null 2>"$tmp/err"; rc=$?
[ "$rc" -eq 1 ] || fail "bad config: exit $rc, want 1"
grep -qF "bad.conf:5: [outliers] k_sigma:" "$tmp/err" || fail "bad config: no FILE:LINE: $(cat "$tmp/err")"
printf '[refraction]\nwind = 3\n' > "$tmp/bad2.conf"
"$rep" --config "$tmp/bad2.conf" "$tmp/pass.csv" >/dev/null 2>"$tmp/err"; rc=$?
grep -qF "bad2.conf:2: [refraction] wind: unknown key" "$tmp/err" || fail "unknown key: $(cat "$tmp/err")"
"$rep" --prep outliers.speed=3 "$tmp/pass.csv" >/dev/null 2>"$tmp/err"; rc=$?
[ "$rc" -eq 2 ] || fail "--prep unknown key: exit $rc, want 2"
"$rep" --prep nodot "$tmp/pass.csv" >/dev/null 2>"$tmp/err"; rc=$?
[ "$rc" -eq 2 ] || fail "--prep bad form: exit $rc, want 2"

[ "$fails" -eq 0 ] && echo "sh_prep_replay: all checks passed"
exit $((fails > 0))
