#!/usr/bin/env bash
# A TLE as a check and as a prior of one pass (selfcal-replay --tle,
# --tle-prior; tools/common/tleorbit.c).  selfcal-sim simulates the seed's
# 70-degree pass (20x20 field, the seed's noise, R0 210 m, A0 11 mrad, E0
# -21 mrad) and fits the TLE a catalogue would hold for the satellite
# (--tle-out: SGP4 against the true orbit over a day, a few hundred metres
# rms, SGP4's own theory error).  Then:
#  - --tle alone: the TLE agrees with the pass's own orbit (chi2 <= 22.46,
#    6 dof at 0.999); the estimate is the one without --tle, digit for digit;
#  - --tle-prior: A0's sigma falls from ~0.26 mrad to below 0.04 (the
#    issue's 0.259 -> 0.020 with RTN 100/500/150 m), R0, A0, E0 within 3
#    sigma of the truth, and the report says how A0 follows the TLE's
#    orbit (a turn about the station's vertical one to one: 0.9..1.05);
#  - the same TLE moved 5 km along-track (mean anomaly + 0.0399 deg) is
#    flagged (chi2 > 22.46, a warning on stderr), not used as a prior, and
#    the estimate is the prior-free one;
#  - both JSON documents conform to docs/report-schema.md (block tle);
#  - a malformed TLE file: exit 1 with FILE:LINE; --tle-prior without
#    --tle: exit 2.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
B="$SELFCAL_BINARY_DIR/tools"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$B/selfcal-sim" --station 40,116,50 --epoch 2026-03-01T04:00:00Z --span 86400 \
  --elements 7178137,0.001,98,346.09502,90,287.574175 --sigma 5,0.14,0.14 --bias 210,11,-21 \
  --gravity 20x20 --pass 1 -o "$tmp/p.csv" --tle-out "$tmp/sat.tle" 2>"$tmp/sim.err" \
  || fail "selfcal-sim: $(cat "$tmp/sim.err")"
rms=$(sed -n 's/.*TLE fitted .* position rms \([0-9]*\) m.*/\1/p' "$tmp/sim.err")
[ -n "$rms" ] && [ "$rms" -gt 50 ] && [ "$rms" -lt 3000 ] || fail "TLE fit rms '$rms' m"
echo "  TLE fitted to the true orbit: $rms m rms over a day"
R="$B/selfcal-replay -q --station 40,116,50"
$R --json "$tmp/plain.json" "$tmp/p.csv" || fail "plain: exit $?"
$R --tle "$tmp/sat.tle" --json "$tmp/check.json" "$tmp/p.csv" 2>"$tmp/err" || fail "--tle: exit $?"
$R --tle "$tmp/sat.tle" --tle-prior --json "$tmp/prior.json" "$tmp/p.csv" 2>"$tmp/err" \
  || fail "--tle-prior: exit $?"
python3 - "$tmp" <<'EOF'
import json, sys
d = sys.argv[1]
plain, check, prior = (json.load(open("%s/%s.json" % (d, n))) for n in ("plain", "check", "prior"))
def fail(m):
    print("FAIL: " + m, file=sys.stderr); sys.exit(1)
t = check["tle"]
if not t["consistent"] or t["chi2"] > 22.46 or t["used_as_prior"]:
    fail("the fitted TLE: %s" % t)
if check["bias"] != plain["bias"]:
    fail("--tle alone changed the estimate: %s vs %s" % (check["bias"], plain["bias"]))
p = prior["tle"]
if not p["used_as_prior"]:
    fail("--tle-prior not used: %s" % p)
s0, s1 = plain["sigma"]["azimuth_mrad"], prior["sigma"]["azimuth_mrad"]
print("  A0 sigma %.4f -> %.4f mrad; R0 sigma %.3f -> %.3f m; chi2 %.1f; A0 per turn about "
      "the vertical %.3f, per node %.3f" % (s0, s1, plain["sigma"]["range_m"],
      prior["sigma"]["range_m"], p["chi2"], p["a0_per_turn_about_vertical_rad_rad"],
      p["a0_per_node_rad_rad"]))
if not (s0 > 0.15 and s1 < 0.04):
    fail("A0 sigma %.4f -> %.4f" % (s0, s1))
truth = {"range_m": 210.0, "azimuth_mrad": 11.0, "elevation_mrad": -21.0}
for k, v in truth.items():
    z = (prior["bias"][k] - v) / prior["sigma"][k]
    print("  %-15s %+.5f +- %.5f (%+.2f sigma)" % (k, prior["bias"][k], prior["sigma"][k], z))
    if abs(z) > 3:
        fail("%s %.2f sigma from the truth" % (k, z))
if not 0.9 <= p["a0_per_turn_about_vertical_rad_rad"] <= 1.05:
    fail("A0 per turn about the vertical %s" % p["a0_per_turn_about_vertical_rad_rad"])
EOF
if command -v python3 >/dev/null && [ -n "${SELFCAL_SOURCE_DIR:-}" ]; then
  python3 "$SELFCAL_SOURCE_DIR/tests/json_schema_check.py" "$SELFCAL_SOURCE_DIR/docs/report-schema.md" \
    "$tmp/check.json" "$tmp/prior.json" >/dev/null || fail "the tle block does not conform to the schema"
fi
# the TLE moved 5 km along-track
python3 - "$tmp/sat.tle" "$tmp/off5.tle" <<'EOF'
import sys
l = open(sys.argv[1]).read().splitlines()
def fix(x):
    return x[:68] + str(sum(int(c) if c.isdigit() else c == "-" for c in x[:68]) % 10)
m = float(l[2][43:51]) + 0.0399
open(sys.argv[2], "w").write("\n".join([l[0], l[1], fix(l[2][:43] + "%8.4f" % m + l[2][51:])]) + "\n")
EOF
$R --tle "$tmp/off5.tle" --tle-prior --json "$tmp/off.json" "$tmp/p.csv" 2>"$tmp/err" \
  || fail "off by 5 km: exit $?"
grep -q "disagrees with the pass's own orbit.*not used as a prior" "$tmp/err" \
  || fail "no warning: $(cat "$tmp/err")"
python3 - "$tmp" <<'EOF'
import json, sys
d = sys.argv[1]
off, plain = json.load(open(d + "/off.json")), json.load(open(d + "/plain.json"))
t = off["tle"]
print("  5 km along-track: chi2 %.1f, pass - TLE %+.0f m along-track at T0" % (
      t["chi2"], t["pass_minus_tle_rtn_m_m_s"][1]))
if t["consistent"] or t["used_as_prior"] or t["chi2"] <= 22.46:
    sys.exit("FAIL: a TLE 5 km off not flagged: %s" % t)
if off["bias"] != plain["bias"]:
    sys.exit("FAIL: the flagged TLE changed the estimate")
EOF
printf 'SAT\n1 99999U bad line\n2 99999 also bad\n' > "$tmp/bad.tle"
set +e
$R --tle "$tmp/bad.tle" "$tmp/p.csv" >/dev/null 2>"$tmp/err"; st=$?
set -e
[ "$st" -eq 1 ] || fail "malformed TLE: exit $st, want 1"
grep -q "bad.tle:2: line 1" "$tmp/err" || fail "no FILE:LINE: $(cat "$tmp/err")"
set +e
$R --tle-prior "$tmp/p.csv" >/dev/null 2>"$tmp/err"; st=$?
set -e
[ "$st" -eq 2 ] || fail "--tle-prior alone: exit $st, want 2"
echo "sh_tle: OK"
