#!/usr/bin/env bash
# The leap-second warning follows the data's dates, not today's: with a
# leap-seconds.list that expired on 28 June 2026 (tests/data), a pass of
# 2026-03-01 is read without a warning whatever the date today, and the
# same pass moved to 2026-08-01 warns that its tags are past the table's
# validity; selfcal-replay, selfcal-tdm and selfcal-sim alike.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
B="$SELFCAL_BINARY_DIR/tools"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
list="$SELFCAL_SOURCE_DIR/tests/data/leap-seconds.list"
grep -q "expires on 28 June 2026" "$list" || fail "the test's list is not the one expiring 2026-06-28"
demo="$SELFCAL_SOURCE_DIR/data/demo/demo-pass.csv"
# the same pass five months later (after the expiry; no leap second was
# announced for 2026-06-30, so its UTC tags mean the same TAI either way)
sed 's/^2026-03-01T/2026-08-01T/; s/epoch_utc: 2026-03-01T/epoch_utc: 2026-08-01T/' "$demo" \
  > "$tmp/late.csv"
grep -q "^2026-08-01T" "$tmp/late.csv" || fail "the moved pass"
warned() { grep -Eq "past the leap-second table's validity|expired" "$1"; }

set +e
"$B/selfcal-replay" -q --leap-seconds "$list" --json "$tmp/early.json" "$demo" 2>"$tmp/early.err"
st=$?
set -e
[ "$st" -eq 0 ] || fail "replay of the 2026-03-01 pass: exit $st"
warned "$tmp/early.err" && { cat "$tmp/early.err" >&2; fail "replay warned on data before the expiry"; }
set +e
"$B/selfcal-replay" -q --leap-seconds "$list" "$tmp/late.csv" >/dev/null 2>"$tmp/late.err"
set -e
grep -q "time tags past the leap-second table's validity" "$tmp/late.err" \
  || { cat "$tmp/late.err" >&2; fail "replay did not warn on data after the expiry"; }
echo "selfcal-replay: 2026-03-01 quiet, 2026-08-01: $(grep -o '[0-9]* time tags past' "$tmp/late.err")"

"$B/selfcal-tdm" to-tdm --leap-seconds "$list" "$demo" -o "$tmp/early.tdm" 2>"$tmp/t1.err"
warned "$tmp/t1.err" && fail "selfcal-tdm warned on data before the expiry"
"$B/selfcal-tdm" to-tdm --leap-seconds "$list" "$tmp/late.csv" -o "$tmp/late.tdm" 2>"$tmp/t2.err"
grep -q "past the leap-second table's validity" "$tmp/t2.err" \
  || { cat "$tmp/t2.err" >&2; fail "selfcal-tdm did not warn on data after the expiry"; }
"$B/selfcal-tdm" to-csv --leap-seconds "$list" "$tmp/early.tdm" -o "$tmp/back.csv" 2>"$tmp/t3.err"
warned "$tmp/t3.err" && fail "selfcal-tdm from-tdm warned on data before the expiry"
echo "selfcal-tdm: the same"

sim() {
  "$B/selfcal-sim" --leap-seconds "$list" --station 40,116,50 --epoch "$1" --span 1200 \
    --elements 7178137,0.001,98,346.09502,90,287.574175 -o "$tmp/sim.csv" 2>"$2" || true
}
sim 2026-03-01T04:00:00Z "$tmp/s1.err"
warned "$tmp/s1.err" && { cat "$tmp/s1.err" >&2; fail "selfcal-sim warned for an epoch before the expiry"; }
sim 2026-08-01T04:00:00Z "$tmp/s2.err"
grep -q "past the leap-second table's validity" "$tmp/s2.err" \
  || { cat "$tmp/s2.err" >&2; fail "selfcal-sim did not warn for an epoch after the expiry"; }
echo "selfcal-sim: the same"
echo "sh_leap_warning: OK"
