#!/usr/bin/env bash
# bench/net/run.sh BUILD_DIR - the network solver on a simulated day of
# four radars (the campaign's limit, SC_CAMP_MAX_RADARS): A at 40 N 116 E,
# B 500 km north (the reference), C 500 km east, D 500 km south, each with
# its own biases; two satellites (800 km 98 deg, 650 km 53 deg), 2 Hz, the
# seed's noise, 5-s normal points.  Prints: the messages' sizes, the
# offline equivalence of selfcal-netd's full solve with selfcal-campaign's
# (netd_compare.py), and the cost per update as the passes arrive one at
# a time, with and without --rolling (selfcal-netd --offline --each-pass),
# and what neighbourhoods of three radars (--group 3) lose against the
# joint solve (group_compare.py: each term's difference in the joint
# sigmas, the sigma ratio).  Not a test: about 5 minutes on the 2-core
# machine.
set -euo pipefail
B=$(cd "${1:?usage: run.sh BUILD_DIR}" && pwd)
top=$(cd "$(dirname "$0")/../.." && pwd)
S=$B/tools/selfcal-sim C=$B/tools/selfcal-campaign N=$B/tools/selfcal-netd
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
sites=(A:40,116,50:210,11,-21 B:44.4966,116,50:0,0,0 C:40,121.87,50:-50,-4,6
       D:35.5,116,50:30,2,-1.5)
sats=("s1:7178137,0.001,98,346.09502,90,287.574175" "s2:7028137,0.001,53,40,0,10")
seed=10 files=() radars=()
for x in "${sites[@]}"; do
    IFS=: read -r n site bias <<<"$x"
    ref=""
    [ "$n" != B ] || ref=,ref
    radars+=(--radar "$n=$site$ref")
    for y in "${sats[@]}"; do
        seed=$((seed + 1))
        "$S" --station "$site" --elements "${y#*:}" --epoch 2026-03-01T00:00:00Z --span 86400 \
             --rate 2 --min-pass 240 --sigma 5,0.14,0.14 --bias "$bias" --seed $seed \
             -o "$n-${y%%:*}.csv" 2>/dev/null
        files+=("$n-${y%%:*}.csv@$n@${y%%:*}")
    done
done
NP=(--normal-points 5,0)
/usr/bin/time -f "selfcal-campaign: %e s wall, %U s user" "$C" "${radars[@]}" "${NP[@]}" \
    "${files[@]}" --json camp.json -q 2>&1 | tail -1
mkdir st
"$N" --publish --no-broker --store st "${radars[@]}" "${NP[@]}" "${files[@]}" -q
echo "messages: $(ls st | wc -l), $(du -sb st | cut -f1) bytes; pass records $(cat st/*@pass@* | wc -c) bytes for $(grep -o '\],\[' st/*@pass@* | wc -l) points"
/usr/bin/time -f "selfcal-netd --offline: %e s wall, %U s user" "$N" --offline st --json n.json -q 2>&1 | tail -1
python3 "$top/tests/netd_compare.py" camp.json n.json 1e-6
"$N" --offline st --each-pass --rolling --json r.json 2>&1 | grep -E "updates:|update [0-9]+:" | tail -4
python3 "$top/tests/netd_compare.py" camp.json r.json 1e-3
"$N" --offline st --each-pass --json f.json 2>&1 | grep -E "updates:" || true
"$N" --offline st --group 3 --json g3.json 2>&1 | grep -E "neighbourhood " || true
python3 "$top/bench/net/group_compare.py" n.json g3.json
