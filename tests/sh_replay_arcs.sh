#!/usr/bin/env bash
# selfcal-replay on observation files holding several passes (issue 12),
# from selfcal-sim (20x20 + Sun + Moon, the seed's noise, small biases
# 3 m, 0.2 mrad, -0.1 mrad):
#  - a two-pass file, single-arc mode: "2 arcs found" with each arc listed
#    (start - end, obs, max el), each arc solved on its own, the JSON's arcs
#    with their estimates, every bias within 3 sigma of the truth; the
#    13.5-deg second pass skipped as too low for a single-pass solve, and
#    solved with --min-max-el 10; --report DIR writes DIR/arc-1 and
#    DIR/arc-2, each of its own arc;
#  - the same file as one --obs in linked mode (one arc of the satellite,
#    two tracks) and indep mode (two arcs): biases within 3 sigma;
#  - a 29 s fragment cut off the end of a pass (140 s gap): listed, skipped as too
#    short with the reason, not fatal (exit 0, the others solved);
#  - --arc-gap: longer than the gap gives the old single arc (exit 5, no
#    initial orbit); 0 is a usage error;
#  - selfcal-sim's default output (a day, five passes) end to end in the
#    single-arc and linked modes.
set -euo pipefail
: "${SELFCAL_BINARY_DIR:?}"
command -v python3 >/dev/null || { echo "python3 missing: skipped"; exit 77; }
R="$SELFCAL_BINARY_DIR/tools/selfcal-replay"
S="$SELFCAL_BINARY_DIR/tools/selfcal-sim"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
A="--station 40,116,50 --epoch 2026-03-01T04:00:00Z --elements 7178137,0.001,98,346.09502,90,287.574175 --bias 3,0.2,-0.1 --sigma 5,0.14,0.14"
# shellcheck disable=SC2086
"$S" $A --span 7500 --seed 3 -o "$tmp/two.csv" 2>"$tmp/sim.err" || fail "sim: exit $?"
grep -q "pass 2 of 2" "$tmp/sim.err" || fail "the simulated file does not hold two passes"

# single-arc mode: the arcs listed, each solved
"$R" --json "$tmp/single.json" --report "$tmp/rep" "$tmp/two.csv" >"$tmp/single.txt" \
    2>"$tmp/single.err" \
    || fail "single-arc mode on two passes: exit $? ($(cat "$tmp/single.err"))"
cat "$tmp/single.err"
grep -q "two.csv: 2 arcs found (gaps > 60 s)" "$tmp/single.err" || fail "no arc listing"
grep -Eq "arc 1: 2026-03-01T04:00:16.5Z? ?.* - 04:12:49.*, 7526 obs, 752 s, max el 70.[01] deg" \
    "$tmp/single.err" || fail "arc 1 not listed as expected"
grep -Eq "arc 2: 2026-03-01T05:42:17.*, 5261 obs, 526 s, max el 13.[45] deg" "$tmp/single.err" \
    || fail "arc 2 not listed as expected"
# arc 2 culminates at 13.5 deg, below the single-pass minimum (15): skipped
# with the reason; with --min-max-el 10 it is solved too
[ "$(grep -c "^arc [12]/2:" "$tmp/single.txt")" -eq 1 ] || fail "not one arc summary"
grep -q "arc 2: .*skipped, too low for a single-pass solve: highest elevation 13.[45] deg" \
    "$tmp/single.err" || fail "arc 2 not skipped as too low"
"$R" --min-max-el 10 --json "$tmp/single10.json" --report "$tmp/rep10" "$tmp/two.csv" \
    >"$tmp/single10.txt" \
    2>/dev/null || fail "single-arc mode, --min-max-el 10: exit $?"
[ "$(grep -c "^arc [12]/2:" "$tmp/single10.txt")" -eq 2 ] || fail "not two arc summaries"

# bias within 3 sigma of the truth: python3 check.py FILE KIND
cat > "$tmp/check.py" <<'EOF'
import json, sys
TRUTH = {"range_m": 3.0, "azimuth_mrad": 0.2, "elevation_mrad": -0.1}
doc, kind = json.load(open(sys.argv[1])), sys.argv[2]
def within(what, b, s):
    for k, t in TRUTH.items():
        z = (b[k] - t) / s[k]
        print("%s %s: %.6g +- %.3g, truth %g: %.2f sigma" % (what, k, b[k], s[k], t, z))
        assert abs(z) < 3, (what, k, z)
if kind == "single":
    arcs = doc["arcs"]
    assert len(arcs) == int(sys.argv[3]), arcs
    assert doc["n_arcs"] == len(arcs) and doc["exit_code"] == 0
    for a in arcs:
        if not a["solved"]:
            assert a["skipped_because"].startswith(("too short", "too low")), a
            assert "estimate" not in a
            print("arc %d skipped: %s" % (a["index"], a["skipped_because"]))
            continue
        e = a["estimate"]
        assert e["converged"] and e["status"] == "success", e["reason"]
        assert e["n_obs"] == a["n_obs"]
        within("arc %d" % a["index"], e["bias"], e["sigma"])
    print("solved", sum(a["solved"] for a in arcs), "skipped", sum(not a["solved"] for a in arcs))
    assert sum(a["solved"] for a in arcs) == int(sys.argv[4])
else:
    tracks = doc["tracks"]
    assert len(tracks) == int(sys.argv[3]), tracks
    assert len(doc["arcs"]) == int(sys.argv[4]), doc["arcs"]
    assert doc["converged"]
    within(kind, doc["radars"][0]["bias"], doc["radars"][0]["sigma"])
