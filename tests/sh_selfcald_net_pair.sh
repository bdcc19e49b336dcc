#!/bin/bash
# sh_selfcald_net_pair - two radars calibrating each other through a
# broker, end to end: a real Mosquitto on 127.0.0.1 (a free port, a
# password file, an ACL letting each radar write only under its own
# topics), two selfcald instances each reading its own emulated unit
# (selfcal-emu on a pty, framed serial, the unit's time tags, 300 times
# real time) and the network solver selfcal-netd, all started here, waited
# for by events and stopped by their pids.
#
# The data: the seed's satellite (800 km, 98 deg) on two days, each pass
# seen by radar A (40 N 116 E) and by radar B 500 km north (44.4966 N,
# the reference: unbiased, its terms held), 20 Hz (a tracking radar's usual
# output rate), the seed's noise
# (5 m, 0.14 mrad), a 20x20 field and the tropospheric refraction of the
# standard atmosphere (each daemon's pipeline removes it).  A's truth:
# R0 12 m, A0 0.5 mrad, E0 -0.3 mrad, and its clock 10 ms off (recorded
# tag = true tag + 10 ms).  The solver estimates R0, IA, IE and DT
# (consider sigma of a held DT: 1 ms) for A against B.
#
#  1. Both units play pass 1; both daemons estimate it, publish its record
#     (QoS 1, acknowledged, the queue empty) and their descriptions; the
#     solver solves the shared pass and publishes A's and B's corrections;
#     each daemon receives its own (status net.corrections): A's R0, A0,
#     E0 within 3 sigma of the truth, A0's sigma at most 0.002 mrad after
#     this one shared pass, A's dT within 3 sigma of 10 ms and more than
#     10 sigma from 0 (the clock error detected against the reference),
#     the same in A's status (net.corrections.time_tag_bias_s); B's terms
#     held (reference).
#  2. The broker killed with both daemons running; both units play pass 2
#     (new emulators on the same --link: the daemons reopen their ports);
#     both daemons estimate it and queue its record (status: not
#     connected, queued; its file in STATE/net), their loops answering.
#     After 60 s (NET_DOWN_S) the broker restarted on its database: both
#     daemons reconnect by themselves, their queues empty, the solver
#     receives each radar's pass 2 exactly once as new and solves the two
#     shared passes: A's terms within 3 sigma again, sigmas smaller.
#  3. A's daemon (propose mode) takes the network's zero values through
#     its own write-back policy: the second solution, agreeing with the
#     first, becomes its proposal (writeback.proposal_from "net SOLUTION":
#     minus the solver's terms); nothing written before selfcalctl
#     approve, then one write verified by its unit (ZERO_SET counted by
#     the emulator).  B, the reference, proposes nothing.
#  4. No pass lost: every pass each daemon kept reached the solver once as
#     new (the solver's store holds exactly them), and each record equals
#     the points file the daemon kept; each daemon saw both its records
#     listed by a solution (status net.used_by_solution 2, awaiting 0).
# Skipped (77) without selfcal-netd or mosquitto.  SELFCAL_TEST_KEEP=1
# keeps the directory.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_net_pair
# shellcheck source=tests/broker-lib.bash
. "$SELFCAL_TESTS_DIR/broker-lib.bash"
t_begin=$(date +%s.%N)
broker_need
NET_DOWN_S=${NET_DOWN_S:-60}
NPID= PA= PB= EA= EB=
cleanup_all() {
  local p
  for p in $PA $PB $EA $EB $NPID $BROKER_PID; do kill -KILL "$p" 2>/dev/null; done
  test_cleanup
}
trap cleanup_all EXIT
declare -A SITE=([A]=40 [B]=44.4966)

# --- the passes: two days, both radars -------------------------------------------
for r in A B; do
  mkdir -p "$D/$r/state"
  bias=0,0,0,0 seed0=1
  [ $r = A ] && bias=12,0.5,-0.3,0.010 seed0=0
  for i in 1 2; do
    "$B/tools/selfcal-sim" --station "${SITE[$r]},116,50" --epoch 2026-03-0${i}T04:00:00Z \
      --elements 7178137,0.001,98,346.09502,90,287.574175 --span 900 --rate 20 --mask 5 \
      --bias $bias --sigma 5,0.14,0.14 --seed $((i * 2 + seed0)) --gravity 20x20 \
      --refraction 1013.25,15,60 -o "$D/$r/p$i.csv" 2>/dev/null || fail "selfcal-sim $r pass $i"
  done
