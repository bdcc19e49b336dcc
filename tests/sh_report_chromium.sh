#!/bin/bash
# sh_report_chromium.sh - the calibration report page in a real browser.
#
# Writes the demo pass's report with the library (sc_estimate) and
# support/report.c (test_report --write-demo), loads report.html in
# headless Chromium and checks:
#   - no console message at all (errors, exceptions, failed loads): a
#     negative control page with a console.error and an exception must be
#     caught by the same check, or the check itself is broken;
#   - the page's own script ran (body data-plots = the number of plots);
#   - no SVG text leaves its plot or overlaps another text, as Chromium lays
#     them out (the page's script measures every text's box: body
#     data-text-outside and data-text-overlaps); a control page with a
#     clipped and two overlapping texts, measured by the same script, must
#     be caught, or the check itself is broken;
#   - every expected plot is in the DOM, and the bias estimates and sigmas
#     of report.json, and the truth from the file's header, appear
#     formatted as the page promises;
#   - the same for the demo pass with gross errors put in (edited points
#     drawn in every panel); both report.json files, truth block included,
#     against docs/report-schema.md (tests/json_schema_check.py);
#   - a screenshot renders (a PNG).
# Skips (exit 77, reported as skipped by ctest) only when chromium is not installed: the
# Debian package is 'chromium'.
set -u
BIN=${SELFCAL_BINARY_DIR:?}
SRC=${SELFCAL_SOURCE_DIR:?}
CHROMIUM=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$CHROMIUM" ]; then
    echo "SKIP: chromium is not installed (Debian package 'chromium'): the report page was not loaded in a browser"
    exit 77
fi
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
TMP=$(mktemp -d /tmp/sh_report.XXXXXX)
trap 'rm -rf "$TMP"' EXIT

# headless Chromium on FILE (an .html), DOM to $2, log to $3
load() {
    timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu \
        --disable-background-networking --no-first-run --user-data-dir="$TMP/profile-$RANDOM" \
        --enable-logging=stderr --v=0 --dump-dom "file://$1" > "$2" 2> "$3"
}

# 1. the check catches console errors (negative control)
printf '<!DOCTYPE html><html><body><p>control</p><script>console.error("selfcal-negative-control");null.f();</script></body></html>\n' > "$TMP/control.html"
load "$TMP/control.html" "$TMP/control.dom" "$TMP/control.log" || fail "chromium failed on the control page"
grep -q 'CONSOLE.*selfcal-negative-control' "$TMP/control.log" || fail "the console check does not see console.error (log format changed?)"
grep -q 'CONSOLE.*Uncaught TypeError' "$TMP/control.log" || fail "the console check does not see an uncaught exception"

# 2. the demo report, and the same pass with gross errors put in
"$BIN/tests/test_report" --write-demo "$SRC/data/demo/demo-pass.csv" "$TMP/r" > /dev/null \
    || { fail "test_report --write-demo failed"; exit 1; }
"$BIN/tests/test_report" --write-demo "$SRC/data/demo/demo-pass.csv" "$TMP/o" --outliers \
    > /dev/null || { fail "test_report --write-demo --outliers failed"; exit 1; }

