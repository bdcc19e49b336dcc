#!/bin/bash
# sh_selfcald_fault_modbus - the Modbus server down for 30 s.  The emulator
# is a Modbus TCP server on 127.0.0.1 (a free port) playing two 400 s
# passes at 100 times real time, 35 s of wall time apart, its play clock
# started by the daemon's first poll of the input block (--start-on-poll:
# the daemon's loop runs, however slow its start); 100 s of play time
# (1 s of wall time) after pass 1 ends the server goes away for 30 s (the
# connection and the listening socket closed: connections refused), then
# listens on the same port again (SO_REUSEADDR).  --max-lag-ms 1: while
# the daemon is connected the play clock runs at most 1 ms of wall time
# (one 10 Hz sample) past its last poll, so it reads every sample however
# seldom a busy machine lets it poll: under a CPU hog it polled a few
# hundred times a second, read under half the samples with gaps up to
# 10 s, and a pass so thinned failed preprocessing ("0 of 0 points") or was
# split at a 100 ms stall.  What is played is what the daemon could read:
# the test checks the daemon, not the scheduler (holds / held_ms in the
# stats say how much the clock waited).  The daemon polls every 1 ms; its reconnect
# backoff (250 ms doubling) tries 0.25, 0.75, 1.75, 3.75, 7.75, 15.75 and
# 31.75 s after the loss, so it is back ~1.75 s after the server, 2 s
# before pass 2.  max_gap_s = 10: 100 ms of wall time between two polls
# tolerated (5 s, 50 ms, split a pass once under load on 2 shared cores:
# the loop also writes state and syncs the capture).  Both processes are started here, waited for and stopped
# by pid.  Checks: the daemon alive and answering selfcalctl all through
# the outage, the link reported DOWN during it; one port fault (the loss)
# and its log line, one "open again"; Modbus polled again afterwards (pass
# 2 read and estimated whole); pass 1 estimated before; every correction
# verified, none failed, no alarm; the fused estimate within 3 sigma.
# The outage is observed by events, not by the wall clock: its start and
# end are the emulator's (its live stats: down_now, down_wall_ms); through
# it selfcalctl is asked every 0.5 s and must answer each time, and most
# of the answers (>= 15 of 20) say the link is down; the daemon's own
# count of time down (units.down_s) covers most of the emulator's outage
# (>= 15 of 20 parts).
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_modbus
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"

make_passes 400
rm -f "$D/p3.csv"
EMU_GAP=3500
read -r _ p1e <<<"$(play_times "$D/p1.csv" | sed -n 1p)"
down=$(python3 -c "print($p1e + 100)")  # 1 s of wall time after pass 1
start_emu --modbus-tcp 127.0.0.1:0 --start-on-poll --max-lag-ms 1 --speed 100 --gap $EMU_GAP \
  --down-at "$down" --down-for 30 "$D/p1.csv" "$D/p2.csv"
[ "$EKIND" = modbus-tcp ] || fail "emulator READY line: $(cat "$D/emu.out")"
mkdir -p "$D/state"
# idle_poll_ms 2 ms at 100 times real time is the default 200 ms of real time
MAX_GAP_S=10 write_conf "$D/d.conf" "$D/state" modbus-tcp "$EWHERE" "unit.radar.poll_ms = 1" \
  "unit.radar.idle_poll_ms = 2"
start_daemon "$D/d.conf"

wait_estimated 1 30
# the outage: its start is the emulator's (its live stats), the daemon's
# count of the loss follows
wait_emu 'e["downs"] >= 1' 30 "the server gone (the emulator's outage)"
wait_for 's["faults"]["port"] >= 1' 20 "the server's loss counted"
# the daemon answers all through the outage (until the emulator is back),
# and says the link is down; asked every 0.5 s (a pace, not a wait: the
# end of the loop is the emulator's)
probes=0
downs=0
while [ "$(emu_get down_now)" = 1 ]; do
  v=$($CTL --json status 2>/dev/null | grep -o '"link_up": *[a-z]*' | head -1) \
    || fail "selfcalctl status failed during the outage (after $probes answers)"
  [ -n "$v" ] || fail "selfcalctl status did not answer during the outage (after $probes answers)"
  probes=$((probes + 1))
  case $v in *false) downs=$((downs + 1)) ;; esac
  sleep 0.5
