#!/usr/bin/env bash
# bench/net/fifty.sh BUILD_DIR - the network solver on a simulated day of a
# network of 50 radars, beyond the campaign's SC_CAMP_MAX_RADARS = 4, so
# solved in neighbourhoods (selfcal-netd --group, default 4): a grid of
# 5 x 10 sites over 20-50 N, 80-130 E (7.5 deg by 5.6 deg, 500-830 km
# apart), R21 and R27 (35 N, 85.6 E and 119 E) the references, each other
# radar with its own R0, A0, E0 (a fixed pseudo-random draw: |R0| < 200 m,
# |A0|, |E0| < 10 mrad) and the nine-term pointing model estimated; one
# satellite, 800 km 98 deg (the one of bench/net/run.sh), 2 Hz, the
# seed's noise, passes of at least 240 s, 5-s normal points: about 200
# passes a day in all.  Prints: the messages into the broker (pass records
# and descriptions, count and bytes), the full solve (a neighbourhood per
# radar: wall, CPU, peak RSS) and its terms against the simulated truth,
# and the cost per update as the passes arrive one at a time, with
# --rolling and without (median, largest, CPU), with the corrections
# published (messages and bytes out).  Not a test: about 10 minutes on the
# 2-core machine.  NETD_GROUP=N: another group size; NETD_TERMS=LIST the
# terms estimated (e.g. zero: R0, IA, IE); NETD_KEEP=DIR: keep the store
# and the solutions there.
set -euo pipefail
B=$(cd "${1:?usage: fifty.sh BUILD_DIR}" && pwd)
top=$(cd "$(dirname "$0")/../.." && pwd)
S=$B/tools/selfcal-sim N=$B/tools/selfcal-netd
G=${NETD_GROUP:-4}
T=()
[ -z "${NETD_TERMS:-}" ] || T=(--terms "$NETD_TERMS")
tmp=${NETD_KEEP:-$(mktemp -d)}
[ -n "${NETD_KEEP:-}" ] || trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp"
cd "$tmp"
rm -rf st ./*.csv
# the sites and their biases: NAME LAT LON R0_M A0_MRAD E0_MRAD REF
python3 - >sites.txt <<'PY'
import random
rnd = random.Random(20)
for i in range(5):
    for j in range(10):
        name = "R%d%d" % (i, j)
        ref = name in ("R21", "R27")
        b = (0.0, 0.0, 0.0) if ref else (rnd.uniform(-200, 200), rnd.uniform(-10, 10),
                                          rnd.uniform(-10, 10))
        print("%s %.4f %.4f %.3f %.4f %.4f %d" % (name, 20 + 7.5 * i, 80 + 50.0 / 9 * j,
                                                 b[0], b[1], b[2], ref))
PY
sat="7178137,0.001,98,346.09502,90,287.574175"
# each radar publishes its own passes (into one store: what the broker
# would carry to the solver)
mkdir st
seed=100
while read -r n lat lon r0 a0 e0 ref; do
    r=""
    if [ "$ref" = 1 ]; then r=,ref; fi
    seed=$((seed + 1))
    "$S" --station "$lat,$lon,50" --elements "$sat" --epoch 2026-03-01T00:00:00Z --span 86400 \
         --rate 2 --min-pass 240 --sigma 5,0.14,0.14 --bias "$r0,$a0,$e0" --seed $seed \
         -o "$n.csv" 2>/dev/null
    "$N" --publish --no-broker --store st --radar "$n=$lat,$lon,50$r" --normal-points 5,0 \
         "${T[@]}" "$n.csv@$n@s1" -q
done <sites.txt
np=$(ls st | grep -c '@pass@') nd=$(ls st | grep -c '@desc')
bp=$(cat st/*@pass@* | wc -c) bd=$(cat st/*@desc* | wc -c)
pts=$(cat st/*@pass@* | grep -o '\],\[' | wc -l)
echo "into the broker: $np pass records, $bp bytes ($((bp / np)) per pass, $pts points:" \
     "$((bp / (pts + np))) bytes per point); $nd descriptions, $bd bytes"
python3 - "$tmp/st" <<'PY'
import collections, glob, json, sys
n = collections.Counter(json.load(open(f))["radar"] for f in glob.glob(sys.argv[1] + "/*@pass@*"))
print("passes per radar: %d to %d (%d radars with passes)"
      % (min(n.values()), max(n.values()), len(n)))
PY
tm() { /usr/bin/time -f "$1: %e s wall, %U s user, peak RSS %M kB" "${@:2}"; }
tm "full solve (a neighbourhood per radar)" "$N" --offline st --group "$G" --json full.json \
    2>full.err || true
grep -E "neighbourhoods solved|peak RSS" full.err
grep -c "neighbourhood .* converged" full.err | sed 's/^/neighbourhoods converged: /'
python3 - full.json sites.txt <<'PY'
import json, sys
truth = {}
for line in open(sys.argv[2]):
    n, lat, lon, r0, a0, e0, ref = line.split()
    truth[n] = (float(r0), float(a0) * 1e-3, float(e0) * 1e-3, ref == "1")
sol = {c["radar"]: c for c in json.load(open(sys.argv[1]))["corrections"]}
pulls, big, sig = [], [], {"R0": [], "IA": [], "IE": []}
for n, (r0, a0, e0, ref) in sorted(truth.items()):
    if ref or n not in sol:
        continue
    for t, v in (("R0", r0), ("IA", a0), ("IE", e0)):
        x = sol[n]["terms"][t]
        if x["status"] != "estimated":
            continue
        p = (x["value"] - v) / x["sigma"]
        pulls.append(abs(p))
        sig[t].append(x["sigma"] * (1 if t == "R0" else 1e3))
        if abs(p) > 3:
            big.append("%s.%s %+.1f" % (n, t, p))
pulls.sort()
print("terms solved for %d of %d radars; R0, IA, IE against the truth: %d pulls, median %.2f, "
      "largest %.2f, %d above 3 (%s)" % (len(sol), len(truth), len(pulls), pulls[len(pulls) // 2],
                                        pulls[-1], len(big), ", ".join(big)))
for t, s in sig.items():
    s.sort()
    print("  %s sigma: median %.4g, largest %.4g %s" % (t, s[len(s) // 2], s[-1],
                                                       "m" if t == "R0" else "mrad"))
PY
tm "each pass, --rolling" "$N" --offline st --group "$G" --each-pass --rolling --json r.json \
    2>r.err || true
grep -E "updates:|peak RSS" r.err
grep -E "update [0-9]+:" r.err | tail -2
tm "each pass, full solves" "$N" --offline st --group "$G" --each-pass --json f.json \
    2>f.err || true
grep -E "updates:|peak RSS" f.err
