#!/bin/bash
# sh_selfcald_fault_wbhold - a write-back that falls due while the unit is
# gone waits for it, instead of failing its verification three times and
# raising the alarm.  The emulator plays three 900 s passes on a pty behind
# a link at 300 times real time; 0.2 s of wall time after pass 2's last
# sample the unit goes away for 6 s (pty closed, link removed), so pass 2
# ends (quiet, 1 s), is estimated and the write-back it justifies falls due
# while the port is down.  The timing budget: the daemon sees the loss L
# at once and retries 0.25, 0.75, 1.75, 3.75, 7.75 s after it (backoff
# doubling); the port is back 6 s after L, so it reopens at L + 7.75 s
# (the 3.75 s try 2.25 s before the port is back; with a 4 s outage it was
# 0.25 s before, and a loss seen 0.25 s late reopened at L + 4 s, leaving
# the write T < 3 s).  The write falls due 0.8 s + T after L (T: pass 2's
# estimate and the fusion; 0.75 s measured under ASan with three CPU
# hogs, 1.5-3 s seen on loaded machines), so it waits for the port if
# T < 6.9 s; pass 3 starts 5.8 s after the port is back (3600 s of gap),
# 4 s after the reopen, in which the write (80 ms) is made and verified.
# Checks: the log says the write-back waits and
# that the unit is back; exactly one correction, verified, none failed, no
# alarm, no verification fault; it was written after the port came back;
# pass 3 (after the outage) saw b + c; fused within 3 sigma.  Every process
# is started here, waited for and stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_wbhold
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"

make_passes 900
# 3600 s of emulated gap = 12 s of wall time: room for the 6 s outage,
# the reconnect backoff (0.25, 0.75, 1.75, 3.75, 7.75 s) and the write
EMU_GAP=3600
read -r _ p2e <<<"$(play_times "$D/p1.csv" "$D/p2.csv" | sed -n 2p)"
down=$(python3 -c "print($p2e + 60)")   # 0.2 s of wall time after pass 2
start_emu --serial --speed 300 --gap $EMU_GAP --link "$D/radar.tty" \
  --down-at "$down" --down-for 6 "$D/p1.csv" "$D/p2.csv" "$D/p3.csv"
[ "$EKIND" = serial ] && [ -L "$D/radar.tty" ] || fail "emulator: no pty behind $D/radar.tty"
mkdir -p "$D/state"
write_conf "$D/d.conf" "$D/state" frames "$D/radar.tty"
start_daemon "$D/d.conf"

wait_for 's["faults"]["port"] >= 1' 40 "the outage after pass 2 counted"
wait_estimated 3 60
wait_for 'not s["pass"]["active"] and s["pass"]["ended"] == s["pass"]["estimated"] + s["pass"]["unusable"]' 20 \
  "every pass recorded"
save_answers
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=

grep -q "write-back waits: the unit holding the zero values is not connected" "$D/log" \
  || fail "no 'write-back waits' log line: the write did not fall in the outage"
grep -q "write-back: the unit is back, writing" "$D/log" || fail "no 'unit is back' log line"
# the order in the log: the port lost, the wait, the port open again, the
# verified write
python3 - "$D/log" <<'PY' || fail "log order"
import sys
lines = open(sys.argv[1]).read().splitlines()
def at(s):
    for i, l in enumerate(lines):
        if s in l:
            return i
    raise SystemExit("no log line with '%s'" % s)
order = [at("reopening with backoff"), at("write-back waits"), at("open again"),
         at("write-back 1 verified")]
print("log lines (lost, waits, back, verified):", order)
assert order == sorted(order), order
PY

python3 - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
st = json.load(open(d + "/status.json"))
corr = json.load(open(d + "/corr.json"))["corrections"]
passes = [p for p in json.load(open(d + "/passes.json"))["passes"] if p["estimated"]]
truth = [12.0, 0.5e-3, -0.3e-3]
wb = st["writeback"]
print("corrections:", [(c["id"], c["result"]) for c in corr], "faults:", st["faults"])
assert len(corr) == 1 and corr[0]["result"] == "verified", corr
assert wb["failed"] == 0 and not wb["alarm"], wb
assert st["faults"]["wb_verify"] == 0 and st["faults"]["wb_alarm"] == 0, st["faults"]
assert len(passes) == 3, passes
c = corr[0]["new"]
p3 = passes[-1]
inf = p3["corrections_in_force"]
assert abs(inf[0] - c[0]) <= 1e-6 and abs(inf[2] - c[2]) <= 1.8e-14, (inf, c)
for k in (0, 2):
    seen = p3["bias_m_rad_rad"][k]
    print("pass 3 component %d: saw %.6g, want b + c = %.6g (sigma %.3g)" % (
        k, seen, truth[k] + c[k], p3["sigma_m_rad_rad"][k]))
    assert abs(seen - (truth[k] + c[k])) < 3 * p3["sigma_m_rad_rad"][k], (k, seen)
f = st["fused"]
for k in range(3):
    z = (f["raw_bias_m_rad_rad_s"][k] - truth[k]) / f["sigma"][k]
    print("fused %d: %.2f sigma" % (k, z))
    assert abs(z) < 3, (k, z)
PY
echo PASS
