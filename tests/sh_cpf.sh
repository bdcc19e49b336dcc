#!/usr/bin/env bash
# An ILRS CPF prediction as a check and as a prior of one pass
# (selfcal-replay --cpf, --cpf-prior; tools/common/tleorbit.c with
# support/cpf.c).  selfcal-sim simulates the seed's 70-degree pass (20x20,
# the seed's noise, R0 210 m, A0 11 mrad, E0 -21 mrad) and writes its true
# orbit as a CPF (--cpf-out: ITRF positions every 60 s, 1 mm):
#  - noise-free, the pass's own orbit and the CPF agree to 0.05 m over the
#    pass (the interpolation and the frame chain, ITRF -> instant frame);
#  - with noise: consistent (chi2 <= 22.46); --cpf-prior with its default
#    sigmas (RTN 2 / 10 / 2 m) takes A0's sigma from ~0.26 to below 0.003
#    mrad (the issue: ~0.0016, the seed's reference method for free), R0,
#    A0, E0 within 3 sigma of the truth, and A0 follows a turn of the
#    CPF's orbit about the vertical one to one (0.9 .. 1.05);
#  - the CPF moved by 300 m in x is flagged and not used;
#  - --tle and --cpf together: exit 2; a malformed CPF: exit 1 with
#    FILE:LINE.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
B="$SELFCAL_BINARY_DIR/tools"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
E="--station 40,116,50 --epoch 2026-03-01T04:00:00Z --span 86400 --elements 7178137,0.001,98,346.09502,90,287.574175 --bias 210,11,-21 --gravity 20x20 --pass 1"
# shellcheck disable=SC2086
"$B/selfcal-sim" $E -o "$tmp/p0.csv" --cpf-out "$tmp/s.cpf" 2>/dev/null || fail "sim"
# shellcheck disable=SC2086
"$B/selfcal-sim" $E --sigma 5,0.14,0.14 -o "$tmp/p.csv" 2>/dev/null || fail "sim, noisy"
R="$B/selfcal-replay -q --station 40,116,50"
$R --cpf "$tmp/s.cpf" --json "$tmp/n0.json" "$tmp/p0.csv" || fail "noise-free: exit $?"
$R --json "$tmp/plain.json" "$tmp/p.csv" || fail "plain: exit $?"
$R --cpf "$tmp/s.cpf" --cpf-prior --json "$tmp/prior.json" "$tmp/p.csv" || fail "prior: exit $?"
awk '/^10 / { $6 += 300 } { print }' "$tmp/s.cpf" > "$tmp/off.cpf"
$R --cpf "$tmp/off.cpf" --cpf-prior --json "$tmp/off.json" "$tmp/p.csv" 2>"$tmp/off.err" \
  || fail "off: exit $?"
python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
def fail(m):
    print("FAIL: " + m, file=sys.stderr); sys.exit(1)
n0, plain, prior, off = (json.load(open("%s/%s.json" % (d, k))) for k in ("n0", "plain", "prior", "off"))
m = max(n0["cpf"]["pass_max_abs_rtn_m"])
print("  noise-free: pass orbit - CPF at most %.4f m over the pass" % m)
if m > 0.05:
    fail("noise-free pass vs its own CPF: %.3f m" % m)
c = prior["cpf"]
if not c["consistent"] or not c["used_as_prior"]:
    fail("CPF not used: %s" % c)
s0, s1 = plain["sigma"]["azimuth_mrad"], prior["sigma"]["azimuth_mrad"]
print("  A0 sigma %.4f -> %.5f mrad (R0 %.3f -> %.3f m); turn about the vertical %.3f" % (
      s0, s1, plain["sigma"]["range_m"], prior["sigma"]["range_m"],
      c["a0_per_turn_about_vertical_rad_rad"]))
if not (s0 > 0.15 and s1 < 0.003):
    fail("A0 sigma %.4f -> %.5f" % (s0, s1))
for k, v in {"range_m": 210.0, "azimuth_mrad": 11.0, "elevation_mrad": -21.0}.items():
    z = (prior["bias"][k] - v) / prior["sigma"][k]
    print("  %-15s %+.5f +- %.5f (%+.2f sigma)" % (k, prior["bias"][k], prior["sigma"][k], z))
    if abs(z) > 3:
        fail("%s %.2f sigma off" % (k, z))
if not 0.9 <= c["a0_per_turn_about_vertical_rad_rad"] <= 1.05:
    fail("turn %s" % c["a0_per_turn_about_vertical_rad_rad"])
o = off["cpf"]
print("  300 m off: chi2 %.1f" % o["chi2"])
if o["consistent"] or o["used_as_prior"] or off["bias"] != plain["bias"]:
    fail("a CPF 300 m off not flagged")
PY
grep -q "disagrees with the pass's own orbit" "$tmp/off.err" || fail "no warning"
set +e
$R --tle "$tmp/s.cpf" --cpf "$tmp/s.cpf" "$tmp/p.csv" >/dev/null 2>&1; st=$?
[ "$st" -eq 2 ] || fail "--tle and --cpf: exit $st"
printf 'H1 CPF 2 SIM 2026 3 1 4 1 01 x\nH9\n' > "$tmp/bad.cpf"
$R --cpf "$tmp/bad.cpf" "$tmp/p.csv" >/dev/null 2>"$tmp/err"; st=$?
set -e
[ "$st" -eq 1 ] || fail "malformed CPF: exit $st"
grep -q "bad.cpf:2: H9 before H1 and H2" "$tmp/err" || fail "$(cat "$tmp/err")"
echo "sh_cpf: OK"
