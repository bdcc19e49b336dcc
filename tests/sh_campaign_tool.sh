#!/usr/bin/env bash
# selfcal-campaign end to end, from files made by selfcal-sim (20x20 + Sun
# + Moon, the seed's noise, a standard atmosphere's refraction, biases
# 210 m, 11 mrad, -21 mrad):
#  - p.csv: two passes of sat1 (70 deg and, 104 min later, 12 deg), cut
#    automatically, the satellite from its '# target:' line; q.tdm: a
#    pass of SAT2 a day later, the satellite from the TDM participant;
#  - --pipeline with the first round's cut-off at 0 (the 12-degree pass
#    has no point above the default 15): all three used, sat1's two
#    linked and kept by the gate, SAT2 alone; the JSON's fields (terms
#    with formal and consider sigmas, correlation matrix, cluster states
#    in GCRS and ITRS with sigmas, link decisions, per-pass statistics);
#    R0, IA, IE within 4 sigma of the truth;
#  - --terms zero --write-systematic: the [systematic] section read back
#    by selfcal-replay --config: the first pass replayed with it has zero
#    values within 4 of its sigmas;
#  - the same without the lowered cut-off: the low pass is listed as left
#    out with the reason and counted (n_passes_failed 1);
#  - an HTML page with the terms, the sky and the link table;
#  - every JSON document follows docs/report-schema.md (document campaign);
#  - usage errors exit 2, an unknown radar 1, a file without a satellite 1.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}"
C="$SELFCAL_BINARY_DIR/tools/selfcal-campaign"
R="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
S="$SELFCAL_BINARY_DIR/tools/selfcal-sim"
T="$SELFCAL_BINARY_DIR/tools/selfcal-tdm"
[ -x "$C" ] || { echo "no selfcal-campaign in this build"; exit 77; }
command -v python3 >/dev/null || { echo "no python3"; exit 77; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
E="--station 40,116,50 --elements 7178137,0.001,98,346.09502,90,287.574175 --sigma 5,0.14,0.14 --bias 210,11,-21 --refraction 1013.25,15,60"
# shellcheck disable=SC2086
"$S" $E --epoch 2026-03-01T04:00:00Z --span 7500 --seed 3 -o "$tmp/p.csv" 2>/dev/null
sed -i '2a # target: sat1' "$tmp/p.csv"
# shellcheck disable=SC2086
"$S" $E --epoch 2026-03-01T04:00:00Z --span 7500 --seed 3 --pass 1 -o "$tmp/p1.csv" 2>/dev/null
# shellcheck disable=SC2086
"$S" $E --epoch 2026-03-02T04:00:00Z --span 7500 --seed 5 --pass 1 -o "$tmp/q.csv" 2>/dev/null
"$T" to-tdm --object SAT2 "$tmp/q.csv" -o "$tmp/q.tdm" 2>/dev/null

"$C" --radar A=40,116,50 --pipeline --prep pipeline.first_round_min_el_deg=0 \
     "$tmp/p.csv" "$tmp/q.tdm" --json "$tmp/c.json" --report "$tmp/c.html" \
     > "$tmp/c.txt" 2> "$tmp/c.err" || fail "campaign: exit $? ($(cat "$tmp/c.err"))"
grep -q "cluster 1: satellite sat1, 2 passes" "$tmp/c.txt" || fail "no linked cluster in the summary"
grep -q "consider" "$tmp/c.txt" || fail "no consider sigmas in the summary"
python3 - "$tmp/c.json" <<'PY' || fail "campaign JSON"
import json, math, sys
d = json.load(open(sys.argv[1]))
def need(c, what):
    if not c:
        print("FAIL:", what); sys.exit(1)
need(d["schema"] == "selfcal-report/2" and d["kind"] == "campaign", "schema, kind")
need(d["exit_code"] == 0 and d["converged"] and d["solved"], "converged, exit 0")
need(d["n_passes_cut"] == 3 and d["n_passes_used"] == 3 and d["n_passes_failed"] == 0,
     "3 passes cut and used")
need(sorted(d["satellites"]) == ["SAT2", "sat1"], "satellites from '# target:' and the TDM")
r = d["radars"][0]
terms = {t["name"]: t for t in r["terms"]}
need(len(terms) == 13 and all(k in t for t in r["terms"] for k in
     ("value", "sigma", "sigma_consider", "status", "unit", "vif")), "13 terms with sigmas")
for name, truth in (("R0", 210.0), ("IA", 11.0), ("IE", -21.0)):
    t = terms[name]
    need(t["estimated"] and t["sigma"] > 0 and t["sigma_consider"] >= t["sigma"],
         name + " estimated, consider >= formal")
    need(abs(t["value"] - truth) <= 4 * t["sigma"],
         "%s %.6g not within 4 sigma (%.3g) of %g" % (name, t["value"], t["sigma"], truth))
    print("%s = %.6f +- %.6f (consider %.4f) %s" % (name, t["value"], t["sigma"],
                                                    t["sigma_consider"], t["unit"]))
held = [t for t in r["terms"] if not t["estimated"]]
need(all(t["status"] for t in held), "a reason for every held term")
ng = len(d["globals"])
need(ng >= 3 and len(d["correlation"]) == ng and all(len(row) == ng for row in d["correlation"]),
     "correlation matrix ng x ng")
need(all(abs(d["correlation"][i][i] - 1) < 1e-9 for i in range(ng)), "unit diagonal")
cl = d["clusters"]
need(len(cl) == 2, "two clusters")
c1 = [c for c in cl if c["satellite"] == "sat1"][0]
need(len(c1["passes"]) == 2 and c1["link"]["decision"] == "kept" and c1["link"]["dof"] == 6,
     "sat1's two passes linked, kept, 6 dof")
for c in cl:
    for fr in ("gcrs", "itrs"):
        s = c[fr]
        need(len(s["r_m"]) == 3 and len(s["sigma_v_m_s"]) == 3, fr + " state and sigmas")
        need(6.5e6 < math.sqrt(sum(x * x for x in s["r_m"])) < 8e6, fr + " radius")
        need(all(x > 0 for x in s["sigma_r_m"]), fr + " sigmas > 0")
for p in d["passes"]:
    need(p["used"] and p["rms"]["range_m"] > 0 and p["n_used"]["azimuth"] > 0,
         "per-pass statistics")
    need(abs(p["rms"]["azimuth_mrad"] - 0.14) < 0.02, "azimuth rms near the noise")
PY
grep -q "<svg" "$tmp/c.html" && grep -q "Link decisions" "$tmp/c.html" \
    && grep -q "passes used on the sky" "$tmp/c.html" \
    && grep -q "residual against elevation" "$tmp/c.html" || fail "HTML report incomplete"
grep -qi nan "$tmp/c.json" && fail "NaN in the JSON"

# the zero values written back as [systematic] and read by selfcal-replay
"$C" --radar A=40,116,50 --pipeline --prep pipeline.first_round_min_el_deg=0 --terms zero -q \
     "$tmp/p.csv" "$tmp/q.tdm" --write-systematic "$tmp/s.ini" 2>/dev/null \
     || fail "campaign --terms zero: exit $?"
grep -q '^\[systematic\]' "$tmp/s.ini" && grep -q '^az_zero_mrad = ' "$tmp/s.ini" \
    && grep -q '^tilt_az_deg = ' "$tmp/s.ini" || fail "no [systematic] section"
"$R" --config "$tmp/s.ini" --json "$tmp/r.json" "$tmp/p1.csv" > /dev/null 2>&1 \
    || fail "selfcal-replay --config s.ini: exit $?"
python3 - "$tmp/r.json" <<'PY' || fail "replay with the written model"
import json, sys
d = json.load(open(sys.argv[1]))
e = d.get("estimate", d)
pre = e["preprocessing"]
b, s = e["bias"], e["sigma"]
for k in ("range_m", "azimuth_mrad", "elevation_mrad"):
    if abs(b[k]) > 4 * s[k]:
        print("FAIL: replayed %s %.6g not within 4 sigma (%.3g) of zero" % (k, b[k], s[k]))
        sys.exit(1)
print("replayed with the model: R0 %.3f m, A0 %.4f, E0 %.4f mrad" %
      (b["range_m"], b["azimuth_mrad"], b["elevation_mrad"]))
PY

# a day of passes with a pointing model (collimation 0.5, non-perpendicularity
# 0.3, tilt 0.4 mrad toward 30 deg, flexure 0.6 mrad, range scale 20 ppm):
# the nine terms within 5 sigma of the truth (the preprocessing's tilt is
# first order); the model written back and given as the preprocessing's
# known model, a second campaign finds what is left within 4 sigma of zero
# (the known model plus the estimate: the [systematic] formulas)
# shellcheck disable=SC2086
"$S" $E --pointing 0.5,0.3,0.4,30,0.6 --range-scale 20,0 --epoch 2026-03-01T04:00:00Z \
     --span 86400 --seed 7 -o "$tmp/day.csv" 2>/dev/null
sed -i '2a # target: sat1' "$tmp/day.csv"
"$C" --radar A=40,116,50 --pipeline --prep pipeline.first_round_min_el_deg=0 -q "$tmp/day.csv" \
     --json "$tmp/day.json" --write-systematic "A=$tmp/day.ini" 2>/dev/null \
     || fail "day campaign: exit $?"
printf '[pipeline]\nfirst_round_min_el_deg = 0\n' | cat - "$tmp/day.ini" > "$tmp/day2.ini"
"$C" --radar A=40,116,50 --config "$tmp/day2.ini" -q "$tmp/day.csv" --json "$tmp/day2.json" \
     2>/dev/null || fail "day campaign with the model: exit $?"
python3 - "$tmp/day.json" "$tmp/day2.json" <<'PY' || fail "pointing model"
import json, math, sys
t1 = {t["name"]: t for t in json.load(open(sys.argv[1]))["radars"][0]["terms"]}
t2 = {t["name"]: t for t in json.load(open(sys.argv[2]))["radars"][0]["terms"]}
truth = {"R0": 210, "IA": 11, "IE": -21, "CA": 0.5, "NPAE": 0.3, "TN": 0.4 * math.cos(math.radians(30)),
         "TE": 0.4 * math.sin(math.radians(30)), "TF": 0.6, "RS": 20}
for k, v in truth.items():
    a, b = t1[k], t2[k]
    if not (a["estimated"] and abs(a["value"] - v) <= 5 * a["sigma"]):
        print("FAIL: %s %.6g +- %.3g, truth %g" % (k, a["value"], a["sigma"], v)); sys.exit(1)
    if not (b["estimated"] and abs(b["value"]) <= 4 * b["sigma"]):
        print("FAIL: %s left after the model: %.6g +- %.3g" % (k, b["value"], b["sigma"])); sys.exit(1)
    print("%-4s %+.5f +- %.5f (truth %+.5f); after the model %+.5f %s" % (k, a["value"], a["sigma"],
          v, b["value"], a["unit"]))
PY

# the default cut-off: the 12-degree pass fails its single-pass solve,
# is listed with the reason, counted and left out
"$C" --radar A=40,116,50 --pipeline "$tmp/p.csv@A@sat1" "$tmp/q.tdm" --json "$tmp/d.json" \
     > /dev/null 2> "$tmp/d.err" || fail "campaign (default cut-off): exit $?"
grep -q "left out, single-pass solve failed" "$tmp/d.err" || fail "the left-out pass not listed"
python3 - "$tmp/d.json" <<'PY' || fail "left-out pass in the JSON"
import json, sys
d = json.load(open(sys.argv[1]))
out = [p for p in d["passes"] if not p["used"]]
if d["n_passes_failed"] != 1 or len(out) != 1 or not out[0]["left_out_because"]:
    print("FAIL: want one pass left out with a reason"); sys.exit(1)
PY

# every document against docs/report-schema.md's `campaign` tables
python3 "${SELFCAL_SOURCE_DIR:-$(dirname "$0")/..}/tests/json_schema_check.py" \
    "${SELFCAL_SOURCE_DIR:-$(dirname "$0")/..}/docs/report-schema.md" "$tmp/c.json=campaign" \
    "$tmp/day.json=campaign" "$tmp/day2.json=campaign" "$tmp/d.json=campaign" > /dev/null \
    || fail "a campaign document does not follow docs/report-schema.md"

set +e
"$C" "$tmp/p.csv" --terms R0,XX >/dev/null 2>&1; st=$?
[ "$st" -eq 2 ] || fail "unknown term: exit $st, want 2"
"$C" --radar A=40,116,50 >/dev/null 2>&1; st=$?
[ "$st" -eq 2 ] || fail "no file: exit $st, want 2"
"$C" --radar A=40,116,50 --terms DT "$tmp/p.csv" >/dev/null 2>&1; st=$?
[ "$st" -eq 2 ] || fail "DT without a reference radar: exit $st, want 2"
"$C" --radar A=40,116,50 "$tmp/p.csv@Z@sat1" >/dev/null 2>&1; st=$?
[ "$st" -eq 1 ] || fail "unknown radar: exit $st, want 1"
"$C" --radar A=40,116,50 "$tmp/q.csv" >/dev/null 2>&1; st=$?
[ "$st" -eq 1 ] || fail "no satellite: exit $st, want 1"
set -e
"$C" --help | grep -q "write-systematic" || fail "--help"
# --eop: the IERS file's pole and UT1 at each pass and cluster; with
# --polar-motion 0,0 --dut1 0 overriding both, the campaign is the one
# without it (the data were simulated with no Earth orientation), term by
# term; with the file's values the terms move (UT1 - UTC 0.067 s turns the
# Earth by 4.9 urad) and the campaign still converges
EOPF="${SELFCAL_SOURCE_DIR:-$(dirname "$0")/..}/data/eop/finals2000A-2025-12-to-2026-08.all"
"$C" --radar A=40,116,50 --pipeline --prep pipeline.first_round_min_el_deg=0 --eop "$EOPF" \
     --polar-motion 0,0 --dut1 0 "$tmp/p.csv" "$tmp/q.tdm" --json "$tmp/ce0.json" \
     > /dev/null 2>&1 || fail "campaign --eop with overrides: exit $?"
"$C" --radar A=40,116,50 --pipeline --prep pipeline.first_round_min_el_deg=0 --eop "$EOPF" \
     "$tmp/p.csv" "$tmp/q.tdm" --json "$tmp/ce.json" > /dev/null 2>&1 \
  || fail "campaign --eop: exit $?"
python3 - "$tmp/c.json" "$tmp/ce0.json" "$tmp/ce.json" <<'PY' || fail "campaign --eop"
import json, sys
a, b, c = (json.load(open(p)) for p in sys.argv[1:])
ta, tb, tc = ({t["name"]: t for t in d["radars"][0]["terms"]} for d in (a, b, c))
for n in ta:
    if ta[n]["estimated"] and ta[n]["value"] != tb[n]["value"]:
        print("FAIL: %s with the overrides %r, without --eop %r" % (n, tb[n]["value"], ta[n]["value"]))
        sys.exit(1)
if not c["converged"] or all(ta[n]["value"] == tc[n]["value"] for n in ta if ta[n]["estimated"]):
    print("FAIL: --eop: not converged, or nothing moved"); sys.exit(1)
print("  --eop: IA %+.5f -> %+.5f (overrides: equal)" % (ta["IA"]["value"], tc["IA"]["value"]))
PY
echo "sh_campaign_tool: OK"
