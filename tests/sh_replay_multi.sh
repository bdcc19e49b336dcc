#!/usr/bin/env bash
# selfcal-replay's multi-arc mode end to end, from files made by selfcal-sim
# (20x20 + Sun + Moon in both, the seed's noise):
#  - linked: the 70-degree pass and the next one (104 min later) of one
#    satellite: A0 sigma below 0.01 mrad (single arc: 0.26), biases within
#    4 sigma of the truth (210 m, 11 mrad, -21 mrad);
#  - two radars 500 km apart on one pass: both radars' biases within 4 sigma;
#  - usage errors exit 2, an unknown radar name exits 1.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}"
R="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
S="$SELFCAL_BINARY_DIR/tools/selfcal-sim"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
A="--station 40,116,50 --epoch 2026-03-01T04:00:00Z --elements 7178137,0.001,98,346.09502,90,287.574175 --bias 210,11,-21 --sigma 5,0.14,0.14"
# shellcheck disable=SC2086
"$S" $A --span 7500 --seed 3 --pass 1 -o "$tmp/p1.csv" 2>/dev/null
# shellcheck disable=SC2086
"$S" $A --span 7500 --seed 5 --pass 2 -o "$tmp/p2.csv" 2>/dev/null
"$S" --station 44.4966,116,50 --epoch 2026-03-01T04:00:00Z \
     --elements 7178137,0.001,98,346.09502,90,287.574175 --span 900 \
     --bias -50,-4,6 --sigma 5,0.14,0.14 --seed 4 -o "$tmp/q1.csv" 2>/dev/null

# bias and sigma of radar number $2 (0-based) from the report $1: "b s" per component
jbias() { awk -v want="$2" '
  /"name":/ { r++ }
  r == want + 1 && /"bias": \{/ { inb = 1; ins = 0; next }
  r == want + 1 && /"sigma": \{/ { ins = 1; inb = 0; next }
  /\}/ { inb = ins = 0 }
  inb && /_m"|_mrad"/ { sub(/.*: /, ""); sub(/,$/, ""); b[++nb] = $0 }
  ins && /_m"|_mrad"/ { sub(/.*: /, ""); sub(/,$/, ""); s[++ns] = $0 }
  END { for (i = 1; i <= 3; i++) print b[i], s[i] }' "$1"; }
within() { # truth... per line: "b s" within 4 s of truth
  local i=0 t; while read -r b s; do t=${truths[$i]}; i=$((i + 1))
    awk -v b="$b" -v s="$s" -v t="$t" 'BEGIN { d = b - t; if (d < 0) d = -d; exit !(d <= 4 * s) }' \
      || fail "$1: bias $b not within 4 sigma ($s) of $t"; done; }

"$R" --mode linked --radar A=40,116,50 --obs "$tmp/p1.csv@A@sat1" --obs "$tmp/p2.csv@A@sat1" \
     --json "$tmp/lk.json" > "$tmp/lk.txt" || fail "linked: exit $?"
truths=(210 11 -21); jbias "$tmp/lk.json" 0 | within linked
sa=$(jbias "$tmp/lk.json" 0 | sed -n 2p | cut -d' ' -f2)
echo "linked: A0 sigma $sa mrad"
awk -v s="$sa" 'BEGIN { exit !(s < 0.01) }' || fail "linked A0 sigma $sa not below 0.01 mrad"

"$R" --mode linked --radar A=40,116,50 --radar B=44.4966,116,50 \
     --obs "$tmp/p1.csv@A@sat1" --obs "$tmp/q1.csv@B@sat1" --json "$tmp/r2.json" > /dev/null \
     || fail "two radars: exit $?"
truths=(210 11 -21); jbias "$tmp/r2.json" 0 | within "radar A"
truths=(-50 -4 6); jbias "$tmp/r2.json" 1 | within "radar B"
grep -qi nan "$tmp/lk.json" "$tmp/r2.json" && fail "NaN in a report"

set +e
"$R" --mode linked --obs "$tmp/p1.csv@A@sat1" >/dev/null 2>&1; st=$?
[ "$st" -eq 2 ] || fail "no radar: exit $st, want 2"
"$R" --mode sideways --radar A=40,116,50 --obs "$tmp/p1.csv@A@s" >/dev/null 2>&1; st=$?
[ "$st" -eq 2 ] || fail "bad mode: exit $st, want 2"
"$R" --mode linked --radar A=40,116,50 --obs "$tmp/p1.csv@Z@s" >/dev/null 2>&1; st=$?
[ "$st" -eq 1 ] || fail "unknown radar: exit $st, want 1"
set -e
echo "sh_replay_multi: OK"
