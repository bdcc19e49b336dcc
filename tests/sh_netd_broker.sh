#!/usr/bin/env bash
# sh_netd_broker.sh - selfcal-netd through a real Mosquitto broker
# (docs/net-schema.md).  The broker runs on 127.0.0.1 at a free port with
# its own configuration in a temporary directory (a password file made
# with mosquitto_passwd, an ACL letting each radar write only under its
# own topic), started and stopped by its pid, ready when it accepts
# connections.  One pass of the seed's satellite (800 km, 98 deg, 10 Hz,
# the seed's noise) seen by two radars 500 km apart (A at 40 N 116 E with
# R0 210 m, A0 11 mrad, E0 -21 mrad; B at 44.4966 N 116 E, the reference,
# unbiased), 1-s normal points:
#  - the solver (started first: its persistent session exists) receives
#    both radars' descriptions and passes from two publishers, each with
#    its own credentials, solves and publishes each radar's corrections
#    (retained): A's within 3 sigma of the truth, A0's sigma at most 0.002
#    mrad after the one shared pass; equal to selfcal-campaign's offline
#    multi-radar solve of the same files to 1e-6 sigma (netd_compare.py);
#  - offline: A's pass as a unit holding pointing terms (CA, TF, RS)
#    would have measured it, with pointing_in_force: the solver takes them
#    off, the terms within 0.01 sigma of the solve without;
#  - a duplicated pass changes nothing (logged as a duplicate, no new
#    solve, the retained corrections the same); garbage and a message of a
#    newer schema version are refused with the reason, and change nothing;
#  - a second solver fed the same messages in the other order, with
#    duplicates between them, reaches the same solution id and values;
#  - a wrong password is refused (exit 3, the reason logged, the broker
#    logs it too); radar A publishing under B's topic is refused by the
#    broker (the publisher exits 3) and the solution does not change;
#  - the broker down (a publisher without a queue exits 3): radar A's
#    publisher with --queue and --retry-for keeps its messages (its pass
#    as revision 1 with its clock 10 ms off, a description estimating DT
#    with a consider sigma of 1 ms) until the broker, restarted after
#    NETD_DOWN_S (3) seconds with its database, has acknowledged them; the
#    solver reconnects, resumes its persistent session, replaces the pass
#    and detects A's time-tag bias against the reference within 3 sigma,
#    equal to selfcal-campaign's solve to 1e-6 sigma;
#  - the solver stopped while A publishes revision 2: restarted (same
#    client id, its --store), it receives the queued message from its
#    session, keeps B's pass from its store, and finds the same dT;
#  - the broker killed and restarted without its database while a solver
#    runs: the solver's session is gone, and the solver warns that pass
#    records published while it was away are lost to it.
# NETD_KEEP=1 keeps the temporary directory (the logs) and names it.
# Skipped (77) without mosquitto and its clients.
set -uo pipefail
: "${SELFCAL_BINARY_DIR:?}"
SRC="${SELFCAL_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}"
N="$SELFCAL_BINARY_DIR/tools/selfcal-netd"
S="$SELFCAL_BINARY_DIR/tools/selfcal-sim"
C="$SELFCAL_BINARY_DIR/tools/selfcal-campaign"
[ -x "$N" ] || { echo "no selfcal-netd in this build"; exit 77; }
MOSQ=$(command -v mosquitto || echo /usr/sbin/mosquitto)
for t in "$MOSQ" mosquitto_passwd mosquitto_pub mosquitto_sub python3; do
    command -v "$t" >/dev/null || [ -x "$t" ] || { echo "no $t"; exit 77; }
