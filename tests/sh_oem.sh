#!/usr/bin/env bash
# The estimated orbit as CCSDS messages (selfcal-replay --oem/--opm,
# support/ndm.c): on the demo pass
#  - the OEM covers the pass every 10 s (the last tag included), GCRF and
#    ITRF, with the covariance at T0; the OPM holds T0's state;
#  - the ITRF OPM's state is the JSON's state0.ecef (to 1e-6 m, 1e-9 m/s:
#    17 digits of km); its covariance's position block has the sigmas of
#    the JSON's orbit_sigma_rtn (the same matrix in other axes: its trace
#    to 1e-9 relative);
#  - the GCRF and ITRF positions at T0 have the same length (1e-6 m) and
#    differ by the Earth's rotation since J2000 (not equal);
#  - --oem-step out of range: exit 2.
# Other tools' parsers: sh_oem_beyond.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
R="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
P="$SELFCAL_SOURCE_DIR/data/demo/demo-pass.csv"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$R" -q --oem "$tmp/g.oem" --opm "$tmp/g.opm" --json "$tmp/e.json" "$P" || fail "gcrf: exit $?"
"$R" -q --orbit-frame itrf --oem "$tmp/i.oem" --opm "$tmp/i.opm" "$P" || fail "itrf: exit $?"
python3 - "$tmp" <<'PY'
import json, math, sys
d = sys.argv[1]
def fail(m):
    print("FAIL: " + m, file=sys.stderr); sys.exit(1)
def kvn(path):
    kv, data, cov, block = {}, [], [], None
    for line in open(path):
        line = line.strip()
        if not line or line.startswith("COMMENT"):
            continue
        if line in ("META_START", "META_STOP"):
            continue
        if line == "COVARIANCE_START":
            block = "cov"; continue
        if line == "COVARIANCE_STOP":
            block = None; continue
        if "=" in line:
            k, v = (s.strip() for s in line.split("=", 1))
            kv.setdefault(k, v.split("[")[0].strip()); continue
        (cov if block == "cov" else data).append(line.split())
    return kv, data, cov
e = json.load(open(d + "/e.json"))
for fr in ("g", "i"):
    kv, data, cov = kvn("%s/%s.oem" % (d, fr))
    if kv["CCSDS_OEM_VERS"] != "2.0" or kv["CENTER_NAME"] != "EARTH" or kv["TIME_SYSTEM"] != "UTC":
        fail("OEM header %s" % kv)
    if kv["REF_FRAME"] != ("GCRF" if fr == "g" else "ITRF2020"):
        fail("REF_FRAME %s" % kv["REF_FRAME"])
    if len(data) < 70 or any(len(r) != 7 for r in data):
        fail("%s.oem: %d lines" % (fr, len(data)))
    if data[0][0] != kv["START_TIME"] or data[-1][0] != kv["STOP_TIME"]:
        fail("START/STOP_TIME")
    if sum(len(r) for r in cov) != 21:
        fail("covariance: %d values" % sum(len(r) for r in cov))
    for r in data:
        rr = math.sqrt(sum(float(x) ** 2 for x in r[1:4]))
        if not 6700 < rr < 7300:
            fail("|r| %.1f km" % rr)
opm = {fr: kvn("%s/%s.opm" % (d, fr))[0] for fr in ("g", "i")}
x_i = [float(opm["i"][k]) * 1e3 for k in ("X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT")]
x_g = [float(opm["g"][k]) * 1e3 for k in ("X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT")]
ecef = e["state0"]["ecef"]
want = ecef["r_m"] + ecef["v_m_s"]
for a, b, t in zip(x_i, want, [1e-6] * 3 + [1e-9] * 3):
    if abs(a - b) > t:
        fail("ITRF OPM %r vs state0.ecef %r" % (x_i, want))
from datetime import datetime
def utc(s):
    return datetime.strptime(s.rstrip("Z")[:26], "%Y-%m-%dT%H:%M:%S.%f")
if abs((utc(opm["i"]["EPOCH"]) - utc(e["state0"]["t0_utc"])).total_seconds()) > 1e-6:
    fail("OPM EPOCH %s vs t0_utc %s" % (opm["i"]["EPOCH"], e["state0"]["t0_utc"]))
ri, rg = math.sqrt(sum(x * x for x in x_i[:3])), math.sqrt(sum(x * x for x in x_g[:3]))
if abs(ri - rg) > 1e-6 or max(abs(a - b) for a, b in zip(x_i[:3], x_g[:3])) < 1e3:
    fail("GCRF |r| %.6f vs ITRF %.6f" % (rg, ri))
tr = sum(float(opm["g"][k]) * 1e6 for k in ("CX_X", "CY_Y", "CZ_Z"))
s = e["orbit_sigma_rtn_m_m_s"]
if abs(tr - (s[0] ** 2 + s[1] ** 2 + s[2] ** 2)) > 1e-9 * tr:
    fail("position covariance trace %.9g vs the RTN sigmas' %.9g" % (tr, s[0]**2 + s[1]**2 + s[2]**2))
print("  OEM %d states; T0 %s; sigma RTN %.1f / %.1f / %.1f m" % (len(data), opm["i"]["EPOCH"],
      s[0], s[1], s[2]))
PY
set +e
"$R" -q --oem "$tmp/x.oem" --oem-step 0 "$P" >/dev/null 2>&1; st=$?
set -e
[ "$st" -eq 2 ] || fail "--oem-step 0: exit $st, want 2"
echo "sh_oem: OK"
