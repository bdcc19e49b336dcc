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
#   - every expected plot is in the DOM, and the bias estimates and sigmas
#     of report.json appear formatted as the page promises;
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

# 2. the demo report
"$BIN/tests/test_report" --write-demo "$SRC/data/demo/demo-pass.csv" "$TMP/r" > /dev/null \
    || { fail "test_report --write-demo failed"; exit 1; }
load "$TMP/r/report.html" "$TMP/r.dom" "$TMP/r.log" || fail "chromium failed to load report.html"
if grep -q 'CONSOLE' "$TMP/r.log"; then
    fail "console messages while loading report.html:"
    grep 'CONSOLE' "$TMP/r.log"
fi
grep -q 'data-plots="11"' "$TMP/r.dom" \
    || fail "the page's script did not report 11 plots (got: $(grep -o 'data-plots="[0-9]*"' "$TMP/r.dom"))"
for id in plot-res-range-before plot-res-range-after plot-res-azimuth-before \
          plot-res-azimuth-after plot-res-elevation-before plot-res-elevation-after \
          plot-sky plot-bias-R0 plot-bias-A0 plot-bias-E0 plot-correlation warnings summary; do
    grep -q "id=\"$id\"" "$TMP/r.dom" || fail "no element id=$id in the loaded page"
done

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
    --no-first-run --user-data-dir="$TMP/profile-shot" --hide-scrollbars --window-size=1200,2200 \
    --screenshot="$TMP/shot.png" "file://$TMP/r/report.html" > /dev/null 2>&1 || fail "screenshot failed"
[ "$(head -c 8 "$TMP/shot.png" 2>/dev/null | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] \
    || fail "the screenshot is not a PNG"

if [ "$fails" -gt 0 ]; then
    echo "sh_report_chromium: $fails failure(s)"
    exit 1
fi
echo "sh_report_chromium: report.html loads without console messages, 11 plots, numbers present"