done
tmp=$(mktemp -d)
pids=()
cleanup() {
    local p
    for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
    for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
    if [ -n "${NETD_KEEP:-}" ]; then echo "kept $tmp"; else rm -rf "$tmp"; fi
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
t_begin=$(date +%s.%N)

# --- the passes, and the offline campaign of them ---------------------------
E="--elements 7178137,0.001,98,346.09502,90,287.574175 --epoch 2026-03-01T04:00:00Z --span 900 --sigma 5,0.14,0.14"
# shellcheck disable=SC2086
"$S" --station 40,116,50 $E --bias 210,11,-21 --seed 3 -o "$tmp/a.csv" 2>/dev/null || fail "sim A"
# shellcheck disable=SC2086
"$S" --station 44.4966,116,50 $E --seed 4 -o "$tmp/b.csv" 2>/dev/null || fail "sim B"
RA="A=40,116,50"
RB="B=44.4966,116,50,ref"
MODEL=(--terms zero --normal-points 1,0)
"$C" --radar "$RA" --radar "$RB" "${MODEL[@]}" "$tmp/a.csv@A@sat1" "$tmp/b.csv@B@sat1" \
     --json "$tmp/camp.json" -q 2>"$tmp/camp.err" || fail "selfcal-campaign: $(cat "$tmp/camp.err")"

# --- the broker: credentials, ACL, a free port --------------------------------
SELFCAL_TESTS_DIR="$SRC/tests"
# shellcheck source=tests/broker-lib.bash
. "$SRC/tests/broker-lib.bash"
BROKER_LOG_INFO=1 broker_conf "$tmp" A:pwA B:pwB netd:pwN
echo "netd:wrong" >"$tmp/bad.pw"
port=$BROKER_PORT
# start_broker: in the background, $mq its pid, back when it accepts connections
start_broker() {
    broker_start
    mq=$BROKER_PID
    pids+=("$mq")
}
start_broker
B=(--port "$port")

# wait_for FILE TEXT [S]: until FILE holds TEXT (a fixed string)
wait_for() {
    local i
    for ((i = 0; i < ${3:-30} * 10; i++)); do
        grep -qF -- "$2" "$1" 2>/dev/null && return 0
        sleep 0.1
    done
    return 1
}

# --- the solver, then the two radars' publishers --------------------------------
mkdir "$tmp/s1"
"$N" "${B[@]}" --password-file "$tmp/netd.pw" --client-id netd-test --settle 1 \
     --store "$tmp/s1" --json "$tmp/n1.json" 2>"$tmp/netd1.log" &
nd1=$!
pids+=("$nd1")
wait_for "$tmp/netd1.log" "connected to" 10 || fail "netd did not connect: $(cat "$tmp/netd1.log")"
mkdir "$tmp/sA" "$tmp/sB"
"$N" --publish "${B[@]}" --password-file "$tmp/A.pw" --radar "$RA" "${MODEL[@]}" \
     --store "$tmp/sA" "$tmp/a.csv@A@sat1" 2>"$tmp/pubA.log" || fail "publish A: $(tail -3 "$tmp/pubA.log")"
"$N" --publish "${B[@]}" --password-file "$tmp/B.pw" --radar "$RB" "${MODEL[@]}" \
     --store "$tmp/sB" "$tmp/b.csv@B@sat1" 2>"$tmp/pubB.log" || fail "publish B: $(tail -3 "$tmp/pubB.log")"
grep -q "messages published and acknowledged" "$tmp/pubA.log" || fail "A's messages not acknowledged"
wait_for "$tmp/netd1.log" "radar B (1 passes)" 30 || fail "no solution: $(cat "$tmp/netd1.log")"
sleep 0.3
python3 "$SRC/tests/netd_compare.py" "$tmp/camp.json" "$tmp/n1.json" 1e-6 ||
    fail "the network solve differs from selfcal-campaign's"
python3 - "$tmp/n1.json" <<'PY' || fail "corrections against the truth"
import json, sys
d = json.load(open(sys.argv[1]))
c = {x["radar"]: x for x in d["corrections"]}
a, b = c["A"], c["B"]
assert a["reference"] == "B" and a["n_passes_total"] == 2 and a["converged"], "solve"
assert b["terms"]["IA"]["status"] == "reference", "B is the reference"
for name, truth in (("R0", 210.0), ("IA", 11e-3), ("IE", -21e-3)):
    t = a["terms"][name]
    err = (t["value"] - truth) / t["sigma"]
    scale = 1.0 if name == "R0" else 1e3
    print("A %s = %.6f +- %.6f %s (%+.2f sigma)" % (name, t["value"] * scale, t["sigma"] * scale,
          "m" if name == "R0" else "mrad", err))
    assert abs(err) <= 3.0, name + " beyond 3 sigma"
assert a["terms"]["IA"]["sigma"] <= 0.002e-3, "A0 sigma above 0.002 mrad"
PY
sub_corr() {
    mosquitto_sub -V mqttv5 "${B[@]}" -u A -P pwA -t selfcal/v1/A/corr -C 1 -W 5 2>/dev/null
}
sub_corr >"$tmp/corr1.json" || fail "A cannot read its retained corrections"
grep -q '"kind":"corr"' "$tmp/corr1.json" || fail "the retained corrections: $(head -c 200 "$tmp/corr1.json")"
mosquitto_sub -V mqttv5 "${B[@]}" -u A -P pwA -t selfcal/v1/B/corr -C 1 -W 2 >"$tmp/corrB" 2>&1
grep -q '"kind":"corr"' "$tmp/corrB" && fail "A may read B's corrections (the ACL)"
sol=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["solution"])' "$tmp/n1.json")

