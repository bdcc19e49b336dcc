#!/usr/bin/env bash
# One JSON schema for every output (issue 12): each document selfcal writes
# about an estimate is checked against docs/report-schema.md's tables by
# tests/json_schema_check.py (every member documented with its type, every
# required member present, the shared blocks - bias/sigma/correction/rms
# {range_m, azimuth_mrad, elevation_mrad}, n_used/n_edited {range, azimuth,
# elevation}, state0 - recursively), "schema": "selfcal-report/2" first:
#  - selfcal-replay --json and report.json on the demo pass; with the
#    pipeline and the time-tag bias (ill-posed on one pass: exit 4, a
#    failed estimate's documents), and on a pass too short (exit 5);
#  - a file of two passes (document arcs), linked with a second radar
#    (multi-arc: radar A with dT, time_tag_s present for A only) and indep;
#  - selfcald's report.json and preprocessing.json, and selfcalctl --json
#    status/passes/corrections
#    after a replayed pass (skipped in a build without the daemon);
#  - the same quantity agrees across documents (report.json and --json of
#    one run: bias, sigma, rms, n_used, n_edited equal);
#  - report.json decimated by default (the demo's 7526 points > 5000) and
#    whole with --report-full, the decimated series a subset of the full;
#  - the checker is not vacuous: the version 1 shapes (n_edited an integer,
#    no rms per radar, no schema key) are refused.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}" "${SELFCAL_SOURCE_DIR:?}"
command -v python3 >/dev/null || { echo "python3 missing: skipped"; exit 77; }
B=$SELFCAL_BINARY_DIR
R="$B/tools/selfcal-replay"
S="$B/tools/selfcal-sim"
DOC="$SELFCAL_SOURCE_DIR/docs/report-schema.md"
CHECK="python3 $SELFCAL_SOURCE_DIR/tests/json_schema_check.py $DOC"
tmp=$(mktemp -d); PID=
trap '[ -n "$PID" ] && kill "$PID" 2>/dev/null; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; [ -f "$tmp/d.log" ] && tail -20 "$tmp/d.log" >&2; exit 1; }
P=$SELFCAL_SOURCE_DIR/data/demo/demo-pass.csv

"$R" -q --json "$tmp/one.json" --report "$tmp/rep1" "$P" 2>/dev/null || fail "demo: exit $?"
# report.json's series whole (--report-full); the default above is decimated
"$R" -q --report-full --report "$tmp/repfull" "$P" 2>/dev/null || fail "demo --report-full: exit $?"
# dT on one pass is ill-posed (exit 4): the documents are written all the same
set +e
"$R" -q --pipeline --estimate-dt --json "$tmp/dt.json" --report "$tmp/rep2" "$P" 2>/dev/null
st=$?
set -e
[ "$st" -eq 0 ] || [ "$st" -eq 4 ] || fail "demo with --pipeline --estimate-dt: exit $st"
head -n 43 data/independent-pass-40n116e-lighttime.csv > "$tmp/short.csv"
sed -n '3000,3300p' data/independent-pass-40n116e-lighttime.csv >> "$tmp/short.csv"
set +e
"$R" -q --station 40,116,50 --json "$tmp/short.json" "$tmp/short.csv" 2>/dev/null; st=$?
set -e
[ "$st" -eq 5 ] || fail "short pass: exit $st, want 5"

A="--station 40,116,50 --epoch 2026-03-01T04:00:00Z --elements 7178137,0.001,98,346.09502,90,287.574175 --bias 3,0.2,-0.1 --sigma 5,0.14,0.14"
# shellcheck disable=SC2086
"$S" $A --span 7500 --seed 3 -o "$tmp/two.csv" 2>/dev/null || fail "sim: exit $?"
"$R" -q --json "$tmp/arcs.json" "$tmp/two.csv" 2>/dev/null || fail "two passes: exit $?"
# a second radar 500 km north on the first pass: radar A's dT observable
"$S" --station 44.4966,116,50 --epoch 2026-03-01T04:00:00Z \
  --elements 7178137,0.001,98,346.09502,90,287.574175 --span 900 --bias -5,0.1,0.2 \
  --sigma 5,0.14,0.14 --seed 4 -o "$tmp/q.csv" 2>/dev/null || fail "sim q"
"$R" --mode linked --radar A=40,116,50,dt --radar B=44.4966,116,50 --obs "$tmp/two.csv@A@s1" \
  --obs "$tmp/q.csv@B@s1" --json "$tmp/lk.json" >/dev/null 2>&1 || fail "linked: exit $?"
