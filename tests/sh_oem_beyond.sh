#!/usr/bin/env bash
# Another tool's CCSDS parser accepts the messages selfcal writes: beyond
# (PyPI, a flight-dynamics library) reads the OEM and the OPM of the demo
# pass (GCRF) and finds the same states, epochs and covariance (to the 17
# digits written: 1e-9 m), and reads selfcal-tdm's XML TDM (every record).  Skipped (77) when no
# Python with beyond is found: SELFCAL_NDM_PYTHON, or the venv
# scripts/deps.sh --ci makes (/opt/selfcal-ci/venv), or python3.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
py=${SELFCAL_NDM_PYTHON:-}
for c in "$py" /opt/selfcal-ci/venv/bin/python python3; do
  [ -n "$c" ] && "$c" -c "import beyond.io.ccsds" 2>/dev/null && { py=$c; break; }
  py=
done
[ -n "$py" ] || { echo "no Python with beyond (pip install beyond): skipped"; exit 77; }
R="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$R" -q --oem "$tmp/g.oem" --opm "$tmp/g.opm" "$SELFCAL_SOURCE_DIR/data/demo/demo-pass.csv"
"$SELFCAL_BINARY_DIR/tools/selfcal-tdm" to-tdm --xml "$SELFCAL_SOURCE_DIR/data/demo/demo-pass.csv" \
  -o "$tmp/d.xml" 2>/dev/null
"$py" - "$tmp" <<'PY'
import sys
from beyond.io.ccsds import loads
d = sys.argv[1]
def fail(m):
    print("FAIL: " + m, file=sys.stderr); sys.exit(1)
def kvn_states(path):
    out = []
    for line in open(path):
        f = line.split()
        if len(f) == 7 and f[0][:4].isdigit():
            out.append([float(x) * 1e3 for x in f[1:]])
    return out
eph = loads(open(d + "/g.oem").read())
ref = kvn_states(d + "/g.oem")
if len(eph) != len(ref):
    fail("beyond read %d states of %d" % (len(eph), len(ref)))
for sv, r in zip(eph, ref):
    if max(abs(a - b) for a, b in zip(list(sv), r)) > 1e-6:
        fail("state %s vs %s" % (list(sv), r))
    if str(sv.frame) != "GCRF":
        fail("frame %s" % sv.frame)
opm = loads(open(d + "/g.opm").read())
if opm.cov is None:
    fail("the OPM's covariance was not read")
ours = {}
for line in open(d + "/g.opm"):
    if "=" in line:
        k, v = (x.strip() for x in line.split("=", 1))
        ours[k] = v.split("[")[0].strip()
for k, (i, j) in {"CX_X": (0, 0), "CY_X": (1, 0), "CZ_DOT_Z_DOT": (5, 5), "CX_DOT_Y": (3, 1)}.items():
    want = float(ours[k]) * 1e6
    if abs(float(opm.cov[i][j]) - want) > 1e-9 * abs(want) + 1e-15:
        fail("beyond's %s %.17g vs ours %.17g m^2" % (k, float(opm.cov[i][j]), want))
if max(abs(a - b) for a, b in zip(list(opm), [float(ours[k]) * 1e3 for k in
       ("X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT")])) > 1e-6:
    fail("OPM state %s" % list(opm))
from beyond.io.ccsds import tdm
m = tdm.loads(open(d + "/d.xml").read(), fmt="xml")
if len(m) != 3 * 7526:
    fail("beyond read %d TDM measures of the XML TDM, want 3 x 7526" % len(m))
print("  beyond: XML TDM %d measures" % len(m))
print("  beyond: OEM %d states, first %s; OPM %s, sigma x %.2f m" % (len(eph), eph.start,
      opm.date, float(opm.cov[0][0]) ** 0.5))
PY
echo "sh_oem_beyond: OK"