# --- pointing terms in force: A's pass as a unit holding CA, TF and RS would
# have measured it (CA sec E, TF cos E, RS R added); the solver takes them off:
# the same terms to 0.01 sigma (second order: CA's sec E at the measured E),
# where a wrong sign would move IA by 60 sigma
mkdir "$tmp/pm"
cp "$tmp/sA/"*.json "$tmp/sB/"*.json "$tmp/pm/"
python3 - "$tmp"/pm/A@pass@*.json <<'PY' || fail "the pass with pointing terms"
import json, math, sys
d = json.load(open(sys.argv[1]))
f = d["point_fields"]
ia, ie, ir = f.index("az_rad"), f.index("el_rad"), f.index("range_m")
ca, tf, rs = 1e-4, -5e-5, 3e-6
d["pointing_in_force"] = {"CA": ca, "TF": tf, "RS": rs}
for row in d["points"]:
    e = row[ie]
    row[ia] = (row[ia] + ca / math.cos(e)) % (2 * math.pi)
    row[ie] = e + tf * math.cos(e)
    row[ir] = row[ir] * (1 + rs)
json.dump(d, open(sys.argv[1], "w"))
PY
"$N" --offline "$tmp/pm" --json "$tmp/npm.json" -q || fail "the offline solve with pointing terms"
python3 - "$tmp/n1.json" "$tmp/npm.json" <<'PY' || fail "the pointing terms in force not taken off"
import json, sys
a, b = ({c["radar"]: c for c in json.load(open(p))["corrections"]}["A"]["terms"]
        for p in sys.argv[1:3])
worst = max(abs(b[k]["value"] - a[k]["value"]) / a[k]["sigma"] for k in ("R0", "IA", "IE"))
print("pointing terms in force taken off: the terms %.1e sigma apart" % worst)
assert worst < 0.01
PY