"$R" --mode indep --radar A=40,116,50 --obs "$tmp/two.csv@A@s1" --json "$tmp/in.json" \
  >/dev/null 2>&1 || fail "indep: exit $?"

docs=("$tmp/one.json=estimate" "$tmp/rep1/report.json=report" "$tmp/repfull/report.json=report"
      "$tmp/dt.json=estimate"
      "$tmp/rep2/report.json=report" "$tmp/short.json=estimate" "$tmp/arcs.json=arcs"
      "$tmp/lk.json=multi-arc" "$tmp/in.json=multi-arc")

# selfcald on one replayed pass: its report.json and selfcalctl's answers
if [ -x "$B/daemon/selfcald" ] && [ -x "$B/tools/selfcalctl" ]; then
  # shellcheck disable=SC2086
  "$S" $A --span 900 --seed 4 -o "$tmp/p1.csv" 2>/dev/null || fail "sim p1"
  mkdir -p "$tmp/state"
  cat > "$tmp/d.conf" <<CONF
[daemon]
state_dir = $tmp/state
control_socket = $tmp/ctl.sock
# the meteorology the passes were simulated with
[refraction]
pressure_hpa = 1013.25
temperature_c = 15
rh_percent = 60
[station]
lat_deg = 40
lon_deg = 116
h_m = 50
[writeback]
mode = off
[pipeline]
enable = no
CONF
  "$B/daemon/selfcald" --stderr --config "$tmp/d.conf" --replay "$tmp/p1.csv" --stay \
    2>"$tmp/d.log" &
  PID=$!
  CTL="$B/tools/selfcalctl --socket $tmp/ctl.sock"
  for _ in $(seq 1 600); do
    kill -0 "$PID" 2>/dev/null || fail "selfcald died"
    if $CTL --json status > "$tmp/status.json" 2>/dev/null &&
       python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); sys.exit(not s["pass"]["estimated"] >= 1)' \
         "$tmp/status.json" 2>/dev/null && [ -s "$tmp/state/reports/latest/report.json" ]; then
      break
    fi
    sleep 0.1
  done
  # the campaign of that pass computed
  for _ in $(seq 1 600); do
    $CTL --json status 2>/dev/null | tr -d ' \n' | grep -q '"campaign":{[^}]*"busy":false,[^}]*"valid":true' && break
    sleep 0.1
  done
  $CTL --json status > "$tmp/status.json" || fail "selfcalctl status"
  $CTL --json campaign > "$tmp/campaign.json" || fail "selfcalctl campaign"
  $CTL --json passes > "$tmp/passes.json" || fail "selfcalctl passes"
  $CTL --json corrections > "$tmp/corr.json" || fail "selfcalctl corrections"
  $CTL --json reports > "$tmp/reports.json" || fail "selfcalctl reports"
  rid=$(python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["reports"]; print(r[-1]["id"] if r else "")'         "$tmp/reports.json")
  [ -n "$rid" ] || fail "no archived report: $(cat "$tmp/reports.json")"
  $CTL --json report "$rid" > "$tmp/report1.json" || fail "selfcalctl report $rid"
  $CTL report 999999 >/dev/null 2>&1 && fail "selfcalctl report of an unknown pass: exit 0"
  adir=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["report"]["directory"])'          "$tmp/report1.json")
  cmp -s "$adir/report.json" "$tmp/state/reports/latest/report.json" ||
    fail "the archived report.json of the last pass is not the latest one"
  carch=$(python3 -c 'import json,sys; c=json.load(open(sys.argv[1]))["campaigns"]; print(c[-1] if c else "")' \
          "$tmp/reports.json")
  [ -n "$carch" ] && [ -s "$carch" ] || fail "no archived campaign update: $(cat "$tmp/reports.json")"
  cp "$carch" "$tmp/campaign-archived.json"
  kill "$PID"; wait "$PID" 2>/dev/null || true; PID=
  python3 -c 'import json,sys; p=json.load(open(sys.argv[1]))["passes"]; sys.exit(not any(x["estimated"] for x in p))' \
    "$tmp/passes.json" || fail "the daemon estimated no pass: $(cat "$tmp/passes.json")"
  cp "$tmp/state/reports/latest/report.json" "$tmp/daemon-report.json"
  cp "$tmp/state/reports/latest/preprocessing.json" "$tmp/daemon-prep.json"
  docs+=("$tmp/daemon-report.json=report" "$tmp/daemon-prep.json=daemon-preprocessing"
         "$tmp/status.json=daemon-status" "$tmp/campaign.json=daemon-campaign"
         "$tmp/passes.json=daemon-passes" "$tmp/corr.json=daemon-corrections"
         "$tmp/reports.json=daemon-reports" "$tmp/report1.json=daemon-report"
         "$tmp/campaign-archived.json=daemon-campaign")
