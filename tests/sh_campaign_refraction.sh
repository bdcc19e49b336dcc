#!/usr/bin/env bash
# The campaign on refracted passes (the campaign issue's refraction
# must-show): selfcal-sim with tropospheric refraction by the ray trace
# (--refraction 1013.25,15,60: the pipeline's default atmosphere, given
# to the campaign again with --met), 20x20 + Sun + Moon, the seed's noise
# (5 m, 0.14, 0.14 mrad), zero values R0 12 m, A0 0.5 mrad, E0 -0.3 mrad
# and nothing else:
#  - a.csv: sat1 (the README's orbit) over 5 h: two passes, 70 deg and,
#    102 min later, 13.5 deg; b.csv: sat2 (7078 km, 86 deg) over the
#    same 5 h: three passes, 7.9, 88.7 and 8.5 deg;
#  - selfcal-campaign --pipeline (step 6 with the same atmosphere), the
#    first round's cut-off at 0 (the low passes): sat1's two passes alone
#    (--terms zero), both satellites (--terms zero) and both with the
#    default nine terms: each converged (exit 0), every pass used, the
#    links kept, R0, IA, IE within 3 formal sigma of the truth;
#  - the control: the same with --no-refraction does not give that
#    (the refraction step is what recovers the zero values);
#  - selfcal-replay --mode linked (tools/common/replay_multi.c: no
#    preprocessing, so the refraction stays in the data) on the same
#    files: its numbers printed for comparison, not asserted.
# Numbers measured: docs/campaign-tool.md, "Refracted passes".
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}"
C="$SELFCAL_BINARY_DIR/tools/selfcal-campaign"
R="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
S="$SELFCAL_BINARY_DIR/tools/selfcal-sim"
[ -x "$C" ] || { echo "no selfcal-campaign in this build"; exit 77; }
[ -x "$R" ] && [ -x "$S" ] || { echo "no selfcal-replay or selfcal-sim in this build"; exit 77; }
command -v python3 >/dev/null || { echo "no python3"; exit 77; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

ATM=1013.25,15,60
E="--station 40,116,50 --sigma 5,0.14,0.14 --bias 12,0.5,-0.3 --refraction $ATM --epoch 2026-03-01T04:00:00Z --span 18000"
# shellcheck disable=SC2086
"$S" $E --elements 7178137,0.001,98,346.09502,90,287.574175 --seed 3 -o "$tmp/a.csv" 2>/dev/null
# shellcheck disable=SC2086
"$S" $E --elements 7078137,0.001,86,10,0,200 --seed 4 -o "$tmp/b.csv" 2>/dev/null
sed -i '2a # target: sat1' "$tmp/a.csv"
sed -i '2a # target: sat2' "$tmp/b.csv"
P="--radar A=40,116,50 --pipeline --met $ATM --prep pipeline.first_round_min_el_deg=0"

# check JSON NAME NPASSES NCLUSTERS: converged, every pass used, links kept,
# the zero values within 3 sigma
check() {
    python3 - "$@" <<'PY'
import json, sys
path, name, npass, ncl = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
d = json.load(open(path))
def need(c, what):
    if not c:
        print("FAIL: %s: %s" % (name, what)); sys.exit(1)
need(d["exit_code"] == 0 and d["solved"] and d["converged"], "converged, exit 0")
need(d["n_passes_cut"] == npass and d["n_passes_used"] == npass, "%d passes used" % npass)
need(len(d["clusters"]) == ncl and d["n_links_split"] == 0, "%d clusters, no link split" % ncl)
need(all(c["link"]["decision"] in ("kept", "single pass") for c in d["clusters"]), "links kept")
t = {x["name"]: x for x in d["radars"][0]["terms"]}
out = []
for k, truth in (("R0", 12.0), ("IA", 0.5), ("IE", -0.3)):
    x = t[k]
    need(x["estimated"] and x["sigma"] > 0, k + " estimated")
    z = (x["value"] - truth) / x["sigma"]
    out.append("%s %+.4f +- %.4f %s (%+.2f sigma)" % (k, x["value"], x["sigma"], x["unit"], z))
    need(abs(z) < 3, "%s %.6g not within 3 sigma (%.3g) of %g" % (k, x["value"], x["sigma"], truth))
print("%s: %d iterations; %s" % (name, d["iterations"], "; ".join(out)))
PY
}

# shellcheck disable=SC2086
"$C" $P --terms zero -q "$tmp/a.csv" --json "$tmp/c1.json" 2> "$tmp/c1.err" \
    || fail "campaign sat1: exit $? ($(cat "$tmp/c1.err"))"
check "$tmp/c1.json" "campaign sat1, zero" 2 1 || fail "campaign sat1"
# shellcheck disable=SC2086
"$C" $P --terms zero -q "$tmp/a.csv" "$tmp/b.csv" --json "$tmp/c2.json" 2> "$tmp/c2.err" \
    || fail "campaign sat1+sat2: exit $? ($(cat "$tmp/c2.err"))"
check "$tmp/c2.json" "campaign sat1+sat2, zero" 5 3 || fail "campaign sat1+sat2"
# shellcheck disable=SC2086
"$C" $P -q "$tmp/a.csv" "$tmp/b.csv" --json "$tmp/c9.json" 2> "$tmp/c9.err" \
    || fail "campaign sat1+sat2, nine terms: exit $? ($(cat "$tmp/c9.err"))"
check "$tmp/c9.json" "campaign sat1+sat2, nine terms" 5 3 || fail "campaign nine terms"

# the control: without step 6 the same passes do not give the zero values
set +e
# shellcheck disable=SC2086
"$C" $P --no-refraction --terms zero -q "$tmp/a.csv" --json "$tmp/n.json" 2>/dev/null
st=$?
set -e
python3 - "$tmp/n.json" "$st" <<'PY' || fail "the control without refraction"
import json, sys
d = json.load(open(sys.argv[1]))
t = {x["name"]: x for x in d["radars"][0]["terms"]} if d["solved"] else {}
ok = d["converged"] and all(abs(t[k]["value"] - v) < 3 * t[k]["sigma"]
                            for k, v in (("R0", 12.0), ("IA", 0.5), ("IE", -0.3)))
print("campaign sat1, --no-refraction: exit %s, converged %s, variance factor %.4g%s" %
      (sys.argv[2], d["converged"], d["variance_factor"],
       "".join("; %s %+.4g" % (k, t[k]["value"]) for k in ("R0", "IA", "IE") if k in t)))
if ok:
    print("FAIL: the zero values recovered without the refraction step"); sys.exit(1)
PY

# today's linked mode on the same files, for comparison (not asserted)
linked() {
    local name=$1; shift
    set +e
    "$R" --mode linked --radar A=40,116,50 "$@" --json "$tmp/l.json" > /dev/null 2>&1
    local st=$?
    set -e
    python3 - "$tmp/l.json" "$name" "$st" <<'PY' || echo "$name: no report (exit $st)"
import json, sys
d = json.load(open(sys.argv[1]))
r = d["radars"][0]
b, s = r["bias"], r["sigma"]
print("%s: exit %s, converged %s, variance factor %.4g; R0 %+.3f +- %.3f m, A0 %+.4f +- %.4f, "
      "E0 %+.4f +- %.4f mrad" % (sys.argv[2], sys.argv[3], d["converged"], d["variance_factor"],
      b["range_m"], s["range_m"], b["azimuth_mrad"], s["azimuth_mrad"],
      b["elevation_mrad"], s["elevation_mrad"]))
PY
}
linked "selfcal-replay --mode linked sat1" --obs "$tmp/a.csv@A@sat1"
linked "selfcal-replay --mode linked sat1+sat2" --obs "$tmp/a.csv@A@sat1" --obs "$tmp/b.csv@A@sat2"
echo "sh_campaign_refraction: OK"
