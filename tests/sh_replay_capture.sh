#!/usr/bin/env bash
# selfcal-replay on unit captures (docs/wire-protocols.md), decoded by the
# daemon's own chain (io_capture_to_obs; capture = CSV estimate to 1e-9 is
# test_io_emu's): the checked-in regression captures hold a few seconds of
# data, so the replay must decode them and then refuse the solve as too
# little data (exit 5), report a torn last record as a warning, and refuse
# a damaged capture with its name (exit 1).
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
R="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
C="$SELFCAL_SOURCE_DIR/io/tests/captures"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
run() { set +e; "$R" --station 40,116,50 --json "$tmp/r.json" "$@" 2>"$tmp/err"; st=$?; set -e; }
run "$C/mixed-units.cap"
[ "$st" -eq 5 ] || fail "mixed-units: exit $st, want 5: $(cat "$tmp/err")"
grep -q "too few usable observations" "$tmp/err" || fail "mixed-units: $(cat "$tmp/err")"
grep -q '"n_obs": 7' "$tmp/r.json" || fail "mixed-units: 7 observations expected (see .expected)"
grep -qi nan "$tmp/r.json" && fail "NaN in the report"
run "$C/torn-last-record.cap"
[ "$st" -eq 5 ] || fail "torn: exit $st, want 5"
grep -q "torn" "$tmp/err" || fail "torn: no warning: $(cat "$tmp/err")"
# a capture with a damaged header line: refused, naming file:line (exit 1)
{ head -c 400 "$C/mixed-units.cap"; printf 'XXXXXXXXXXXXXXXXXXXXXXXXXXXXXXXX'; tail -c +433 "$C/mixed-units.cap"; } > "$tmp/bad.cap"
run "$tmp/bad.cap"
[ "$st" -eq 1 ] || fail "damaged capture: exit $st, want 1"
grep -q "bad.cap:[0-9]" "$tmp/err" || fail "damaged capture: no file:line: $(cat "$tmp/err")"
echo "sh_replay_capture: OK"