else
  echo "no daemon in this build: selfcald's documents not checked"
fi

$CHECK "${docs[@]}" || fail "a document does not conform to docs/report-schema.md"

# the same quantities in the two documents of one run; dT where estimated
python3 - "$tmp" <<'EOF' || fail "documents disagree"
import json, sys
d = sys.argv[1]
for js, rep in (("one.json", "rep1/report.json"), ("dt.json", "rep2/report.json")):
    a, b = json.load(open(d + "/" + js)), json.load(open(d + "/" + rep))
    for k in ("bias", "sigma", "correction", "rms", "mean_residual", "n_used", "n_edited",
              "bias_orbit_correlation", "n_obs", "status", "converged", "variance_factor"):
        assert a[k] == b[k], (js, k, a[k], b[k])
    assert a["state0"]["t0_utc"] == b["state0"]["t0_utc"]
    print(js, "and", rep, "agree; n_edited", a["n_edited"], "rms", a["rms"])
one = json.load(open(d + "/one.json"))
assert "time_tag_s" not in one["bias"]
lk = json.load(open(d + "/lk.json"))
assert lk["converged"], lk["reason"]
ra, rb = lk["radars"]
assert "time_tag_s" in ra["bias"] and "time_tag_s" in ra["sigma"] and \
    "time_tag" in ra["bias_orbit_correlation"], ra
assert "time_tag_s" not in rb["bias"], rb
print("radar A dT %.3g +- %.3g s" % (ra["bias"]["time_tag_s"], ra["sigma"]["time_tag_s"]))
for r in (ra, rb):
    mine = [t for t in lk["tracks"] if t["radar"] == r["name"]]
    assert r["n_obs"] == sum(t["n_obs"] for t in mine), (r, mine)
    assert sum(r["n_used"].values()) > 0 and r["rms"]["range_m"] > 0, r
arcs = json.load(open(d + "/arcs.json"))
solved = [a for a in arcs["arcs"] if a["solved"]]
assert solved and [a["estimate"]["n_obs"] for a in solved] == [a["n_obs"] for a in solved]
# the 13.5-deg second pass is below the single-pass minimum: skipped, said why
assert all(a["skipped_because"].startswith("too low") for a in arcs["arcs"] if not a["solved"])
print("time-tag members where estimated; the multi-arc radar's counts and rms")
# report.json decimated by default (7526 points > 5000), whole with --report-full,
# the same estimate, and the decimated series a subset of the full ones
dec, full = json.load(open(d + "/rep1/report.json")), json.load(open(d + "/repfull/report.json"))
for blk in ("residuals", "sky_track"):
    a, b = dec[blk], full[blk]
    assert a["decimated"] and not b["decimated"], blk
    assert a["points_total"] == b["points_total"] == dec["n_obs"] == len(b["index"]), blk
    assert len(a["index"]) <= 5000, len(a["index"])
for k in ("bias", "sigma", "rms", "n_edited", "state0"):
    assert dec[k] == full[k], k
r, f = dec["residuals"], full["residuals"]
for j, i in enumerate(r["index"]):
    assert r["t_s"][j] == f["t_s"][i] and r["after"]["range_m"][j] == f["after"]["range_m"][i]
print("report.json: %d of %d points by default, %d with --report-full" %
      (len(r["index"]), r["points_total"], len(f["index"])))
EOF

# not vacuous: schema 1's shapes are refused
python3 - "$tmp" <<'EOF'
import json, sys
d = sys.argv[1]
a = json.load(open(d + "/one.json"))
a["n_edited"] = sum(a["n_edited"].values())
json.dump(a, open(d + "/v1-nedited.json", "w"))
m = json.load(open(d + "/lk.json"))
del m["radars"][0]["rms"], m["radars"][0]["n_used"]
json.dump(m, open(d + "/v1-multi.json", "w"))
r = json.load(open(d + "/rep1/report.json"))
del r["schema"]
json.dump(r, open(d + "/v1-noschema.json", "w"))
EOF
for f in v1-nedited v1-multi v1-noschema; do
  if $CHECK "$tmp/$f.json" > "$tmp/$f.out"; then
    fail "the checker accepted $f.json"
  fi
  head -3 "$tmp/$f.out"
done
grep -q "n_edited: not an object" "$tmp/v1-nedited.out" || fail "v1 n_edited not caught"
grep -q "member 'rms'" "$tmp/v1-multi.out" || fail "missing multi-arc rms not caught"
echo "sh_json_schema: OK (${#docs[@]} documents)"
