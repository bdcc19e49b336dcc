#!/bin/bash
# sh_selfcald_net - selfcald's network mode ([net], docs/net-schema.md)
# through a real Mosquitto broker (127.0.0.1, a free port, a password file
# and an ACL letting radar R1 write only under its own topics; started and
# stopped by its pid, ready when it accepts connections) with selfcal-netd,
# the network solver, subscribed (persistent session, --store):
#  - a daemon with a wrong password: refused by the broker (status
#    net.last_error, the log), its record kept in its queue, answering;
#  - selfcald replays a simulated pass with [net] enabled: its pass record
#    is published and acknowledged (status: net connected, queued 0), the
#    solver receives the description and the pass;
#  - the broker stopped, selfcald restarted on its state replays a second
#    pass: the pass is queued (its file in STATE/net, status: queued, not
#    connected) and the daemon's loop goes on (status answers); the broker
#    restarted with its database: the daemon reconnects by itself, the
#    queue empties, the solver (its session resumed) receives the pass;
#  - the broker stopped and restarted under the running daemon: the loss
#    seen (status), the reconnection made by the daemon alone, the
#    description republished (a duplicate to the solver), the retained
#    corrections of the same solution taken as nothing new;
#  - every pass record the daemon kept arrived exactly once as new (a
#    repeat would be a duplicate, which changes nothing), decodes, and
#    equals the points on disk (STATE/points/pass-NNNNNN.txt) bit for bit:
#    tags, values, flags, sigmas, refraction derivatives, the corrections
#    in force, E0, the span;
#  - the end-to-end acknowledgement: the broker restarted without its
#    database and the solver away, pass 3 is acknowledged by the broker
#    with nobody to queue it for; the daemon keeps it among the records
#    awaiting a solution (STATE/net-awaiting, [net] resend_s = 2 here) and
#    sends it again until the solver, back, lists it in a solution's
#    pass_ids: then none is left and it is sent no more;
#  - the solver's corrections for R1 (retained on PREFIX/R1/corr) reach
#    the daemon: status net.corrections carries the solution id the solver
#    logged; in propose mode they go through the write-back policy: the
#    second solution (2 passes, agreeing with the first) becomes the
#    proposal (writeback.proposal_from "net SOLUTION": the elevation
#    corrected by minus the solver's IE, range and azimuth kept as the
#    policy finds them imprecise or not significant), nothing written
#    until selfcalctl approve, then one write verified with that value.
# Skipped (77) without selfcal-netd (SELFCAL_BUILD_NET=OFF), mosquitto or
# its clients.  SELFCAL_TEST_KEEP=1 keeps the directory.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_net
# shellcheck source=tests/broker-lib.bash
. "$SELFCAL_TESTS_DIR/broker-lib.bash"
t_begin=$(date +%s.%N)
broker_need
NPID=
trap '[ -n "$BROKER_PID" ] && kill "$BROKER_PID" 2>/dev/null; [ -n "$NPID" ] && kill "$NPID" 2>/dev/null; test_cleanup' EXIT

# --- two passes of the seed's orbit (600 s each: the fastest that the
# daemon estimates and keeps for its campaign) --------------------------------
for i in 1 2; do
  "$B/tools/selfcal-sim" --station 40,116,50 --epoch 2026-03-0${i}T04:00:00Z \
    --elements 7178137,0.001,98,346.09502,90,287.574175 --span 600 --rate 10 --mask 5 \
    --bias 12,0.5,-0.3 --sigma 5,0.14,0.14 --seed $i --gravity 20x20 \
    --refraction 1013.25,15,60 -o "$D/p$i.csv" 2>/dev/null || fail "selfcal-sim pass $i"
done

# --- the broker ----------------------------------------------------------------
broker_conf "$D" R1:pwR1 netd:pwN
port=$BROKER_PORT
broker_start

# --- the solver, subscribed before the daemon publishes --------------------------
mkdir "$D/store"
"$NETD" --port "$port" --password-file "$D/netd.pw" --client-id netd-test --settle 0.5 \
  --store "$D/store" 2>"$D/netd.log" &
NPID=$!
wait_log "$D/netd.log" "connected to" 10 || fail "netd did not connect: $(cat "$D/netd.log")"