done

# --- the broker ---------------------------------------------------------------------
broker_conf "$D" A:pwA B:pwB netd:pwN
port=$BROKER_PORT
# wait_r RADAR PYEXPR SECONDS WHAT: wait_for on that radar's daemon
wait_r() {
  local r=$1 CTL="$B/tools/selfcalctl --socket $D/$1/ctl.sock" PID
  [ "$r" = A ] && PID=$PA || PID=$PB
  shift
  wait_for "$@"
}
ctl() { local r=$1; shift; "$B/tools/selfcalctl" --socket "$D/$r/ctl.sock" "$@"; }
# start_unit RADAR PASS: that radar's unit playing pass PASS on the pty
# linked at D/RADAR/pty; sets EA or EB
start_unit() {
  local r=$1 t pid
  : >"$D/$r/emu.out"
  "$B/tools/selfcal-emu" --serial --speed 300 --gap 5 --link "$D/$r/pty" \
    --stats-file "$D/$r/emu$2.stats" "$D/$r/p$2.csv" >"$D/$r/emu.out" 2>>"$D/$r/emu.err" &
  pid=$!
  [ "$r" = A ] && EA=$pid || EB=$pid
  for t in $(seq 1 $((100 * DL))); do
    grep -q '^READY ' "$D/$r/emu.out" && return 0
    kill -0 "$pid" 2>/dev/null || fail "emulator $r died: $(cat "$D/$r/emu.err")"
    sleep 0.05
  done
  fail "emulator $r: no READY line"
}
stop_unit() {
  local pid=$EA
  [ "$1" = B ] && pid=$EB
  kill -TERM "$pid"; wait "$pid" 2>/dev/null
}
broker_start

# --- the solver ------------------------------------------------------------------------
mkdir "$D/store"
"$NETD" --port "$port" --password-file "$D/netd.pw" --client-id netd-pair --settle 1 \
  --reference B --terms R0,IA,IE,DT --consider DT=1 --store "$D/store" --json "$D/sol.json" \
  2>"$D/netd.log" &
NPID=$!
wait_log "$D/netd.log" "connected to" 10 || fail "netd did not connect: $(cat "$D/netd.log")"

# --- the daemons -----------------------------------------------------------------------
for r in A B; do
  cat >"$D/$r/d.conf" <<CONF
[daemon]
state_dir = $D/$r/state
control_socket = $D/$r/ctl.sock
status_interval_s = 0.5
[refraction]
pressure_hpa = 1013.25
temperature_c = 15
rh_percent = 60
[station]
lat_deg = ${SITE[$r]}
lon_deg = 116
h_m = 50
[pass]
max_gap_s = 1
[writeback]
mode = propose
[corrections]
backend = io
[io]
site = $r
year = 2026
unit.radar.id = 1
unit.radar.protocol = frames
unit.radar.port = $D/$r/pty
unit.radar.unit_time = yes
[net]
enable = yes
port = $port
radar_id = $r
password_file = $D/$r.pw
CONF
  "$B/daemon/selfcald" --check --config "$D/$r/d.conf" 2>"$D/$r/check.log" ||
    fail "--check $r: $(cat "$D/$r/check.log")"
done
"$B/daemon/selfcald" --stderr --config "$D/A/d.conf" 2>"$D/A/log" &
PA=$!
"$B/daemon/selfcald" --stderr --config "$D/B/d.conf" 2>"$D/B/log" &
PB=$!
fail_r() { echo "FAIL: $*"; for r in A B; do echo "--- $r"; tail -15 "$D/$r/log"; done
           echo "--- netd"; tail -10 "$D/netd.log"; exit 1; }
NET_IDLE='s["net"]["connected"] and s["net"]["queued"] == 0'
SETTLED_NET="$SETTLED and $NET_IDLE"

# --- 1. pass 1 ---------------------------------------------------------------------------
start_unit A 1
start_unit B 1
for r in A B; do
  wait_r $r "s['pass']['estimated'] >= 1" 60 "$r: pass 1 estimated"
  wait_r $r "$SETTLED_NET and s['net']['acked'] >= 2" 30 "$r: pass 1 acknowledged"
