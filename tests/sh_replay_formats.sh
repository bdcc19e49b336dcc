#!/usr/bin/env bash
# selfcal-replay on the same pass as CSV and as CCSDS TDM (written by
# selfcal-tdm): the same biases to 1e-9 relative (the TDM round trip is
# bit-identical, test_tdm); --report DIR writes report.json and a
# self-contained report.html holding the estimate.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
B="$SELFCAL_BINARY_DIR/tools"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
demo="$SELFCAL_SOURCE_DIR/data/demo/demo-pass.csv"
"$B/selfcal-tdm" to-tdm "$demo" -o "$tmp/demo.tdm" 2>/dev/null
head -1 "$tmp/demo.tdm" | grep -q "^CCSDS_TDM_VERS" || fail "not a TDM"
"$B/selfcal-replay" -q --json "$tmp/csv.json" "$demo" 2>/dev/null || fail "csv: exit $?"
"$B/selfcal-replay" -q --json "$tmp/tdm.json" --report "$tmp/rep" "$tmp/demo.tdm" 2>/dev/null \
    || fail "tdm: exit $?"
val() { awk -v key="\"$2\":" 'index($0, "\"bias\":") { b = 1; next }
  b && index($0, key) { sub(/.*: /, ""); sub(/,$/, ""); print; exit }' "$1"; }
for k in range_m azimuth_mrad elevation_mrad; do
  a=$(val "$tmp/csv.json" "$k"); b=$(val "$tmp/tdm.json" "$k")
  awk -v a="$a" -v b="$b" 'BEGIN { d = a - b; if (d < 0) d = -d; s = a < 0 ? -a : a;
    exit !(d <= 1e-9 * s) }' || fail "$k: CSV $a vs TDM $b"
done
echo "CSV and TDM agree: R0 $(val "$tmp/csv.json" range_m) m"
test -s "$tmp/rep/report.json" || fail "no report.json"
test -s "$tmp/rep/report.html" || fail "no report.html"
grep -q "<svg" "$tmp/rep/report.html" || fail "no SVG plot in the page"
# +209.0494 m: the demo pass was simulated with the static field, replay
# evaluates EIGEN-6S's time-variable terms at T0 (0.4 mm, 2e-4 sigma);
# +209.0490 m once the demo is regenerated (scripts/make-demo.sh)
grep -Eq "\+209\.049[04] m" "$tmp/rep/report.html" || fail "the page lacks the range bias"
grep -Eq '(src|href)="?https?:' "$tmp/rep/report.html" && fail "the page loads from the network"
set +e
"$B/selfcal-replay" -q --tdm-range sideways "$tmp/demo.tdm" >/dev/null 2>&1; st=$?
set -e
[ "$st" -eq 2 ] || fail "--tdm-range sideways: exit $st, want 2"
echo "sh_replay_formats: OK"
