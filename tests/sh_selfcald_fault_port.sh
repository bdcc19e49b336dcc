#!/bin/bash
# sh_selfcald_fault_port - a serial port that disappears and comes back.
# The emulator (tools/selfcal-emu, 300 times real time) plays the three
# passes of sh_selfcald_live.sh on a pty reached through a symbolic link
# (--link, as a udev name would be); the daemon's port is the link.  Twice
# the unit goes away: its pty is closed and the link removed (the daemon's
# read gets EIO / POLLHUP), and a new pty appears at the same link later:
#   1. in the gap after pass 1, for 3 s of wall time (the daemon retries
#      250 ms, 500 ms, 1 s, 2 s after the loss: reopened ~3.75 s after it);
#   2. 300 s (emulated; 1 s of wall time) into pass 3, for 0.5 s of wall
#      time: 150 s of that pass never sent, the pass split in two.
# Both processes are started here, waited for (READY line, control
# socket) and stopped by pid.  Checks: the daemon is alive and answers
# throughout; the port fault counter equals the number of outages (2) and
# the log says "reopening with backoff" and "open again" for each; the
# emulator's two new ptys were opened (samples keep coming after each);
# passes 1 and 2 estimated whole, pass 3's pieces recorded (each estimated
# or refused as too short, never lost); every correction verified, none
# failed, no alarm; the fused raw bias within 3 sigma of the truth; one
# capture file, still growing after the outages.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_port
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"

make_passes 900
EMU_GAP=1500
read -r _ p1e <<<"$(play_times "$D/p1.csv" | sed -n 1p)"
read -r p3s _ <<<"$(play_times "$D/p1.csv" "$D/p2.csv" "$D/p3.csv" | sed -n 3p)"
down1=$(python3 -c "print($p1e + 90)")   # 0.3 s of wall time into the gap
down2=$(python3 -c "print($p3s + 300)")  # 1 s of wall time into pass 3
start_emu --serial --speed 300 --gap $EMU_GAP --link "$D/radar.tty" \
  --down-at "$down1" --down-for 3 --down-at "$down2" --down-for 0.5 \
  "$D/p1.csv" "$D/p2.csv" "$D/p3.csv"
[ "$EKIND" = serial ] && [ -L "$D/radar.tty" ] || fail "emulator: no pty behind $D/radar.tty"

mkdir -p "$D/state"
write_conf "$D/d.conf" "$D/state" frames "$D/radar.tty"
start_daemon "$D/d.conf"

