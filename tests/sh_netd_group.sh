#!/usr/bin/env bash
# sh_netd_group.sh - selfcal-netd on a network of more radars than the
# campaign takes (SC_CAMP_MAX_RADARS = 4): five radars, A at 40 N 116 E,
# B 500 km north (the reference), C 500 km east, D 500 km south, E 500 km
# west, each with its own R0, A0, E0; two satellites (800 km 98 deg,
# 650 km 53 deg), half a day, 2 Hz, the seed's noise, 5-s normal points,
# the zero values estimated.  Offline, no broker.  The full solve is a
# neighbourhood per radar (--group, default 4): every radar gets
# corrections from a campaign of four radars that holds it and the
# reference, over those radars' passes only, and its pass ids are all its
# own passes; each non-reference radar's R0, A0, E0 within 3 sigma of the
# simulated truth; a second run on the same messages gives the same
# corrections byte for byte.
set -uo pipefail
: "${SELFCAL_BINARY_DIR:?}"
S=$SELFCAL_BINARY_DIR/tools/selfcal-sim N=$SELFCAL_BINARY_DIR/tools/selfcal-netd
[ -x "$N" ] || { echo "no selfcal-netd in this build"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
sites=(A:40,116,50:210,11,-21 B:44.4966,116,50:0,0,0 C:40,121.87,50:-50,-4,6
       D:35.5,116,50:30,2,-1.5 E:40,110.13,50:80,-6,3)
sats=("s1:7178137,0.001,98,346.09502,90,287.574175" "s2:7028137,0.001,53,40,0,10")
# each radar publishes its own passes (the publisher takes at most four
# radars, as selfcal-campaign), all into one store
mkdir st
seed=10
for x in "${sites[@]}"; do
    IFS=: read -r n site bias <<<"$x"
    ref="" files=()
    [ "$n" != B ] || ref=,ref
    echo "$n $bias" >>truth.txt
    for y in "${sats[@]}"; do
        seed=$((seed + 1))
        "$S" --station "$site" --elements "${y#*:}" --epoch 2026-03-01T00:00:00Z --span 43200 \
             --rate 2 --min-pass 240 --sigma 5,0.14,0.14 --bias "$bias" --seed $seed \
             -o "$n-${y%%:*}.csv" 2>/dev/null || fail "selfcal-sim $n ${y%%:*}"
        files+=("$n-${y%%:*}.csv@$n@${y%%:*}")
    done
    "$N" --publish --no-broker --store st --radar "$n=$site$ref" --terms zero \
        --normal-points 5,0 "${files[@]}" -q || fail "publish $n: exit $?"
done
for run in 1 2; do
    "$N" --offline st --json "s$run.json" 2>"s$run.err" || fail "solve $run: exit $?"
done
grep -q "5 radars: in neighbourhoods of 4" s1.err ||
    fail "no neighbourhood solve: $(head -3 s1.err)"
grep -q "more than 4 radars" s1.err && fail "a radar left out: $(grep 'left out' s1.err)"
python3 - s1.json s2.json truth.txt st <<'PY' || fail "the solution (above)"
import glob, json, re, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
bad = []
strip = lambda s: [json.dumps(c, sort_keys=True) for c in s["corrections"]]
if strip(a) != strip(b) or a["solution"] != b["solution"]:
    bad.append("the two runs differ")
if a.get("group") != 4:
    bad.append("the solution says group %r, want 4" % a.get("group"))
truth = {}
for line in open(sys.argv[3]):
    n, v = line.split()
    truth[n] = [float(x) for x in v.split(",")]
own = {}
for f in glob.glob(sys.argv[4] + "/*@pass@*"):
    m = json.load(open(f))
    own.setdefault(m["radar"], set()).add(m["pass_id"])
corr = {c["radar"]: c for c in a["corrections"]}
if sorted(corr) != sorted(truth):
    bad.append("corrections for %s, want every radar %s" % (sorted(corr), sorted(truth)))
for n, c in sorted(corr.items()):
    if c["n_radars"] != 4 or c["reference"] != "B" or not c["converged"] or c["status"] != 0:
        bad.append("%s: n_radars %d, reference %r, converged %s, status %d" % (
            n, c["n_radars"], c["reference"], c["converged"], c["status"]))
    if set(c["pass_ids"]) != own.get(n, set()):
        bad.append("%s: %d pass ids, its own %d" % (n, len(c["pass_ids"]), len(own.get(n, ()))))
    if c["n_passes_total"] >= sum(len(v) for v in own.values()):
        bad.append("%s: %d passes, not a neighbourhood's" % (n, c["n_passes_total"]))
    for k, t in enumerate(("R0", "IA", "IE")):
        x = c["terms"][t]
        if n == "B":
            if x["status"] != "reference":
                bad.append("B.%s: status %s" % (t, x["status"]))
            continue
        want = truth[n][k] * (1.0 if k == 0 else 1e-3)
        pull = (x["value"] - want) / x["sigma"] if x["sigma"] > 0 else float("inf")
        print("%s.%s %+.6g (truth %+.6g) +- %.3g: %+.2f sigma" % (n, t, x["value"], want,
                                                                  x["sigma"], pull))
        if x["status"] != "estimated" or not abs(pull) < 3.0:
            bad.append("%s.%s: %s, %.2f sigma from the truth" % (n, t, x["status"], pull))
for m in bad:
    print("FAIL:", m)
sys.exit(1 if bad else 0)
PY
grep "neighbourhood" s1.err
[ "$fails" -eq 0 ] && echo "sh_netd_group: ok"
exit $((fails > 0))
