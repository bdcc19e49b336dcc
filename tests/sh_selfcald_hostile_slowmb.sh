#!/bin/bash
# sh_selfcald_hostile_slowmb - a slow Modbus server must not freeze the
# daemon's loop (issue 14, "High" 2).  tests/slow_modbus.py answers every
# request one byte every 0.4 s (inside libmodbus's 0.5 s byte timeout): a
# reply of the default map's 26 registers takes 24 s.  Before the fix the
# loop waited for all of it (selfcalctl status: 38.6 s).  Now the whole
# reply must come within unit.NAME.reply_ms (auto: 5 x poll_ms in
# 500..1000 ms; 500 here), else the link is slow: counted, the connection
# closed and reopened after a backoff that doubles while the server stays
# slow.  Checks, over at least 20 probes (one every 0.2 s) while the server
# saw 4 connections: every `selfcalctl --json status` answered, each within
# 2 s (the measured times printed); the slow link reported (units.slow,
# "SLOW" in units.text, link down in some answers) and counted
# (faults.modbus_slow >= 3, one warning per slow reply); the server was
# reconnected, each wait at least as long as the one before (backoff).
# First the server leaves 3 requests unanswered: reply timeouts, counted
# as modbus faults, the link kept (a timeout made the first version of the
# fix take the reply it never got: a crash).
# Started here, waited for, stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_hostile_slowmb

python3 -B "$SELFCAL_TESTS_DIR/slow_modbus.py" --silent 3 --drip-ms 400 --stats-file "$D/srv.stats" \
  >"$D/srv.out" 2>"$D/srv.err" &
EPID=$!
for t in $(seq 1 $(( 100 * DL ))); do
  grep -q '^READY ' "$D/srv.out" && break
  kill -0 $EPID 2>/dev/null || fail "server died: $(cat "$D/srv.err")"
  sleep 0.05
done
read -r _ kind addr _ < <(grep '^READY ' "$D/srv.out")
[ "$kind" = modbus-tcp ] && [ -n "$addr" ] || fail "server READY line: $(cat "$D/srv.out")"

mkdir -p "$D/state"
cat > "$D/d.conf" <<CONF
[daemon]
state_dir = $D/state
control_socket = $D/ctl.sock
capture = yes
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
[corrections]
backend = file
file = $D/corr.txt
[io]
site = sh_selfcald_hostile_slowmb
year = 2026
unit.radar.id = 1
unit.radar.protocol = modbus-tcp
unit.radar.port = $addr
unit.radar.poll_ms = 100
CONF

"$B/daemon/selfcald" --stderr --config "$D/d.conf" 2>"$D/log" &
PID=$!
wait_for 'True' 10 "the control socket"

# the probes: one python3, timing each selfcalctl call; until 20 probes
# and 4 connections of the server, or the deadline
python3 -B - "$CTL" "$D/srv.stats" $(( 60 * DL )) "$PID" > "$D/probes" <<'PY' || { cat "$D/probes"; fail "probes"; }
import json, os, subprocess, sys, time
ctl, stats, deadline, pid = sys.argv[1].split(), sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
def srv():
    try:
        return dict(l.strip().split("=", 1) for l in open(stats) if "=" in l)
    except OSError:
        return {}
t_end, probes = time.monotonic() + deadline, []
while time.monotonic() < t_end:
    os.kill(pid, 0)
    t0 = time.monotonic()
    r = subprocess.run(ctl + ["--json", "status"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    dt = time.monotonic() - t0
    st = json.loads(r.stdout) if r.returncode == 0 else None
    probes.append((dt, r.returncode, st))
    if len(probes) >= 20 and int(srv().get("connections", 0)) >= 4:
        break
    time.sleep(0.2)
ok = [p for p in probes if p[1] == 0 and p[2]]
dts = sorted(p[0] for p in probes)
print("probes %d, answered %d; answer time min %.3f median %.3f max %.3f s" % (
    len(probes), len(ok), dts[0], dts[len(dts) // 2], dts[-1]))
print("slow in %d, link down in %d, SLOW in the text in %d answers" % (
    sum(p[2]["units"]["slow"] for p in ok), sum(not p[2]["units"]["link_up"] for p in ok),
    sum("SLOW" in p[2]["units"]["text"] for p in ok)))
print("last status units:", json.dumps(ok[-1][2]["units"]) if ok else None)
print("last faults:", json.dumps(ok[-1][2]["faults"]) if ok else None)
json.dump([[p[0], p[1]] for p in probes], open(stats + ".probes.json", "w"))
sys.exit(0)
PY
cat "$D/probes"
save_answers
stop_pid $PID selfcald; PID=
kill -TERM $EPID; wait $EPID; EPID=
# the running count each 'link slow' line carries, in log order
sed -n 's/.*link slow: closed, reopening in [0-9]* ms (\([0-9]*\) slow .*/\1/p' "$D/log" > "$D/slowlines"

python3 -B - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
probes = json.load(open(d + "/srv.stats.probes.json"))
st = json.load(open(d + "/status.json"))
srv = dict(l.strip().split("=", 1) for l in open(d + "/srv.stats") if "=" in l)
nums = [int(x) for x in open(d + "/slowlines").read().split()]
def want(ok, what, w, g):
    print("%s: want %s, got %s" % (what, w, g))
    assert ok, what
want(len(probes) >= 20, "probes", ">= 20", len(probes))
want(all(p[1] == 0 for p in probes), "every status answered (exit 0)", "all",
     sum(p[1] == 0 for p in probes))
worst = max(p[0] for p in probes)
want(worst < 2.0, "the slowest answer (s)", "< 2", "%.3f" % worst)
slow = st["faults"]["modbus_slow"]
want(slow >= 3, "faults.modbus_slow", ">= 3", slow)
# one line per slow reply, numbered 1, 2, ... with no gap or repeat; the
# status was read before the daemon stopped, so lines after it (slow
# replies while it was stopping) may follow, numbered above its count
want(nums == list(range(1, len(nums) + 1)), "'link slow' lines numbered 1..n",
     "1..%d" % len(nums), nums)
want(len(nums) >= slow and slow in nums, "a 'link slow' line for each slow reply counted",
     "lines 1..%d present" % slow, nums)
want(int(srv["connections"]) >= 4, "server connections (reconnected)", ">= 4", srv["connections"])
want(int(srv["replies_done"]) == 0, "replies the server completed", 0, srv["replies_done"])
want(int(srv["unanswered"]) == 3 and st["faults"]["modbus"] >= 3, "requests left unanswered, "
     "modbus faults (timeouts)", "3, >= 3", "%s, %d" % (srv["unanswered"], st["faults"]["modbus"]))
t = [float(x) for x in srv["conn_t"].split(",")]
# (from the second connection on: the first also held the timeouts)
gaps = [b - a for a, b in zip(t[1:], t[2:])]
print("waits between connections after the first (s):", ["%.2f" % g for g in gaps])
want(len(gaps) >= 2, "waits to compare", ">= 2", len(gaps))
want(all(b >= a - 0.3 for a, b in zip(gaps, gaps[1:])), "each wait >= the one before (backoff)",
     "non-decreasing (0.3 s slack)", gaps)
PY
echo PASS
