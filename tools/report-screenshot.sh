#!/bin/bash
# tools/report-screenshot.sh BUILD_DIR [OUT.png] - regenerate
# docs/report-screenshot.png: the demo pass (data/demo/demo-pass.csv)
# calibrated with the library (sc_estimate, selfcal-replay's default
# models) and drawn by support/report.c, rendered by headless
# Chromium (Debian package 'chromium').  The driver is
# BUILD_DIR/tests/test_report --write-demo; once selfcal-replay has
# --report DIR, "selfcal-replay --report DIR data/demo/demo-pass.csv" gives
# the same page.
set -euo pipefail
BUILD=${1:?usage: $0 BUILD_DIR [OUT.png]}
SRC=$(cd "$(dirname "$0")/.." && pwd)
OUT=${2:-$SRC/docs/report-screenshot.png}
TMP=$(mktemp -d /tmp/report-shot.XXXXXX)
trap 'rm -rf "$TMP"' EXIT
(cd "$SRC/tests" && "$BUILD/tests/test_report" --write-demo ../data/demo/demo-pass.csv "$TMP/r")
chromium --headless --no-sandbox --disable-gpu --disable-background-networking --no-first-run \
    --user-data-dir="$TMP/profile" --hide-scrollbars --window-size=1200,3000 \
    --screenshot="$OUT" "file://$TMP/r/report.html" 2> /dev/null
echo "$OUT"