# outage 1: the fault is counted while the link is gone, then the port
# comes back and pass 2 is read
wait_for 's["faults"]["port"] >= 1' 20 "the first outage counted"
n_at_loss=$(status_get 's["units"]["samples"]')
# the capture's size at each loss: it must grow after each outage
cap_size() { cat "$D"/state/captures/*.cap 2>/dev/null | wc -c; }
cap1=$(cap_size)
wait_for "'radar' in s['units']['text'] and s['units']['link_up'] and s['units']['samples'] > $n_at_loss" 20 \
  "the port reopened and read after outage 1"
wait_for 's["faults"]["port"] >= 2' 30 "the second outage counted"
cap2=$(cap_size)
wait_estimated 3 40
# the last piece of pass 3 ends when the unit goes quiet (1 s): wait for
# every pass to be recorded (ended = estimated + unusable), the write-back
# due made, the link up (SETTLED)
wait_for "s['pass']['ended'] >= 4 and $SETTLED" 20 "pass 3's pieces recorded"
save_answers
kill -0 "$PID" || fail "selfcald died"
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=

n_lost=$(grep -c "reopening with backoff" "$D/log")
n_back=$(grep -c "open again" "$D/log")
[ "$n_lost" -eq 2 ] || fail "want 2 'reopening with backoff' log lines, got $n_lost"
[ "$n_back" -eq 2 ] || fail "want 2 'open again' log lines, got $n_back"
n_ready=$(grep -c '^READY ' "$D/emu.out")
[ "$n_ready" -eq 3 ] || fail "want 3 ptys from the emulator (3 READY lines), got $n_ready"
ls "$D"/state/captures/*.cap > "$D/caps" 2>/dev/null
[ "$(wc -l < "$D/caps")" -eq 1 ] || fail "want one capture file, got: $(cat "$D/caps")"
cap3=$(cap_size)
echo "capture bytes at the first loss $cap1, at the second $cap2, at the end $cap3"
[ "$cap2" -gt "$cap1" ] && [ "$cap3" -gt "$cap2" ] \
  || fail "want the capture growing after each outage, got $cap1, $cap2, $cap3 bytes"
cat "$D/emu.stats" | grep -E '^(downs|down_lost|angles|zero_sets)='

python3 - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
st = json.load(open(d + "/status.json"))
corr = json.load(open(d + "/corr.json"))["corrections"]
allp = json.load(open(d + "/passes.json"))["passes"]
emu = dict(l.strip().split("=", 1) for l in open(d + "/emu.stats") if "=" in l)
truth = [12.0, 0.5e-3, -0.3e-3]
bad = []
def want(ok, what, w, g):
    if not ok:
        bad.append("%s: want %s, got %s" % (what, w, g))
for p in allp:
    print("pass %d: %s, %d samples, %.0f s, ended by %s, estimated %s" % (p["id"], p["quality"], p["samples"], p["duration_s"], p["ended_by"], p["estimated"]))
want(st["faults"]["port"] == 2, "port faults (one per outage)", 2, st["faults"]["port"])
want(int(emu["downs"]) == 2, "emulator outages", 2, emu["downs"])
want(int(emu["down_lost"]) > 0, "samples lost in outage 2", "> 0", emu["down_lost"])
want(st["units"]["link_up"], "link up at the end", True, st["units"])
# the three simulated passes are a day apart (04:00 UTC on 2026-03-01..03):
# the day of a recorded pass, counted from the first
t0 = min(p["t_start_tai_s"] for p in allp)
def day(p):
    return int(round((p["t_start_tai_s"] - t0) / 86400.0))
est = [p for p in allp if p["estimated"]]
days = sorted(set(day(p) for p in est))
want(len(days) == 3, "days with an estimated pass (passes 1, 2 and a piece of 3)", 3, days)
want(len(est) >= 3, "estimated passes", ">= 3", len(est))
long_ = [p for p in allp if p["duration_s"] > 700]
want(len(long_) >= 2, "passes 1 and 2 whole (> 700 s each)", ">= 2", [p["duration_s"] for p in allp])
# pass 3 split: its pieces are recorded, none longer than the pass less the 150 s lost
p3 = [p for p in allp if day(p) == 2]
want(len(p3) >= 2 and all(p["duration_s"] < 753 - 149 for p in p3), "pass 3 in >= 2 pieces, each < 604 s",
     ">= 2 pieces", [(p["duration_s"], p["quality"]) for p in p3])
for c in corr:
    want(c["result"] == "verified", "correction %d result" % c["id"], "verified", c["result"])
want(st["writeback"]["failed"] == 0 and not st["writeback"]["alarm"], "no failed write, no alarm", "0, False",
     (st["writeback"]["failed"], st["writeback"]["alarm"]))
want(len(corr) >= 1, "corrections written", ">= 1", len(corr))
f = st["fused"]
for k in range(3):
    z = (f["raw_bias_m_rad_rad_s"][k] - truth[k]) / f["sigma"][k]
    print("fused %d: %.6g +- %.3g, truth %.6g: %.2f sigma" % (k, f["raw_bias_m_rad_rad_s"][k], f["sigma"][k], truth[k], z))
    want(abs(z) < 3, "fused component %d within 3 sigma" % k, "< 3", "%.2f" % z)
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo PASS