# 1b. the text check catches clipped and overlapping text (negative
# control: the report's own script on a page made to fail it)
{
    printf '<!DOCTYPE html><html><body>\n'
    printf '<svg id="ctl" class="plot" width="100" height="40" viewBox="0 0 100 40" xmlns="http://www.w3.org/2000/svg">'
    printf '<text x="80" y="14">clipped at the edge</text><text x="5" y="32">AAAA</text><text x="12" y="33">BBBB</text></svg>\n'
    sed -n '/^<script>/,/^<\/script>/p' "$TMP/r/report.html"
    printf '</body></html>\n'
} > "$TMP/textctl.html"
load "$TMP/textctl.html" "$TMP/textctl.dom" "$TMP/textctl.log" || fail "chromium failed on the text control page"
grep -q 'data-text-outside="1"' "$TMP/textctl.dom" \
    || fail "the text check does not see a clipped text ($(grep -o 'data-text-[a-z]*="[^"]*"' "$TMP/textctl.dom" | tr '\n' ' '))"
grep -q 'data-text-overlaps="1"' "$TMP/textctl.dom" \
    || fail "the text check does not see two overlapping texts ($(grep -o 'data-text-[a-z]*="[^"]*"' "$TMP/textctl.dom" | tr '\n' ' '))"

for r in r o; do
    load "$TMP/$r/report.html" "$TMP/$r.dom" "$TMP/$r.log" || fail "chromium failed to load $r/report.html"
    if grep -q 'CONSOLE' "$TMP/$r.log"; then
        fail "console messages while loading $r/report.html:"
        grep 'CONSOLE' "$TMP/$r.log"
    fi
    grep -q 'data-plots="20"' "$TMP/$r.dom" \
        || fail "$r: the page's script did not report 20 plots (got: $(grep -o 'data-plots="[0-9]*"' "$TMP/$r.dom"))"
    grep -q 'data-text-outside="0"' "$TMP/$r.dom" && grep -q 'data-text-overlaps="0"' "$TMP/$r.dom" \
        || fail "$r: SVG text clipped or overlapping: $(grep -o 'data-text-[a-z]*="[^"]*"' "$TMP/$r.dom" | tr '\n' ' ')"
    for id in plot-res-range-before plot-res-range-after plot-res-azimuth-before \
              plot-res-azimuth-after plot-res-elevation-before plot-res-elevation-after \
              plot-resel-range plot-resel-azimuth plot-resel-elevation plot-resaz-range \
              plot-resaz-azimuth plot-resaz-elevation plot-hist-range plot-hist-azimuth \
              plot-hist-elevation plot-sky plot-bias-R0 plot-bias-A0 plot-bias-E0 \
              plot-correlation warnings summary truth-R0; do
        grep -q "id=\"$id\"" "$TMP/$r.dom" || fail "$r: no element id=$id in the loaded page"
    done
    grep -q 'UTC on 2026-03-01' "$TMP/$r.dom" || fail "$r: no UTC time axis"
done
grep -qF 'id="truth-R0">+210.0000 m' "$TMP/r.dom" || fail "the truth (R0 = 210 m, the file's header) is not shown"
# report.json with the members only this driver fills (truth) against the schema's tables
if command -v python3 > /dev/null; then
    python3 "$SRC/tests/json_schema_check.py" "$SRC/docs/report-schema.md" "$TMP/r/report.json=report" \
        "$TMP/o/report.json=report" > "$TMP/schema.out" 2>&1 || { fail "report.json against docs/report-schema.md:"; cat "$TMP/schema.out"; }
    grep -q '"truth"' "$TMP/r/report.json" || fail "report.json has no truth block"
fi
for c in range azimuth elevation; do # the outliers drawn: hollow circles in the sky and every panel
    grep -q "<svg id=\"plot-resel-$c\"" "$TMP/o.dom" || continue
    awk -v id="plot-resel-$c" 'index($0, "<svg id=\"" id "\"") {f = 1} f && /class="edit" d="M/ {ok = 1} f && /<\/svg>/ {exit} END {exit !ok}' "$TMP/o.dom" \
        || fail "outliers: no edited point drawn in plot-resel-$c"
done
grep -q '[1-9][0-9]* edited (hollow circles)' "$TMP/o.dom" || fail "outliers: no edited count in the captions"

# the numbers: report.json's bias and sigma, formatted as the page shows them
json_num() { # json_num OBJECT KEY: the first KEY inside "OBJECT": { ... }
    awk -v o="\"$1\": {" -v k="\"$2\":" 'index($0, o) {f = 1} f && index($0, k) {
        v = $2; sub(/,$/, "", v); print v; exit }' "$TMP/r/report.json"
}
r0=$(json_num bias range_m); a0=$(json_num bias azimuth_mrad); e0=$(json_num bias elevation_mrad)
sr=$(json_num sigma range_m)
[ -n "$r0" ] && [ -n "$a0" ] && [ -n "$e0" ] && [ -n "$sr" ] || fail "report.json lacks bias/sigma"
for want in "$(LC_ALL=C printf '%+.4f m' "$r0")" "$(LC_ALL=C printf '%+.6f mrad' "$a0")" \
            "$(LC_ALL=C printf '%+.6f mrad' "$e0")" "$(LC_ALL=C printf '%.4f m' "$sr")"; do
    grep -qF -- "$want" "$TMP/r.dom" || fail "the page does not show '$want'"
done
grep -q 'correlated 1.0000 with the orbit' "$TMP/r.dom" || fail "the azimuth observability warning is not in the page"

# 3. it renders
timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-background-networking \
    --no-first-run --user-data-dir="$TMP/profile-shot" --hide-scrollbars --window-size=1200,3000 \
    --screenshot="$TMP/shot.png" "file://$TMP/r/report.html" > /dev/null 2>&1 || fail "screenshot failed"
[ "$(head -c 8 "$TMP/shot.png" 2>/dev/null | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] \
    || fail "the screenshot is not a PNG"

if [ "$fails" -gt 0 ]; then
    echo "sh_report_chromium: $fails failure(s)"
    exit 1
fi
echo "sh_report_chromium: report.html loads without console messages, 20 plots, no clipped or overlapping text, numbers present"
