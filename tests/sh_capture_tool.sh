#!/usr/bin/env bash
# selfcal-capture (list, cut) on a unit capture of several passes, made
# from a simulated day (selfcal-sim, the seed's orbit and noise, 5 passes)
# by tests/shim/capmake as selfcald would have recorded one framed unit,
# with the station in the capture's header:
#  - list: the 5 passes with the simulator's sample counts, the station;
#  - cut --pass 2 -o: the CSV holds selfcal-sim's own pass 2, value for
#    value (the wire carries the CSV's resolutions: identical text), with
#    the capture's '# station:' line;
#  - cut -d DIR --tdm: five TDMs that selfcal-tdm checks, each with the
#    station as a COMMENT;
#  - selfcal-replay on the capture itself (no --station: the capture's):
#    five arcs, each solved on its own or skipped as too low, the first
#    within 3 sigma of the truth (the capture is not one 24-hour pass);
#  - errors: no -o/-d (exit 2), a pass that does not exist (exit 1, named),
#    a file that is not a capture (exit 1), -o with several passes and no
#    --pass (exit 1, says what to do).
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}"
B="$SELFCAL_BINARY_DIR"
[ -x "$B/tools/selfcal-capture" ] && [ -x "$B/tests/shim/capmake" ] \
  || { echo "no selfcal-capture or capmake in this build (no I/O layer)"; exit 77; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
E="--station 40,116,50 --epoch 2026-03-01T04:00:00Z --span 86400 --elements 7178137,0.001,98,346.09502,90,287.574175 --sigma 5,0.14,0.14 --bias 210,11,-21 --gravity zonal6"
# shellcheck disable=SC2086
"$B/tools/selfcal-sim" $E -o "$tmp/day.csv" 2>"$tmp/sim.err" || fail "sim"
# shellcheck disable=SC2086
"$B/tools/selfcal-sim" $E --pass 2 -o "$tmp/p2.csv" 2>/dev/null || fail "sim, pass 2"
"$B/tests/shim/capmake" --station 40,116,50 "$tmp/day.csv" "$tmp/day.cap" || fail "capmake"
C="$B/tools/selfcal-capture"
"$C" list "$tmp/day.cap" > "$tmp/list" || fail "list: exit $?"
cat "$tmp/list"
grep -q "5 passes" "$tmp/list" || fail "list: not 5 passes"
grep -q "station: lat_deg=40 lon_deg=116 h_m=50" "$tmp/list" || fail "list: no station"
want=$(sed -n 's/.* \([0-9]*\) samples at 10 Hz.*/\1/p' "$tmp/sim.err" | tr '\n' ' ')
got=$(sed -n 's/^  pass [0-9]*: .*, \([0-9]*\) obs, .*/\1/p' "$tmp/list" | tr '\n' ' ')
[ "$want" = "$got" ] || fail "sample counts: simulator '$want', capture '$got'"
"$C" cut "$tmp/day.cap" --pass 2 -o "$tmp/c2.csv" 2>/dev/null || fail "cut --pass 2: exit $?"
cmp <(grep -v '^#' "$tmp/p2.csv") <(grep -v '^#' "$tmp/c2.csv") \
  || fail "pass 2 cut from the capture differs from the simulator's"
grep -q "^# station: lat_deg=40 lon_deg=116 h_m=50" "$tmp/c2.csv" || fail "cut: no station line"
"$C" cut "$tmp/day.cap" --tdm -d "$tmp/tdm" 2>/dev/null || fail "cut -d --tdm: exit $?"
[ "$(ls "$tmp/tdm" | wc -l)" -eq 5 ] || fail "cut -d: $(ls "$tmp/tdm" | wc -l) files"
for f in "$tmp"/tdm/pass-00[1-5].tdm; do
  "$B/tools/selfcal-tdm" check "$f" > /dev/null 2>&1 || fail "selfcal-tdm check $f"
  grep -q "^COMMENT station: lat_deg=40" "$f" || fail "$f: no station"
done
"$B/tools/selfcal-replay" -q --json "$tmp/r.json" "$tmp/day.cap" 2>"$tmp/r.err" \
  || fail "replay of the capture: exit $? ($(cat "$tmp/r.err"))"
grep -q "5 arcs found" "$tmp/r.err" || fail "replay: $(head -2 "$tmp/r.err")"
python3 - "$tmp/r.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
arcs = d["arcs"]
if len(arcs) != 5:
    sys.exit("FAIL: %d arcs" % len(arcs))
a = arcs[0]["estimate"]
for k, v in {"range_m": 210.0, "azimuth_mrad": 11.0, "elevation_mrad": -21.0}.items():
    z = (a["bias"][k] - v) / a["sigma"][k]
    print("  arc 1 %-15s %+.4f +- %.4f (%+.2f sigma)" % (k, a["bias"][k], a["sigma"][k], z))
    if abs(z) > 3:
        sys.exit("FAIL: arc 1 %s %.2f sigma off" % (k, z))
print("  arcs solved: %s" % [x["solved"] for x in arcs])
PY
set +e
"$C" cut "$tmp/day.cap" >/dev/null 2>&1; st=$?
[ "$st" -eq 2 ] || fail "cut without -o/-d: exit $st"
"$C" cut "$tmp/day.cap" --pass 9 -o "$tmp/x.csv" 2>"$tmp/err"; st=$?
[ "$st" -eq 1 ] && grep -q "no pass 9 (it holds 5)" "$tmp/err" || fail "--pass 9: exit $st: $(cat "$tmp/err")"
"$C" cut "$tmp/day.cap" -o "$tmp/x.csv" 2>"$tmp/err"; st=$?
[ "$st" -eq 1 ] && grep -q "say which (--pass N)" "$tmp/err" || fail "-o, 5 passes: exit $st"
"$C" list "$tmp/day.csv" 2>"$tmp/err"; st=$?
[ "$st" -eq 1 ] && grep -q "not a unit capture" "$tmp/err" || fail "a CSV: exit $st"
set -e
echo "sh_capture_tool: OK"