done
wait_log "$D/netd.log" "radar A (1 passes)" 60 || fail_r "no network solution of pass 1"
for r in A B; do
  wait_r $r "s['net']['corrections']['solution'] != '' and s['net']['corrections']['passes'] == 2" \
    30 "$r: the corrections of the shared pass"
  ctl $r --json status >"$D/$r/status1.json" || fail "status $r"
done
cp "$D/sol.json" "$D/sol1.json"

# --- 2. the broker down for NET_DOWN_S with both daemons running; pass 2 ----------------
t_down=$(date +%s.%N)
broker_stop KILL
for r in A B; do
  wait_r $r "not s['net']['connected']" 20 "$r: the broker's loss seen"
  stop_unit $r
  start_unit $r 2
done
for r in A B; do
  wait_r $r "s['pass']['estimated'] >= 2 and $SETTLED and not s['net']['connected'] and s['net']['queued'] >= 1" \
    60 "$r: pass 2 estimated and queued"
  ls "$D/$r/state/net" | grep -qx "$r@pass@000002.json" ||
    fail_r "$r: pass 2 not in the queue: $(ls "$D/$r/state/net")"
  ctl $r --json status >"$D/$r/status-down.json" || fail "status $r with the broker down"
done
left=$(python3 -c "print(max(0.0, $NET_DOWN_S - ($(date +%s.%N) - $t_down)))")
sleep "$left"
down_s=$(python3 -c "print('%.1f' % ($(date +%s.%N) - $t_down))")
broker_start
# the solver's persistent session survived the crash (the broker saves its
# database every second: broker-lib.bash): what the daemons publish before
# the solver is back is queued for it
wait_log "$D/netd.log" "resumed session" 30 || fail_r "the solver's session was not kept"
for r in A B; do
  wait_r $r "$NET_IDLE and s['net']['connects'] >= 2" 60 "$r: reconnected, the queue delivered"
done
wait_log "$D/netd.log" "selfcal/v1/A/pass/000002: new" 30 || fail_r "the solver did not get A's pass 2"
wait_log "$D/netd.log" "selfcal/v1/B/pass/000002: new" 30 || fail_r "the solver did not get B's pass 2"
wait_log "$D/netd.log" "radar A (2 passes)" 60 || fail_r "no network solution of the two passes"

# --- 3. A's proposal from the network, approved, written, verified -------------------------
wait_r A "s['net']['corrections']['passes'] == 4" 30 "A: the corrections of both passes"
wait_r A "s['writeback']['proposal'] and s['writeback']['proposal_from'] == 'net ' + s['net']['corrections']['solution']" \
  20 "A: the network's proposal"
wait_r B "s['net']['corrections']['passes'] == 4" 30 "B: the corrections of both passes"
# the end-to-end acknowledgement: each daemon's two records listed by a
# solution (its corrections' pass_ids), none left awaiting, none sent again
for r in A B; do
  wait_r $r "s['net']['awaiting_solution'] == 0 and s['net']['used_by_solution'] == 2 and s['net']['resent'] == 0" \
    30 "$r: both pass records listed by a solution"
done
for r in A B; do
  ctl $r --json status >"$D/$r/status2.json" || fail "status $r"
  ctl $r --json corrections >"$D/$r/corr-before.json" || fail "corrections $r"
done
cp "$D/sol.json" "$D/sol2.json"
ctl A approve >"$D/approve.out" 2>&1 || fail_r "approve: $(cat "$D/approve.out")"
wait_r A "s['writeback']['verified'] >= 1" 30 "A: the approved correction written and verified"
ctl A --json corrections >"$D/A/corr.json" || fail "corrections A"
ctl A --json status >"$D/A/status3.json" || fail "status A"
for r in A B; do ctl $r --json passes >"$D/$r/passes.json" || fail "passes $r"; done
kill -TERM "$PA"; wait "$PA"; rc=$?; PA=
[ $rc -eq 0 ] || fail "selfcald A exit status $rc"
kill -TERM "$PB"; wait "$PB"; rc=$?; PB=
[ $rc -eq 0 ] || fail "selfcald B exit status $rc"
stop_unit A; EA=
stop_unit B; EB=
kill -TERM "$NPID"; wait "$NPID" 2>/dev/null; NPID=
broker_stop
zero_sets=$(sed -n 's/^zero_sets=//p' "$D/A/emu2.stats")