mkdir -p "$D/state"
cat >"$D/d.conf" <<CONF
[daemon]
state_dir = $D/state
control_socket = $D/ctl.sock
[refraction]
pressure_hpa = 1013.25
temperature_c = 15
rh_percent = 60
[station]
lat_deg = 40
lon_deg = 116
h_m = 50
[writeback]
mode = propose
[corrections]
backend = file
file = $D/state/unit-corr.txt
[net]
enable = yes
port = $port
radar_id = R1
password_file = $D/R1.pw
CONF
"$B/daemon/selfcald" --check --config "$D/d.conf" 2>"$D/check.log" || fail "--check: $(cat "$D/check.log")"
NET_IDLE='s["net"]["connected"] and s["net"]["queued"] == 0'

# --- a wrong password: refused by the broker, in the status and the log, the
# pass queued, the daemon answering (its own state and socket) -----------------
mkdir -p "$D/bad"
echo "R1:wrong" >"$D/bad.pw"
chmod 600 "$D/bad.pw"
sed -e "s|$D/state|$D/bad|g; s|$D/ctl.sock|$D/bad.sock|; s|$D/R1.pw|$D/bad.pw|" "$D/d.conf" >"$D/bad.conf"
"$B/daemon/selfcald" --stderr --config "$D/bad.conf" --replay "$D/p1.csv" --stay 2>"$D/bad.log" &
PID=$!
CTL_GOOD=$CTL
CTL="$B/tools/selfcalctl --socket $D/bad.sock"
wait_for "not s['net']['connected'] and 'refused the connection' in s['net']['last_error'] and s['net']['queued'] >= 1" \
  30 "the wrong password refused"
grep -q "net: .*refused the connection" "$D/bad.log" || fail "the refusal not logged: $(tail -3 "$D/bad.log")"
$CTL --json status >"$D/status-bad.json" || fail "status with the wrong password"
stop_pid "$PID" selfcald; PID=
CTL=$CTL_GOOD

# --- pass 1, the broker up ----------------------------------------------------------
"$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay "$D/p1.csv" --stay 2>"$D/log" &
PID=$!
wait_estimated 1 30
wait_for "$SETTLED and $NET_IDLE and s['net']['acked'] >= 2" 30 "pass 1 acknowledged"
wait_log "$D/netd.log" "selfcal/v1/R1/pass/000001: new" 10 || fail "the solver did not get pass 1"
stop_pid "$PID" selfcald; PID=

# --- pass 2, the broker down: queued; delivered when it is back ----------------------
broker_stop
"$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay "$D/p2.csv" --stay 2>>"$D/log" &
PID=$!
wait_estimated 1 30
wait_for "$SETTLED and not s['net']['connected'] and s['net']['queued'] == 2" 20 "pass 2 queued"
ls "$D/state/net" | grep -qx 'R1@pass@000002.json' || fail "pass 2 not in the queue: $(ls "$D/state/net")"
$CTL --json status >"$D/status-down.json" || fail "status with the broker down"
broker_start
wait_for "$NET_IDLE and s['net']['acked'] >= 2" 30 "the queue delivered after the broker's restart"
wait_log "$D/netd.log" "selfcal/v1/R1/pass/000002: new" 20 || fail "the solver did not get pass 2: $(tail -5 "$D/netd.log")"
grep -q "resumed session" "$D/netd.log" || fail "the solver did not resume its session"

