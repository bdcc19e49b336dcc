#!/bin/bash
# sh_selfcald_fault_met_modbus - the meteorological sensor over Modbus TCP
# ([met] source = modbus-tcp, the default three registers, poll_s 0.5,
# max_age_s 2) from tests/met_sensor.py --modbus-tcp, the units live on
# the emulator's pty.  Checks, in order:
#  1. good registers (950.4 hPa, -3.21 C, 45.5 %): state "fresh", the
#     values decoded exactly to the registers' resolution (1e-9);
#  2. out-of-range registers (humidity 200 %): counted in met.bad, a met
#     fault, the newest good reading kept (not replaced);
#  3. requests left unanswered: the poll times out (reply_ms 1 s), the
#     port is counted failed and reopened with backoff, the state goes
#     "stale" after max_age_s, a met fault;
#  4. answers again: "fresh", the readings count grows.
# Started here, waited for, stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_met_modbus
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"
SRC=${SELFCAL_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
MPID=
trap '[ -n "$MPID" ] && kill -KILL "$MPID" 2>/dev/null; test_cleanup' EXIT

make_passes 300
start_emu --serial --speed 300 --gap 3000 "$D/p1.csv"
echo "ok 950.4 -3.21 45.5" > "$D/met.mode"
python3 -B "$SRC/tests/met_sensor.py" --modbus-tcp --mode-file "$D/met.mode" \
  --ready-file "$D/met.ready" --stats-file "$D/met.stats" 2>"$D/met.err" &
MPID=$!
for t in $(seq 1 $(( 100 * DL ))); do
  [ -s "$D/met.ready" ] && break
  kill -0 "$MPID" 2>/dev/null || fail "met sensor died: $(cat "$D/met.err")"
  sleep 0.05
done
read -r _ MPORT _ < "$D/met.ready" || fail "no READY from the met sensor"
mkdir -p "$D/state"
write_conf "$D/d.conf" "$D/state" frames "$EWHERE"
printf '[met]\nsource = modbus-tcp\nport = 127.0.0.1:%s\npoll_s = 0.5\nmax_age_s = 2\n' "$MPORT" >> "$D/d.conf"
start_daemon "$D/d.conf"
wait_for "s['met']['state'] == 'fresh' and s['met']['port_up']" 20 "the sensor read"
$CTL --json status > "$D/status1.json"

faults0=$(status_get "s['faults']['met']")
echo garbage > "$D/met.mode"
wait_for "s['met']['bad'] >= 2 and s['faults']['met'] > $faults0" 20 "bad registers counted"
$CTL --json status > "$D/status2.json"

faults1=$(status_get "s['faults']['met']")
echo stop > "$D/met.mode"
wait_for "s['met']['state'] == 'stale' and s['met']['port_failures'] >= 1 and s['faults']['met'] > $faults1" \
  30 "unanswered polls: port failed, stale"
readings=$(status_get "s['met']['readings']")
echo "ok 950.4 -3.21 45.5" > "$D/met.mode"
wait_for "s['met']['state'] == 'fresh' and s['met']['readings'] > $readings" 40 "answers again"
$CTL --json status > "$D/status4.json"
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=
kill -TERM "$MPID"; wait "$MPID"; MPID=
grep "met:" "$D/log"

python3 -B - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
s1, s2, s4 = (json.load(open(d + "/status%d.json" % i))["met"] for i in (1, 2, 4))
def want(ok, what, w, g):
    print("%-50s want %-26s got %s" % (what, w, g))
    assert ok, what
want(abs(s1["pressure_hpa"] - 950.4) < 1e-9 and abs(s1["temperature_c"] + 3.21) < 1e-9
     and abs(s1["rh_percent"] - 45.5) < 1e-9, "decoded registers", "950.4 -3.21 45.5",
     (s1["pressure_hpa"], s1["temperature_c"], s1["rh_percent"]))
want(s1["source"] == "modbus-tcp" and s1["bad"] == 0, "source, nothing bad", "modbus-tcp, 0",
     (s1["source"], s1["bad"]))
want(s2["rh_percent"] == 45.5 and "humidity" in s2["last_error"], "bad registers not used",
     "45.5 kept, humidity refused", (s2["rh_percent"], s2["last_error"]))
want(s4["state"] == "fresh" and s4["port_failures"] >= 1, "back", "fresh, >= 1 port failure",
     (s4["state"], s4["port_failures"]))
PY
grep -q "met: sensor port .* lost" "$D/log" || fail "no log line for the unanswered polls"
echo PASS