python3 -B - "$D" "$down_s" "${zero_sets:-0}" <<'PY' || fail "checks of the daemons' answers"
import glob, json, os, re, sys
d, down_s, zero_sets = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
def js(p):
    return json.load(open(os.path.join(d, p)))
def want(ok, what, w, g):
    print("%-70s want %-14s got %s" % (what, w, g))
    assert ok, what
truth = (12.0, 0.5e-3, -0.3e-3)
unit = ((1.0, "m"), (1e3, "mrad"), (1e3, "mrad"))
name = ("R0", "A0", "E0")
def check_terms(tag, st):
    nc = st["net"]["corrections"]
    for k in range(3):
        v, s = nc["zero_values_m_rad_rad"][k], nc["sigma_m_rad_rad"][k]
        z = (v - truth[k]) / s
        print("  A %s %-3s %+10.5f +- %.5f %s (truth %+.4f: %+.2f sigma)" % (
            tag, name[k], v * unit[k][0], s * unit[k][0], unit[k][1], truth[k] * unit[k][0], z))
        want(abs(z) < 3, "A %s: %s within 3 sigma of the truth" % (tag, name[k]), "< 3",
             "%.2f" % abs(z))
    return nc
def sol_term(sol, radar, t):
    return {x["radar"]: x for x in sol["corrections"]}[radar]["terms"][t]

# 1. one shared pass
a1, b1 = js("A/status1.json"), js("B/status1.json")
nc1 = check_terms("1 shared pass", a1)
want(nc1["reference"] == "B" and nc1["radars"] == 2 and nc1["passes"] == 2,
     "A: solution with B as the reference, 2 radars, 2 passes", "B 2 2",
     "%s %d %d" % (nc1["reference"], nc1["radars"], nc1["passes"]))
want(nc1["sigma_m_rad_rad"][1] * 1e3 <= 0.002, "A: A0 sigma after one shared pass (mrad)",
     "<= 0.002", "%.5f" % (nc1["sigma_m_rad_rad"][1] * 1e3))
want(b1["net"]["corrections"]["solution"] == nc1["solution"], "B: the same solution", nc1["solution"],
     b1["net"]["corrections"]["solution"])
s1 = js("sol1.json")
want(s1["solution"] == nc1["solution"] if "solution" in s1 else True,
     "the solver's JSON is that solution", nc1["solution"], s1.get("solution"))
dt = sol_term(s1, "A", "DT")
z = (dt["value"] - 0.010) / dt["sigma"]
print("  A dT %.4f +- %.4f ms (%+.2f sigma from 10 ms)" % (dt["value"] * 1e3, dt["sigma"] * 1e3, z))
want(dt["status"] == "estimated" and abs(z) < 3 and abs(dt["value"]) > 10 * dt["sigma"],
     "A: its clock error seen as dT against the reference", "10 ms, < 3 sigma", "%.2f sigma" % z)
want(nc1["time_tag_bias_status"] == "estimated" and nc1["time_tag_bias_s"] == dt["value"] and
     nc1["time_tag_bias_sigma_s"] == dt["sigma"], "A's daemon: the same dT in its status",
     "%.6f ms" % (dt["value"] * 1e3), "%s %.6f ms" % (nc1["time_tag_bias_status"],
                                                      nc1.get("time_tag_bias_s", 0) * 1e3))
bt = [sol_term(s1, "B", t)["status"] for t in ("R0", "IA", "IE")]
want(all(x == "reference" for x in bt), "B: its terms held (the reference)", "reference", bt)

# 2. the broker down
for r in "AB":
    dn = js(r + "/status-down.json")["net"]
    want(not dn["connected"] and dn["queued"] >= 1 and dn["last_error"],
         "%s: broker down: not connected, pass 2 queued" % r, "queued >= 1",
         "connected %s queued %d" % (dn["connected"], dn["queued"]))
want(down_s >= 60 or os.environ.get("NET_DOWN_S"), "the broker down (s)", ">= 60", down_s)
a2 = js("A/status2.json")
nc2 = check_terms("2 shared passes", a2)
want(nc2["passes"] == 4 and nc2["solution"] != nc1["solution"], "A: a new solution of 4 passes",
     4, nc2["passes"])