# --- the solver's corrections reach the daemon ------------------------------------------
wait_log "$D/netd.log" "radar R1 (2 passes)" 30 || fail "no network solution: $(tail -5 "$D/netd.log")"
wait_for "s['net']['corrections']['solution'] != '' and s['net']['corrections']['passes'] == 2" 20 "the network corrections received"
wait_for "s['writeback']['proposal'] and s['writeback']['proposal_from'] == 'net ' + s['net']['corrections']['solution']" 10 "the network's proposal"
save_answers
cp "$D/corr.json" "$D/corr-before.json"
$CTL approve >"$D/approve.out" 2>&1 || fail "approve: $(cat "$D/approve.out")"
wait_for "s['writeback']['verified'] >= 1" 20 "the approved network correction written"
$CTL --json corrections >"$D/corr.json" || fail "corrections"
# the broker going away under the running daemon: not connected, the loop
# answering; back: reconnected by itself, the retained corrections (the
# same solution) taken as nothing new
broker_stop
wait_for "not s['net']['connected'] and s['net']['last_error'] != ''" 10 "the broker's loss seen"
grep -q "net: .*the broker went away" "$D/log" || fail "the broker's loss not logged"
broker_start
wait_for "s['net']['connected'] and s['net']['connects'] >= 2 and s['net']['queued'] == 0" 20 "reconnected"
wait_log "$D/netd.log" "R1/desc: duplicate" 10 || fail "the description not republished after the reconnection"
$CTL --json status >"$D/status-again.json" || fail "status after the reconnection"
stop_pid "$PID" selfcald; PID=
grep -q "net: corrections of solution" "$D/log" || fail "the corrections not logged"
grep -q "proposal .* from the network solution" "$D/log" || fail "the network's proposal not logged"

python3 - "$D" <<'PY' || fail "checks of the records against the points on disk"
import glob, json, os, re, sys
d = sys.argv[1]
st = json.load(open(d + "/status.json"))["net"]
down = json.load(open(d + "/status-down.json"))["net"]
bad = json.load(open(d + "/status-bad.json"))["net"]
assert not bad["connected"] and bad["connects"] == 0 and bad["acked"] == 0, bad
print("wrong password: %s; %d queued" % (bad["last_error"], bad["queued"]))
assert st["enabled"] and st["radar"] == "R1" and st["queued"] == 0, st
assert not down["connected"] and down["queued"] == 2 and down["last_error"], down
assert json.load(open(d + "/corr-before.json"))["corrections"] == [], "written before approval"
again = json.load(open(d + "/status-again.json"))["net"]
assert again["corrections_received"] == st["corrections_received"], (again, st)
assert again["corrections"]["solution"] == st["corrections"]["solution"]
wb = json.load(open(d + "/status.json"))["writeback"]
nc = st["corrections"]
prop = wb["proposed"]
assert prop[0] == 0 and prop[1] == 0 and prop[3] == 0, prop
assert abs(prop[2] + nc["zero_values_m_rad_rad"][2]) < 1e-15, (prop, nc)
corr = json.load(open(d + "/corr.json"))["corrections"]
assert len(corr) == 1 and corr[0]["result"] == "verified" and corr[0]["new"] == prop, corr
print("network proposal from %s (%d agreeing): el %+.6f mrad, approved and verified" %
      (nc["solution"], nc["agreeing"], prop[2] * 1e3))
log = open(d + "/netd.log").read()
sols = re.findall(r"solution (\S+)", log)
assert st["corrections"]["solution"] in [s.strip(":,;()") for s in sols], (st["corrections"], sols[-3:])
for pid in ("000001", "000002"):
    n = log.count("selfcal/v1/R1/pass/%s: new" % pid)
    assert n == 1, "pass %s new %d times" % (pid, n)

def fl(x):
    return [float(v) for v in x.split(",")]

n_pts = 0
files = sorted(glob.glob(d + "/state/points/pass-*.txt"))
assert [os.path.basename(f) for f in files] == ["pass-000001.txt", "pass-000002.txt"], files
for f in files:
    pid = os.path.basename(f)[5:11]
    m = json.load(open(d + "/store/R1@pass@%s.json" % pid))
    lines = open(f).read().splitlines()
    head = dict(kv.split("=", 1) for kv in lines[1].split()[1:])
    assert m["pass_id"] == pid and m["target"] == head["target"], (m["pass_id"], m["target"])
    assert [m["t_start"][0], m["t_start"][1]] == fl(head["t0"]), (m["t_start"], head["t0"])
    assert [m["t_end"][0], m["t_end"][1]] == fl(head["t1"])
    assert m["max_el_rad"] == float(head["max_el"])
    c = m["correction_in_force"]
    assert [c["range_m"], c["azimuth_rad"], c["elevation_rad"], c["time_s"]] == fl(head["c"])
    assert m["e0_prep_rad"] == float(head["e0"])
    assert m["link_only"] == (head["link_only"] == "1")
    col = {k: i for i, k in enumerate(m["point_fields"])}
    rows = m["points"]
    pts = [ln for ln in lines if ln.startswith("p ")]
    assert len(rows) == len(pts) == int(head["n"]) > 10, (len(rows), len(pts))
    for row, ln in zip(rows, pts):
        w = ln.split()
        want = fl(w[1]) + fl(w[2]) + [int(w[3])] + fl(w[4]) + fl(w[5][3:])
        got = [row[col[k]] for k in ("tai_s", "tai_f", "range_m", "az_rad", "el_rad", "flags",
                                     "sigma_range_m", "sigma_az_rad", "sigma_el_rad",
                                     "refr_ddelay_del_m_rad", "refr_dbend_del")]
        assert got == want, (pid, got, want)
    n_pts += len(rows)