done
echo "during the outage: $probes answers from selfcalctl, $downs with the link down"
[ $probes -ge 20 ] || fail "want selfcalctl asked through the outage (>= 20 answers in its 30 s), got $probes"
[ $((downs * 20)) -ge $((probes * 15)) ] \
  || fail "want the link reported down through most of the outage (>= 15 of 20 answers), got $downs of $probes"
wait_for 's["units"]["link_up"]' 25 "the link back after the server"
wait_estimated 2 30
wait_for "$SETTLED" 20 "every pass recorded"
save_answers
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=
grep -E '^(downs|down_lost|down_wall_ms|served|replies|holds|held_ms)=' "$D/emu.stats"
n_lost=$(grep -c "reopening with backoff" "$D/log")
n_back=$(grep -c "open again" "$D/log")
[ "$n_lost" -eq 1 ] && [ "$n_back" -eq 1 ] || fail "want 1 loss and 1 reopen in the log, got $n_lost and $n_back"
[ "$(grep -c '^READY ' "$D/emu.out")" -eq 2 ] || fail "want the server to come back once (2 READY lines)"

python3 - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
st = json.load(open(d + "/status.json"))
corr = json.load(open(d + "/corr.json"))["corrections"]
allp = json.load(open(d + "/passes.json"))["passes"]
truth = [12.0, 0.5e-3, -0.3e-3]
bad = []
def want(ok, what, w, g):
    if not ok:
        bad.append("%s: want %s, got %s" % (what, w, g))
for p in allp:
    print("pass %d: %s, %d samples, %.0f s, ended by %s, estimated %s" % (p["id"], p["quality"], p["samples"], p["duration_s"], p["ended_by"], p["estimated"]))
want(st["faults"]["port"] == 1, "port faults (the server's loss)", 1, st["faults"]["port"])
emu = dict(l.strip().split("=", 1) for l in open(d + "/emu.stats") if "=" in l)
out_s = int(emu["downs"]) == 1 and int(emu["down_wall_ms"]) / 1e3
print("link down %.1f s by the daemon's count (units.down_s), the emulator's outage %.1f s" % (st["units"]["down_s"], out_s))
want(out_s and st["units"]["down_s"] * 20 >= out_s * 15, "the link down through most of the outage (down_s >= 15/20 of it)",
     ">= %.1f s" % (out_s * 0.75), "%.1f s" % st["units"]["down_s"])
print("modbus faults: %d" % st["faults"]["modbus"])
t0 = min(p["t_start_tai_s"] for p in allp)
day = lambda p: int(round((p["t_start_tai_s"] - t0) / 86400.0))
est = [p for p in allp if p["estimated"]]
want(sorted(day(p) for p in est) == [0, 1], "one estimated pass on each day", [0, 1], [day(p) for p in est])
p2 = [p for p in est if day(p) == 1]
for k in (0, 1):
    pk = [p for p in est if day(p) == k]
    want(pk and pk[0]["duration_s"] > 370, "pass %d whole (> 370 s of its 384 s)" % (k + 1), "> 370", [p["duration_s"] for p in pk])
for c in corr:
    want(c["result"] == "verified", "correction %d" % c["id"], "verified", c["result"])
want(st["writeback"]["failed"] == 0 and not st["writeback"]["alarm"], "no failed write, no alarm", "0 False", (st["writeback"]["failed"], st["writeback"]["alarm"]))
f = st["fused"]
want(f["valid"] and f["passes"] == 2, "fused from 2 passes", 2, f)
for k in range(3):
    z = (f["raw_bias_m_rad_rad_s"][k] - truth[k]) / f["sigma"][k]
    print("fused %d: %.6g +- %.3g, truth %.6g: %.2f sigma" % (k, f["raw_bias_m_rad_rad_s"][k], f["sigma"][k], truth[k], z))
    want(abs(z) < 3, "fused component %d within 3 sigma" % k, "< 3", "%.2f" % z)
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo PASS
