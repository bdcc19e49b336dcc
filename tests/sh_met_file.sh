#!/usr/bin/env bash
# Meteorology per observation (selfcal-replay --met-file; the refraction
# step's met series, lib/prep.c): a pass whose atmosphere changes at
# 04:06:30 (the seed's pass, refracted through 1013.25 hPa, 15 C, 60 % by
# selfcal-sim before, through 960 hPa, 30 C, 90 % after: the two halves of
# two simulations with the same orbit and noise) is solved
#  - with a met file holding the two records: R0, A0, E0 within 3 sigma;
#  - with either atmosphere as one constant (--met): E0 more than 5 sigma
#    off (the wrong bending at low elevation), so the series is what
#    recovers the truth;
#  - the same records as a TDM's weather data: the same biases, digit for
#    digit, without --met-file;
#  - a met file that does not reach the pass: exit 1, the message gives
#    the records' span and the age; a malformed one: exit 1, FILE:LINE.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}"
B="$SELFCAL_BINARY_DIR/tools"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
E="--station 40,116,50 --epoch 2026-03-01T04:00:00Z --span 900 --elements 7178137,0.001,98,346.09502,90,287.574175 --sigma 5,0.14,0.14 --bias 210,11,-21"
# shellcheck disable=SC2086
"$B/selfcal-sim" $E --refraction 1013.25,15,60 -o "$tmp/a.csv" 2>/dev/null || fail "sim a"
# shellcheck disable=SC2086
"$B/selfcal-sim" $E --refraction 960,30,90 -o "$tmp/b.csv" 2>/dev/null || fail "sim b"
awk -F, '/^#/ || /^utc/ || $1 < "2026-03-01T04:06:30" { print }' "$tmp/a.csv" > "$tmp/s.csv"
awk -F, '!/^#/ && !/^utc/ && $1 >= "2026-03-01T04:06:30" { print }' "$tmp/b.csv" >> "$tmp/s.csv"
printf 'utc,pressure_hpa,temperature_c,rh_percent\n2026-03-01T04:00:00Z,1013.25,15,60\n2026-03-01T04:06:30Z,960,30,90\n' \
  > "$tmp/met.csv"
R="$B/selfcal-replay -q --station 40,116,50 --pipeline"
$R --met-file "$tmp/met.csv" --json "$tmp/m.json" "$tmp/s.csv" || fail "--met-file: exit $?"
$R --met 1013.25,15,60 --json "$tmp/ca.json" "$tmp/s.csv" || fail "--met a: exit $?"
$R --met 960,30,90 --json "$tmp/cb.json" "$tmp/s.csv" || fail "--met b: exit $?"
python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
truth = {"range_m": 210.0, "azimuth_mrad": 11.0, "elevation_mrad": -21.0}
def z(j):
    return {k: (j["bias"][k] - v) / j["sigma"][k] for k, v in truth.items()}
m, a, b = (json.load(open("%s/%s.json" % (d, k))) for k in ("m", "ca", "cb"))
for name, j in (("met file", m), ("constant a", a), ("constant b", b)):
    print("  %-10s " % name + "  ".join("%s %+.2f sigma" % (k, v) for k, v in z(j).items()))
if any(abs(v) > 3 for v in z(m).values()):
    sys.exit("FAIL: with the met file a bias is beyond 3 sigma")
if abs(z(a)["elevation_mrad"]) < 5 or abs(z(b)["elevation_mrad"]) < 5:
    sys.exit("FAIL: a constant atmosphere did as well: the test shows nothing")
r = m["preprocessing"]["refraction"]
if r["met_records_used"] != 2:
    sys.exit("FAIL: %d met records used" % r["met_records_used"])
PY
# the same records as a TDM's weather data (PRESSURE hPa, TEMPERATURE K,
# RHUMIDITY %) with the pass: used by the pipeline without --met-file, the
# same biases as the met file's, digit for digit
"$B/selfcal-tdm" to-tdm "$tmp/s.csv" -o "$tmp/s.tdm" 2>/dev/null || fail "to-tdm"
awk '/^DATA_STOP/ {
  print "PRESSURE = 2026-03-01T04:00:16.500 1013.25"; print "TEMPERATURE = 2026-03-01T04:00:16.500 288.15"
  print "RHUMIDITY = 2026-03-01T04:00:16.500 60"; print "PRESSURE = 2026-03-01T04:06:30.000 960"
  print "TEMPERATURE = 2026-03-01T04:06:30.000 303.15"; print "RHUMIDITY = 2026-03-01T04:06:30.000 90" }
  { print }' "$tmp/s.tdm" > "$tmp/w.tdm"
printf 'utc,pressure_hpa,temperature_c,rh_percent\n2026-03-01T04:00:16.5Z,1013.25,15,60\n2026-03-01T04:06:30Z,960,30,90\n' \
  > "$tmp/met2.csv"
$R --json "$tmp/w.json" "$tmp/w.tdm" 2>/dev/null || fail "TDM with weather: exit $?"
$R --met-file "$tmp/met2.csv" --json "$tmp/m2.json" "$tmp/s.csv" || fail "--met-file 2: exit $?"
python3 - "$tmp" <<'PY'
import json, sys
w, m = (json.load(open("%s/%s.json" % (sys.argv[1], k))) for k in ("w", "m2"))
if w["bias"] != m["bias"] or w["preprocessing"]["refraction"]["met_records_used"] != 2:
    sys.exit("FAIL: the TDM's weather %s vs the met file's %s" % (w["bias"], m["bias"]))
print("  TDM weather records = met file: E0 %.6f mrad" % w["bias"]["elevation_mrad"])
PY
printf 'utc,pressure_hpa,temperature_c,rh_percent\n2026-03-01T02:00:00Z,1013.25,15,60\n' > "$tmp/old.csv"
set +e
$R --met-file "$tmp/old.csv" "$tmp/s.csv" >/dev/null 2>"$tmp/err"; st=$?
[ "$st" -eq 1 ] && grep -q "do not cover the pass" "$tmp/err" || fail "old met: exit $st: $(cat "$tmp/err")"
printf 'utc,pressure_hpa,temperature_c,rh_percent\n2026-03-01T04:00:00Z,1013.25,15\n' > "$tmp/bad.csv"
$R --met-file "$tmp/bad.csv" "$tmp/s.csv" >/dev/null 2>"$tmp/err"; st=$?
set -e
[ "$st" -eq 1 ] && grep -q "bad.csv:2: 3 fields" "$tmp/err" || fail "bad met: exit $st: $(cat "$tmp/err")"
echo "sh_met_file: OK"
