#!/usr/bin/env bash
# A station's own CSV read through a column mapping (--csv-map,
# support/csvmap.c): the demo pass rewritten as a station might keep it
# (semicolon-separated, GPS seconds of day, azimuth in NATO mils, range in
# km, elevation in degrees, columns in another order, a comment line) is
# solved by selfcal-replay without conversion to the same biases as the
# project's CSV (1e-6 relative: the rewritten digits), with the mapping
# given inline and from a file; selfcal-tdm to-tdm converts it; a mapping
# that names a column the file lacks is refused with file:line (exit 1),
# a malformed mapping as a usage error (exit 2).
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
B="$SELFCAL_BINARY_DIR/tools"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
demo="$SELFCAL_SOURCE_DIR/data/demo/demo-pass.csv"
grep -q "^2026-03-01T" "$demo" || fail "the demo pass is not of 2026-03-01"
# GPS = UTC + 18 s (2017-2026); a mil is 360/6400 deg
awk -F, 'BEGIN { print "# tracking file, station 40N 116E"; print "EL_DEG;AZ_MIL;R_KM;T_GPS" }
  /^#/ || /^utc/ { next }
  { split(substr($1, 12), t, ":"); sub(/Z$/, "", t[3])
    printf "%.12f;%.10f;%.12f;%.4f\n", $4, $3 * 6400 / 360, $2 / 1000,
           t[1] * 3600 + t[2] * 60 + t[3] + 18 }' "$demo" > "$tmp/station.csv"
map="time=T_GPS time_format=sod date=2026-03-01 scale=gps range=R_KM:km az=AZ_MIL:mil el=EL_DEG:deg delim=semicolon"
printf '# the station mapping\n%s\n' "$(echo "$map" | tr ' ' '\n')" > "$tmp/map.txt"
"$B/selfcal-replay" -q --station 40,116,50 --json "$tmp/csv.json" "$demo" 2>/dev/null || fail "csv: exit $?"
"$B/selfcal-replay" -q --station 40,116,50 --csv-map "$map" --json "$tmp/st.json" "$tmp/station.csv" \
  2>"$tmp/err" || fail "station csv: exit $?: $(cat "$tmp/err")"
"$B/selfcal-replay" -q --station 40,116,50 --csv-map "@$tmp/map.txt" --json "$tmp/st2.json" \
  "$tmp/station.csv" 2>/dev/null || fail "station csv, mapping file: exit $?"
val() { awk -v key="\"$2\":" 'index($0, "\"bias\":") { b = 1; next }
  b && index($0, key) { sub(/.*: /, ""); sub(/,$/, ""); print; exit }' "$1"; }
for k in range_m azimuth_mrad elevation_mrad; do
  a=$(val "$tmp/csv.json" "$k"); b=$(val "$tmp/st.json" "$k"); c=$(val "$tmp/st2.json" "$k")
  [ -n "$a" ] && [ -n "$b" ] || fail "$k missing"
  awk -v a="$a" -v b="$b" 'BEGIN { d = a - b; if (d < 0) d = -d; s = a < 0 ? -a : a;
    exit !(d <= 1e-6 * s + 1e-9) }' || fail "$k: project CSV $a vs station CSV $b"
  [ "$b" = "$c" ] || fail "$k: inline mapping $b, mapping file $c"
  echo "  $k: project CSV $a, station CSV $b"
done
"$B/selfcal-tdm" to-tdm --csv-map "$map" "$tmp/station.csv" -o "$tmp/st.tdm" 2>/dev/null \
  || fail "selfcal-tdm to-tdm --csv-map: exit $?"
grep -q "^CCSDS_TDM_VERS" "$tmp/st.tdm" || fail "not a TDM"
set +e
"$B/selfcal-replay" -q --station 40,116,50 --csv-map "${map/T_GPS/GPS_TIME}" "$tmp/station.csv" \
  >/dev/null 2>"$tmp/err"; st=$?
set -e
[ "$st" -eq 1 ] || fail "a missing column: exit $st, want 1"
grep -q "station.csv:2: no column 'GPS_TIME'" "$tmp/err" || fail "no file:line: $(cat "$tmp/err")"
set +e
"$B/selfcal-replay" -q --station 40,116,50 --csv-map "time=T_GPS range=R_KM:km" "$tmp/station.csv" \
  >/dev/null 2>"$tmp/err"; st=$?
set -e
[ "$st" -eq 2 ] || fail "an incomplete mapping: exit $st, want 2"
grep -q "needs time, range, az and el" "$tmp/err" || fail "$(cat "$tmp/err")"
echo "sh_csvmap: OK"
