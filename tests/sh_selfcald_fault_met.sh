#!/bin/bash
# sh_selfcald_fault_met - the meteorological sensor ([met] source =
# serial, NMEA MDA on a pty from tests/met_sensor.py) absent at start,
# reading, stopping, sending garbage and returning, while the daemon runs
# on live units (the emulator on a pty, the three passes of
# sh_selfcald_live.sh at 75 times real time: 10 s a pass; 600 s, 8 s of
# wall time, between passes).
# The timing budget of check 2: the daemon tries the absent sensor's port
# at start-up and then 0.25, 0.75, 1.75, 3.75, 7.75 s later (its backoff
# doubling), and reads the sensor at the first try after the sensor (a
# python start-up after check 1) has made its pty.  Pass 1 starts with
# the emulator, before the daemon, and ends (the unit quiet for 1 s)
# about 11 s after it.  So pass 1 averages a reading if the sensor is up
# within 7.75 s of the daemon's start (and that start is within ~3 s of
# the emulator's).  Measured: up 1.3-2.1 s after it (ASan build, three CPU
# hogs, a loaded machine; pass 1 ended 11.2 s after the emulator's start).
# At 150 times (pass 1 over ~6 s after the emulator's start) the sensor
# had to be up within 3.75 s, and the 3.75 s try came 2 s before the pass
# ended; at 300 times within 1.75 s, and a loaded run missed it.
# max_age_s = 2, fallback refuse (the default).  Checks, in order:
#  1. the sensor's link absent at start-up: the daemon starts, logs the
#     port "not open ... retrying", faults.met >= 1, status met.port_up
#     false and state "no reading yet";
#  2. the sensor appears sending 1013.2 hPa, 15.1 C, 60.5 %: the port
#     opens, state "fresh"; pass 1 records source "sensor", those values
#     (the mean of readings that are all equal: exact to the sentence's
#     decimals, 1e-6), readings >= 1, not stale, fused;
#  3. the sensor stops: state "stale" after max_age_s, a met fault and
#     the log line; pass 2 records "stale: refused", stale, and the
#     [refraction] values 1013.25 / 15 / 60, kept out of the fusion
#     ("stale meteorology"), status met.stale_passes 1;
#  4. garbage (noise and sentences with a wrong checksum): counted in
#     met.bad, still stale, never used;
#  5. good sentences again: state "fresh"; pass 3 records "sensor".
# Started here, waited for, stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_met
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"
SRC=${SELFCAL_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
MPID=
trap '[ -n "$MPID" ] && kill -KILL "$MPID" 2>/dev/null; test_cleanup' EXIT

make_passes 900
start_emu --serial --speed 75 --gap 600 "$D/p1.csv" "$D/p2.csv" "$D/p3.csv"
mkdir -p "$D/state"
write_conf "$D/d.conf" "$D/state" frames "$EWHERE"
printf '[met]\nsource = serial\nport = %s\nmax_age_s = 2\n' "$D/met.tty" >> "$D/d.conf"
start_daemon "$D/d.conf"
grep -q "met: sensor port .* not open" "$D/log" || fail "no start-up line about the absent sensor"
wait_for "s['met']['state'] == 'no reading yet' and not s['met']['port_up'] and s['faults']['met'] >= 1" \
  10 "sensor absent"

echo "ok 1013.2 15.1 60.5" > "$D/met.mode"
python3 -B "$SRC/tests/met_sensor.py" --serial "$D/met.tty" --mode-file "$D/met.mode" \
  --ready-file "$D/met.ready" --stats-file "$D/met.stats" --interval 0.25 2>"$D/met.err" &
MPID=$!
wait_for "s['met']['state'] == 'fresh' and s['met']['port_up']" 20 "the sensor read"

wait_estimated 1 40
echo stop > "$D/met.mode"
wait_for "s['met']['state'] == 'stale'" 10 "stale after the sensor stopped"
faults_stale=$(status_get "s['faults']['met']")
wait_estimated 2 40
wait_for "s['met']['stale_passes'] == 1" 10 "the stale pass counted"
$CTL --json status > "$D/status2.json"
echo garbage > "$D/met.mode"
wait_for "s['met']['bad'] >= 4 and s['met']['state'] == 'stale'" 10 "garbage counted, still stale"
bad_seen=$(status_get "s['met']['bad']")
readings_before=$(status_get "s['met']['readings']")
echo "ok 1013.2 15.1 60.5" > "$D/met.mode"
wait_for "s['met']['state'] == 'fresh' and s['met']['readings'] > $readings_before" 10 "readings again"
wait_estimated 3 40
wait_for "$SETTLED" 30 "settled"
save_answers
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=
kill -TERM "$MPID"; wait "$MPID"; MPID=
grep "met:" "$D/log"

python3 -B - "$D" "$faults_stale" "$bad_seen" "$readings_before" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d, faults_stale, bad_seen, readings_before = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
passes = json.load(open(d + "/passes.json"))["passes"]
s2 = json.load(open(d + "/status2.json"))
s = json.load(open(d + "/status.json"))
def want(ok, what, w, g):
    print("%-58s want %-24s got %s" % (what, w, g))
    assert ok, what
want(len(passes) == 3, "passes recorded", 3, len(passes))
m = [p["met_used"] for p in passes]
want(m[0]["source"] == "sensor" and not m[0]["stale"], "pass 1: source", "sensor", m[0]["source"])
want(abs(m[0]["pressure_hpa"] - 1013.2) < 1e-6 and abs(m[0]["temperature_c"] - 15.1) < 1e-6
     and abs(m[0]["rh_percent"] - 60.5) < 1e-6, "pass 1: the sensor's values",
     "1013.2 15.1 60.5", (m[0]["pressure_hpa"], m[0]["temperature_c"], m[0]["rh_percent"]))
want(m[0]["readings"] >= 1, "pass 1: readings averaged", ">= 1", m[0]["readings"])
want(not passes[0]["fused_excluded"], "pass 1 fused", True, not passes[0]["fused_excluded"])
want(m[1]["source"] == "stale: refused" and m[1]["stale"], "pass 2: source", "stale: refused",
     m[1]["source"])
want((m[1]["pressure_hpa"], m[1]["temperature_c"], m[1]["rh_percent"]) == (1013.25, 15, 60),
     "pass 2: the [refraction] values", "1013.25 15 60",
     (m[1]["pressure_hpa"], m[1]["temperature_c"], m[1]["rh_percent"]))
want(m[1]["reading_age_s"] is not None and m[1]["reading_age_s"] > 2, "pass 2: reading age (s)",
     "> max_age_s 2", m[1]["reading_age_s"])
want(passes[1]["fused_excluded"] and passes[1].get("excluded_because", "").startswith("stale meteorology"),
     "pass 2 kept out of the fusion", "stale meteorology", passes[1].get("excluded_because"))
want(passes[1]["estimated"], "pass 2 estimated all the same", True, passes[1]["estimated"])
want(s2["met"]["stale_passes"] == 1 and s2["met"]["last_pass"] == "stale: refused",
     "status after pass 2", "1 stale pass", s2["met"])
want(faults_stale >= 2, "met faults once stale (absent port, quiet sensor)", ">= 2", faults_stale)
want(bad_seen >= 4, "garbage lines counted", ">= 4", bad_seen)
want(m[2]["source"] == "sensor" and not m[2]["stale"], "pass 3: source", "sensor", m[2]["source"])
# check 4, never used: no reading taken from the garbage (the sensor sent
# nothing else from status2, the sensor stopped, until readings_before);
# its bad-checksum sentences say 1000 hPa, 10 C, 50 %: pass 3's mean is
# the good sentences' values
want(readings_before == s2["met"]["readings"], "readings through the garbage",
     "%d (unchanged)" % s2["met"]["readings"], readings_before)
want(abs(m[2]["pressure_hpa"] - 1013.2) < 1e-6 and abs(m[2]["temperature_c"] - 15.1) < 1e-6
     and abs(m[2]["rh_percent"] - 60.5) < 1e-6, "pass 3: the good sentences' values only",
     "1013.2 15.1 60.5", (m[2]["pressure_hpa"], m[2]["temperature_c"], m[2]["rh_percent"]))
want(s["met"]["state"] == "fresh" and s["met"]["stale_passes"] == 1, "final status",
     "fresh, 1 stale pass", (s["met"]["state"], s["met"]["stale_passes"]))
want(s["faults"]["met"] > faults_stale, "a met fault for the garbage", "> %d" % faults_stale,
     s["faults"]["met"])
PY
grep -q "met: no good reading for" "$D/log" || fail "no log line for the quiet sensor"
grep -q "met: bad reading from the sensor" "$D/log" || fail "no log line for the garbage"
grep -q "met: readings again" "$D/log" || fail "no log line for the sensor's return"
echo PASS
