#!/usr/bin/env bash
# The TDM's XML form (CCSDS 505.0-B-2; support/tdmxml.c): the demo pass
# written by selfcal-tdm to-tdm --xml reads back (to-csv) to the CSV's
# values, text for text; selfcal-replay on the XML TDM gives the biases of
# the CSV, digit for digit; check reports it; a malformed XML TDM is
# refused with its XML line (exit 1); --xml with to-csv is a usage error.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
B="$SELFCAL_BINARY_DIR/tools"
P="$SELFCAL_SOURCE_DIR/data/demo/demo-pass.csv"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$B/selfcal-tdm" to-tdm --xml "$P" -o "$tmp/d.xml" 2>/dev/null || fail "to-tdm --xml: exit $?"
head -1 "$tmp/d.xml" | grep -q '^<?xml' || fail "not XML"
grep -q '<tdm .*id="CCSDS_TDM_VERS" version="2.0">' "$tmp/d.xml" || fail "no <tdm id=...>"
"$B/selfcal-tdm" check "$tmp/d.xml" > "$tmp/check" 2>&1 || fail "check: $(cat "$tmp/check")"
grep -q "7526 observations" "$tmp/check" || fail "check: $(cat "$tmp/check")"
"$B/selfcal-tdm" to-csv "$tmp/d.xml" -o "$tmp/back.csv" 2>/dev/null || fail "to-csv: exit $?"
cmp <(grep -v '^#' "$P") <(grep -v '^#' "$tmp/back.csv") || fail "XML round trip changed values"
"$B/selfcal-replay" -q --station 40,116,50 --json "$tmp/c.json" "$P" 2>/dev/null
"$B/selfcal-replay" -q --station 40,116,50 --json "$tmp/x.json" "$tmp/d.xml" 2>/dev/null \
  || fail "replay of the XML TDM: exit $?"
python3 - "$tmp" <<'PY'
import json, sys
c, x = (json.load(open("%s/%s.json" % (sys.argv[1], k))) for k in ("c", "x"))
if c["bias"] != x["bias"] or c["sigma"] != x["sigma"]:
    sys.exit("FAIL: XML TDM %s vs CSV %s" % (x["bias"], c["bias"]))
print("  XML TDM = CSV: R0 %.6f m, A0 %.9f mrad" % (x["bias"]["range_m"], x["bias"]["azimuth_mrad"]))
PY
sed '0,/<RANGE>/s/<RANGE>\([0-9.]*\)<\/RANGE>/<RANGE>\1<\/RANGE><RANGE>1<\/RANGE>/' "$tmp/d.xml" > "$tmp/bad.xml"
line=$(grep -n '<RANGE>1</RANGE>' "$tmp/bad.xml" | head -1 | cut -d: -f1)
set +e
"$B/selfcal-tdm" check "$tmp/bad.xml" > /dev/null 2>"$tmp/err"; st=$?
[ "$st" -eq 1 ] || fail "malformed XML: exit $st"
grep -q "bad.xml:$line: .*two values" "$tmp/err" || fail "no XML line $line: $(cat "$tmp/err")"
"$B/selfcal-tdm" to-csv --xml "$tmp/d.xml" > /dev/null 2>&1; st=$?
set -e
[ "$st" -eq 2 ] || fail "to-csv --xml: exit $st"
echo "sh_tdm_xml: OK"