want(all(nc2["sigma_m_rad_rad"][k] < nc1["sigma_m_rad_rad"][k] for k in range(3)),
     "A: every sigma smaller with the second shared pass", "smaller",
     ["%.3g" % (x / y) for x, y in zip(nc2["sigma_m_rad_rad"], nc1["sigma_m_rad_rad"])])
dt = sol_term(js("sol2.json"), "A", "DT")
z = (dt["value"] - 0.010) / dt["sigma"]
print("  A dT %.4f +- %.4f ms (%+.2f sigma from 10 ms), two passes" % (
    dt["value"] * 1e3, dt["sigma"] * 1e3, z))
want(abs(z) < 3, "A: dT within 3 sigma of 10 ms, two passes", "< 3", "%.2f" % abs(z))

# 3. A's proposal, written only after approve; B proposes nothing
wb = a2["writeback"]
prop = wb["proposed"]
want(wb["proposal_from"] == "net " + nc2["solution"], "A: the proposal is the network's",
     "net " + nc2["solution"], wb["proposal_from"])
for k in range(3):
    want(abs(prop[k] + nc2["zero_values_m_rad_rad"][k]) <= 1e-12 * max(1, abs(prop[k])) or prop[k] == 0,
         "A: proposed %s = minus the network's" % name[k], "-b or 0", "%.6g" % prop[k])
want(any(prop[k] != 0 for k in range(3)), "A: something proposed", "!= 0", prop[:3])
want(js("A/corr-before.json")["corrections"] == [], "A: nothing written before approve", "[]",
     len(js("A/corr-before.json")["corrections"]))
corr = js("A/corr.json")["corrections"]
want(len(corr) == 1 and corr[0]["result"] == "verified" and corr[0]["new"] == prop,
     "A: one write, verified, of the proposal", "1 verified", [c["result"] for c in corr])
want(zero_sets >= 1, "A: ZERO_SET received by its unit", ">= 1", zero_sets)
b2 = js("B/status2.json")
want(not b2["writeback"]["proposal"] and js("B/corr-before.json")["corrections"] == [],
     "B (the reference): no proposal, nothing written", "none", b2["writeback"]["proposal"])

# 4. no pass lost, each record equal to the daemon's points
log = open(d + "/netd.log").read()
for r in "AB":
    passes = js(r + "/passes.json")["passes"]
    kept = sorted(os.path.basename(f)[5:11] for f in glob.glob(d + "/%s/state/points/pass-*.txt" % r))
    want(kept == ["000001", "000002"], "%s: passes kept (points files)" % r, "2", kept)
    stored = sorted(os.path.basename(f).split("@")[2][:6] for f in glob.glob(d + "/store/%s@pass@*.json" % r))
    want(stored == kept, "%s: every kept pass at the solver" % r, kept, stored)
    for pid in kept:
        n = log.count("selfcal/v1/%s/pass/%s: new" % (r, pid))
        want(n == 1, "%s: pass %s new at the solver exactly once" % (r, pid), 1, n)
        m = json.load(open(d + "/store/%s@pass@%s.json" % (r, pid)))
        lines = open(d + "/%s/state/points/pass-%s.txt" % (r, pid)).read().splitlines()
        pts = [ln for ln in lines if ln.startswith("p ")]
        col = {k: i for i, k in enumerate(m["point_fields"])}
        got = [[row[col["tai_s"]], row[col["tai_f"]], row[col["range_m"]]] for row in m["points"]]
        exp = [[float(x) for x in ln.split()[1].split(",")] + [float(ln.split()[2].split(",")[0])]
               for ln in pts]
        want(got == exp, "%s: pass %s record = its points (%d) bit for bit" % (r, pid, len(pts)),
             "equal", "equal" if got == exp else "differ")
print("sh_selfcald_net_pair: A0 sigma %.5f mrad after one shared pass; broker down %.0f s, "
      "no pass lost; A's proposal from solution %s written and verified" % (
          nc1["sigma_m_rad_rad"][1] * 1e3, down_s, nc2["solution"]))
PY
echo "sh_selfcald_net_pair: $(python3 -c "print('%.1f' % ($(date +%s.%N) - $t_begin))") s"