print("sh_selfcald_net: 2 passes, %d points equal bit for bit; pass 2 queued while the broker "
      "was down, delivered once; solution %s received" % (n_pts, st["corrections"]["solution"]))
PY

# --- the end-to-end acknowledgement: a pass the broker took while no solver
# could get it (the broker restarted without its database, the solver away:
# nobody to queue it for) is sent again until a solution lists it ----------
kill "$NPID" 2>/dev/null; wait "$NPID" 2>/dev/null; NPID=
broker_stop KILL
rm -rf "$BROKER_DIR/db"; mkdir -p "$BROKER_DIR/db"; chmod 777 "$BROKER_DIR/db"
broker_start
"$B/tools/selfcal-sim" --station 40,116,50 --epoch 2026-03-03T04:00:00Z \
  --elements 7178137,0.001,98,346.09502,90,287.574175 --span 600 --rate 10 --mask 5 \
  --bias 12,0.5,-0.3 --sigma 5,0.14,0.14 --seed 3 --gravity 20x20 \
  --refraction 1013.25,15,60 -o "$D/p3.csv" 2>/dev/null || fail "selfcal-sim pass 3"
sed -i 's/^\[net\]$/[net]\nresend_s = 2/' "$D/d.conf"
"$B/daemon/selfcald" --stderr --config "$D/d.conf" --replay "$D/p3.csv" --stay 2>>"$D/log" &
PID=$!
wait_estimated 1 30
wait_for "$SETTLED and $NET_IDLE and s['net']['awaiting_solution'] == 1" 30 \
  "pass 3 acknowledged by the broker, awaiting a solution"
ls "$D/state/net-awaiting" | grep -qx 'R1@pass@000003.json' ||
  fail "pass 3 not among the records awaiting a solution: $(ls "$D/state/net-awaiting")"
"$NETD" --port "$port" --password-file "$D/netd.pw" --client-id netd-test --settle 0.5 \
  --store "$D/store" 2>"$D/netd2.log" &
NPID=$!
wait_log "$D/netd2.log" "selfcal/v1/R1/pass/000003: new" 30 ||
  fail "the solver never got pass 3: $(tail -5 "$D/netd2.log")"
wait_log "$D/netd2.log" "radar R1 (3 passes)" 30 || fail "no solution of the 3 passes"
wait_for "s['net']['awaiting_solution'] == 0 and s['net']['used_by_solution'] >= 1 and s['net']['resent'] >= 1" \
  30 "pass 3 listed by a solution, no longer sent"
[ -z "$(ls "$D/state/net-awaiting")" ] || fail "records left awaiting: $(ls "$D/state/net-awaiting")"
grep -q "R1@pass@000003.json: no solution has listed it yet: sent again" "$D/log" ||
  fail "the resend not logged"
$CTL --json status >"$D/status-e2e.json" || fail "status"
python3 -c "
import json; n = json.load(open('$D/status-e2e.json'))['net']
print('end to end: pass 3 sent again %d time(s), then listed by a solution (%d used, %d awaiting)'
      % (n['resent'], n['used_by_solution'], n['awaiting_solution']))"
stop_pid "$PID" selfcald; PID=

kill "$NPID" 2>/dev/null; wait "$NPID" 2>/dev/null; NPID=
broker_stop
echo "sh_selfcald_net: $(python3 -c "print('%.1f' % ($(date +%s.%N) - $t_begin))") s"