# --- a duplicated pass: nothing changes --------------------------------------------
pa=$(cd "$tmp/sA" && ls A@pass@*.json)
pb=$(cd "$tmp/sB" && ls B@pass@*.json)
ida=${pa#A@pass@}; ida=${ida%.json}
idb=${pb#B@pass@}; idb=${idb%.json}
n_solves=$(grep -c "solving" "$tmp/netd1.log")
mosquitto_pub -V mqttv5 "${B[@]}" -u A -P pwA -q 1 -t "selfcal/v1/A/pass/$ida" -f "$tmp/sA/$pa" ||
    fail "republish A's pass"
wait_for "$tmp/netd1.log" "selfcal/v1/A/pass/$ida: duplicate" 10 || fail "the duplicate not seen"
sleep 1.5
[ "$(grep -c "solving" "$tmp/netd1.log")" -eq "$n_solves" ] || fail "a duplicate caused a new solve"
# garbage and a newer schema: refused with the reason, nothing else changes
mosquitto_pub -V mqttv5 "${B[@]}" -u A -P pwA -q 1 -t selfcal/v1/A/pass/junk -m 'garbage{' ||
    fail "publish garbage"
mosquitto_pub -V mqttv5 "${B[@]}" -u A -P pwA -q 1 -t selfcal/v1/A/pass/next \
    -m '{"schema":"selfcal-net","version":9,"kind":"pass","radar":"A"}' || fail "publish v9"
wait_for "$tmp/netd1.log" "A/pass/next: refused: schema version 9 is newer" 10 ||
    fail "the newer schema not refused: $(tail -3 "$tmp/netd1.log")"
grep -q "A/pass/junk: refused: not JSON" "$tmp/netd1.log" || fail "garbage not refused"
sleep 1.5
[ "$(grep -c "solving" "$tmp/netd1.log")" -eq "$n_solves" ] || fail "a refused message caused a solve"
sub_corr >"$tmp/corr2.json"
cmp -s "$tmp/corr1.json" "$tmp/corr2.json" || fail "the retained corrections changed after a duplicate"

# --- a second solver, the messages in the other order with duplicates -----------------
"$N" "${B[@]}" --password-file "$tmp/netd.pw" --client-id netd-test-2 --settle 1 --once \
     --min-passes 2 --timeout 30 --json "$tmp/n2.json" 2>"$tmp/netd2.log" &
nd2=$!
pids+=("$nd2")
wait_for "$tmp/netd2.log" "connected to" 10 || fail "netd 2 did not connect"
for m in "B pwB B/pass/$idb sB/$pb" "A pwA A/pass/$ida sA/$pa" "B pwB B/pass/$idb sB/$pb" \
         "A pwA A/desc sA/A@desc.json"; do
    set -- $m
    mosquitto_pub -V mqttv5 "${B[@]}" -u "$1" -P "$2" -q 1 -t "selfcal/v1/$3" -f "$tmp/$4" ||
        fail "publish $3"
done
wait "$nd2"
rc=$?
[ "$rc" -eq 0 ] || fail "netd 2: exit $rc: $(tail -5 "$tmp/netd2.log")"
grep -q "selfcal/v1/B/pass/$idb: duplicate" "$tmp/netd2.log" || fail "netd 2 saw no duplicate"
python3 - "$tmp/n1.json" "$tmp/n2.json" <<'PY' || fail "the reordered messages changed the solution"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
assert a["solution"] == b["solution"], (a["solution"], b["solution"])
ca = {x["radar"]: x["terms"] for x in a["corrections"]}
cb = {x["radar"]: x["terms"] for x in b["corrections"]}
assert ca == cb, "terms differ"
print("reordered, duplicated: the same solution %s" % a["solution"])
PY

# --- security: a wrong password; a radar writing under another's topic ------------------
"$N" "${B[@]}" --password-file "$tmp/bad.pw" --client-id netd-bad --once --timeout 10 \
     2>"$tmp/bad.log"
rc=$?
[ "$rc" -eq 3 ] || fail "a wrong password: exit $rc, want 3: $(cat "$tmp/bad.log")"
grep -q "refused the connection" "$tmp/bad.log" || fail "the refusal not logged: $(cat "$tmp/bad.log")"
wait_for "$tmp/mosquitto.log" "disconnected, not authorised" 5 ||
    fail "the broker did not log the refused client"
mkdir "$tmp/sX"
"$N" --publish "${B[@]}" --password-file "$tmp/A.pw" --client-id pub-impostor \
     --radar "B=44.4966,116,50" --revision 9 "${MODEL[@]}" --store "$tmp/sX" \
     "$tmp/a.csv@B@sat1" 2>"$tmp/impostor.log"
rc=$?
[ "$rc" -eq 3 ] || fail "A publishing as B: exit $rc, want 3: $(tail -3 "$tmp/impostor.log")"
grep -q "refused by the broker" "$tmp/impostor.log" || fail "no refusal: $(tail -3 "$tmp/impostor.log")"
sleep 1.5
grep -q "selfcal/v1/B/pass/$ida" "$tmp/netd1.log" && fail "the impostor's pass reached the solver"
sub_corr >"$tmp/corr3.json"
grep -qF "\"solution\":\"$sol\"" "$tmp/corr3.json" || fail "the solution changed after the impostor"

# --- the broker down: A's publisher queues and sends when it is back ----------------
# A republishes its pass as revision 1 with its clock 10 ms off and a
# description estimating DT (consider sigma 1 ms) while the broker is
# down; its queue keeps the messages until the broker, restarted with its
# database, has acknowledged them; the solver reconnects, resumes its
# session, replaces the pass and finds A's time-tag bias against B
kill "$mq"
wait "$mq" 2>/dev/null
# shellcheck disable=SC2086
"$S" --station 40,116,50 $E --bias 210,11,-21,0.010 --seed 3 -o "$tmp/ad.csv" 2>/dev/null
DT=(--terms R0,IA,IE,DT --consider DT=1 --normal-points 1,0)
"$N" --publish "${B[@]}" --password-file "$tmp/A.pw" --radar "$RA" "${MODEL[@]}" \
     "$tmp/a.csv@A@sat1" 2>"$tmp/down.log"
rc=$?
[ "$rc" -eq 3 ] || fail "publishing without a queue with the broker down: exit $rc, want 3"
grep -q "cannot connect to the broker" "$tmp/down.log" || fail "no message: $(tail -2 "$tmp/down.log")"
"$N" --publish "${B[@]}" --password-file "$tmp/A.pw" --radar "$RA" "${DT[@]}" --revision 1 \
     --queue "$tmp/qA" --retry-for $((${NETD_DOWN_S:-3} + 60)) "$tmp/ad.csv@A@sat1" \
     2>"$tmp/pubA2.log" &
pub=$!
pids+=("$pub")
wait_for "$tmp/pubA2.log" "cannot be reached: retrying" 20 || fail "the publisher does not retry: $(tail -3 "$tmp/pubA2.log")"
[ "$(ls "$tmp/qA" | wc -l)" -eq 2 ] || fail "the queue does not hold A's two messages: $(ls "$tmp/qA")"
sleep "${NETD_DOWN_S:-3}"
start_broker
wait "$pub"
rc=$?
[ "$rc" -eq 0 ] || fail "the queued publisher: exit $rc: $(tail -3 "$tmp/pubA2.log")"
[ -z "$(ls "$tmp/qA")" ] || fail "messages left in the queue: $(ls "$tmp/qA")"
"$C" --radar "$RA" --radar "$RB" "${DT[@]}" "$tmp/ad.csv@A@sat1" "$tmp/b.csv@B@sat1" \
     --json "$tmp/campdt.json" -q 2>"$tmp/campdt.err" || fail "selfcal-campaign dT: $(cat "$tmp/campdt.err")"
wait_for "$tmp/netd1.log" "selfcal/v1/A/pass/$ida: replaced" 20 ||
    fail "the queued pass did not reach the solver: $(tail -5 "$tmp/netd1.log")"
grep -q "resumed session" "$tmp/netd1.log" || fail "the solver did not resume its session"
wait_for "$tmp/netd1.log" "DT +" 30 || fail "no solution with dT: $(tail -3 "$tmp/netd1.log")"
sleep 0.3
# check_dt JSON: A's dT within 3 sigma of 10 ms, equal to selfcal-campaign's
check_dt() {
    python3 "$SRC/tests/netd_compare.py" "$tmp/campdt.json" "$1" 1e-6 ||
        fail "the network solve with dT differs from selfcal-campaign's"
    python3 - "$1" <<'PY' || fail "A's clock error not detected"
import json, sys
d = json.load(open(sys.argv[1]))
a = {x["radar"]: x for x in d["corrections"]}["A"]
t = a["terms"]["DT"]
assert t["status"] == "estimated", t
err = (t["value"] - 0.010) / t["sigma"]
print("A DT = %.4f +- %.4f ms (%+.2f sigma from the 10 ms)" % (t["value"] * 1e3, t["sigma"] * 1e3, err))
assert abs(err) <= 3.0 and abs(t["value"]) > 10 * t["sigma"], "dT"
PY
}
check_dt "$tmp/n1.json"

# --- the solver stopped: its persistent session queues, its store keeps ----------------
kill "$nd1"
wait "$nd1" 2>/dev/null
"$N" --publish "${B[@]}" --password-file "$tmp/A.pw" --radar "$RA" "${DT[@]}" --revision 2 \
     "$tmp/ad.csv@A@sat1" 2>"$tmp/pubA3.log" || fail "publish A's revision 2: $(tail -3 "$tmp/pubA3.log")"
"$N" "${B[@]}" --password-file "$tmp/netd.pw" --client-id netd-test --settle 1 --once \
     --timeout 30 --store "$tmp/s1" --json "$tmp/n3.json" 2>"$tmp/netd3.log" &
nd3=$!
pids+=("$nd3")
wait "$nd3"
rc=$?
[ "$rc" -eq 0 ] || fail "the restarted solver: exit $rc: $(tail -5 "$tmp/netd3.log")"
grep -q "resumed session" "$tmp/netd3.log" || fail "the restarted solver got a new session"
grep -q "selfcal/v1/A/pass/$ida: replaced" "$tmp/netd3.log" ||
    fail "the queued revision did not reach the restarted solver: $(cat "$tmp/netd3.log")"
grep -q "2 passes" "$tmp/netd3.log" || fail "the store did not keep B's pass"
check_dt "$tmp/n3.json"

# --- the broker crashed and restarted without its database: the solver's
# session is gone, and the solver says so (pass records published while it
# was away would be lost to it: docs/net-schema.md, "The broker") ---------
"$N" "${B[@]}" --password-file "$tmp/netd.pw" --client-id netd-test --settle 1 \
     --store "$tmp/s1" 2>"$tmp/netd4.log" &
nd4=$!
pids+=("$nd4")
wait_for "$tmp/netd4.log" "resumed session" || fail "the solver did not resume its session"
kill -KILL "$mq"
wait "$mq" 2>/dev/null
rm -rf "$BROKER_DIR/db"
mkdir -p "$BROKER_DIR/db"
chmod 777 "$BROKER_DIR/db"
start_broker
wait_for "$tmp/netd4.log" "did not keep this solver's session (1 time(s))" ||
    fail "the lost session not reported: $(tail -5 "$tmp/netd4.log")"
kill "$nd4"
wait "$nd4" 2>/dev/null

kill "$mq"
wait "$mq" 2>/dev/null
pids=()
echo "sh_netd_broker: solution $sol; $(python3 -c "print('%.1f' % ($(date +%s.%N) - $t_begin))") s"