EOF
python3 "$tmp/check.py" "$tmp/single.json" single 2 1 || fail "single-arc JSON"
python3 "$tmp/check.py" "$tmp/single10.json" single 2 2 || fail "single-arc JSON, --min-max-el 10"
# --report DIR: one report per arc, DIR/arc-K, each of its own arc
python3 - "$tmp" <<'EOF' || fail "--report per arc"
import json, sys
d = sys.argv[1]
arcs = json.load(open(d + "/single10.json"))["arcs"]
for a in arcs:
    r = json.load(open("%s/rep10/arc-%d/report.json" % (d, a["index"])))
    assert r["n_obs"] == a["n_obs"] and r["bias"] == a["estimate"]["bias"], a["index"]
    assert r["sky_track"]["points_total"] == a["n_obs"] and len(r["sky_track"]["elevation_deg"]) == len(r["sky_track"]["index"])
print("reports: arc-1, arc-2 with their own arcs")
EOF
test -s "$tmp/rep10/arc-2/report.html" || fail "no report.html for arc 2"
test -s "$tmp/rep/arc-1/report.html" || fail "no report.html for arc 1"

# the whole file as one --obs: linked (one arc, two tracks) and indep (two arcs)
"$R" --mode linked --radar A=40,116,50 --obs "$tmp/two.csv@A@sat1" --json "$tmp/lk.json" \
    >/dev/null 2>"$tmp/lk.err" || fail "linked: exit $? ($(cat "$tmp/lk.err"))"
grep -q "two.csv: 2 arcs found (gaps > 60 s), 2 used as tracks of satellite sat1" "$tmp/lk.err" \
    || fail "linked: no track listing: $(cat "$tmp/lk.err")"
python3 "$tmp/check.py" "$tmp/lk.json" linked 2 1 || fail "linked JSON"
"$R" --mode indep --radar A=40,116,50 --obs "$tmp/two.csv@A@sat1" --json "$tmp/in.json" \
    >/dev/null 2>&1 || fail "indep: exit $?"
python3 "$tmp/check.py" "$tmp/in.json" indep 2 2 || fail "indep JSON"

# a 29 s fragment: pass 1 with 04:10:00-04:12:19.9 cut out
awk -F, '!/^2026-03-01T04:1[01]:|^2026-03-01T04:12:[01]/' "$tmp/two.csv" > "$tmp/frag.csv"
"$R" -q --min-max-el 10 --json "$tmp/frag.json" "$tmp/frag.csv" 2>"$tmp/frag.err" \
    || fail "a short fragment is fatal: exit $? ($(cat "$tmp/frag.err"))"
grep -q "frag.csv: 3 arcs found" "$tmp/frag.err" || fail "fragment: $(cat "$tmp/frag.err")"
grep -Eq "arc 2: .*, 291 obs, 29 s, .*: skipped, too short: 29 s \(minimum 60 s\)" \
    "$tmp/frag.err" || fail "fragment not skipped with its reason: $(cat "$tmp/frag.err")"
python3 "$tmp/check.py" "$tmp/frag.json" single 3 2 || fail "fragment JSON"
"$R" --mode linked --radar A=40,116,50 --obs "$tmp/frag.csv@A@s" --json "$tmp/flk.json" \
    >/dev/null 2>"$tmp/flk.err" || fail "linked with a fragment: exit $?"
grep -q "skipped, too short" "$tmp/flk.err" || fail "linked: fragment not reported"
python3 "$tmp/check.py" "$tmp/flk.json" linked 3 1 || fail "linked fragment JSON"

# --arc-gap longer than the gap: one arc, as before issue 12 (mid-pass in the gap)
set +e
"$R" -q --arc-gap 7200 "$tmp/two.csv" 2>"$tmp/err"; st=$?
set -e
[ "$st" -eq 5 ] || fail "--arc-gap 7200: exit $st, want 5"
grep -q "no initial orbit" "$tmp/err" || fail "--arc-gap 7200: $(cat "$tmp/err")"
for g in 0 -5 x; do
  set +e
  "$R" -q --arc-gap "$g" "$tmp/two.csv" 2>/dev/null; st=$?
  set -e
  [ "$st" -eq 2 ] || fail "--arc-gap $g: exit $st, want 2"
done

# selfcal-sim's default: a day of passes in one file
# shellcheck disable=SC2086
"$S" $A --seed 7 -o "$tmp/day.csv" 2>"$tmp/sim.err" || fail "sim (a day): exit $?"
np=$(grep -c "^selfcal-sim: pass " "$tmp/sim.err")
"$R" -q --min-max-el 0 --json "$tmp/day.json" "$tmp/day.csv" 2>"$tmp/day.err" \
    || fail "a day of passes: exit $? ($(cat "$tmp/day.err"))"
grep -q "day.csv: $np arcs found" "$tmp/day.err" || fail "a day: $(cat "$tmp/day.err")"
python3 "$tmp/check.py" "$tmp/day.json" single "$np" "$np" || fail "a day: JSON"
"$R" --mode linked --radar A=40,116,50 --obs "$tmp/day.csv@A@sat1" --json "$tmp/dl.json" \
    >/dev/null 2>&1 || fail "a day, linked: exit $?"
python3 "$tmp/check.py" "$tmp/dl.json" linked "$np" 1 || fail "a day, linked: JSON"
grep -qi nan "$tmp"/*.json && fail "NaN in a report"
echo "sh_replay_arcs: OK ($np passes in a day)"
