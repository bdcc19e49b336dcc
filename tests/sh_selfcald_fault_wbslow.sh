#!/bin/bash
# sh_selfcald_fault_wbslow - a write-back whose read-back is slow (serial
# unit, the emulator's --zero-report-delay-ms 6000: the zeros applied at
# once, the ZERO_REPORT sent 6 s later; [writeback] readback_timeout_s =
# 15), the three passes of sh_selfcald_live.sh at 150x with 900 s (6 s
# wall) between them, so that pass 3 starts while the write after pass 2
# is still being verified.  The write-back is a state machine: the loop
# does not wait for the report.  The timing, measured: the daemon sees a
# pass end about 1 s after the emulator's last sample (the unit goes
# silent); the write goes out T after that (pass 2's estimate and the
# fusion: 0.3 s idle, 1.5 s seen on a loaded CI machine); pass 3 starts
# 6 s after pass 2's last sample and lasts 5 s.  So the write goes out
# before pass 3 if T < 5 s, and its report (1 + T + 6 s after pass 2's
# last sample) comes inside pass 3 if T < 5 s.  At 300x with a 4 s delay
# the margin was T < 1.5 s, and a loaded run failed.
# Checks:
#  1. the write verified, once (one ZERO_SET at the emulator);
#  2. while it was in flight the daemon answered selfcalctl (status taken
#     with the write pending at the emulator: zero_sets 1 and the daemon's
#     writeback.verified still 0);
#  3. pass 3, started during the write, records as corrections in force
#     the values read back (the correction written: the correction
#     actually in force), is estimated, and is kept out of the fusion
#     ("the unit's corrections in force were not known"): its samples may
#     hold both corrections;
#  4. no sample lost: pass 3 has as many samples as pass 3 of the file
#     above the mask.
# Started here, waited for, stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_wbslow
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"

make_passes 900
start_emu --serial --speed 150 --gap 900 --zero-report-delay-ms 6000 \
  "$D/p1.csv" "$D/p2.csv" "$D/p3.csv"
mkdir -p "$D/state"
write_conf "$D/d.conf" "$D/state" frames "$EWHERE"
sed -i 's/^\[writeback\]$/[writeback]\nreadback_timeout_s = 15/' "$D/d.conf"
start_daemon "$D/d.conf"
wait_emu "int(e.get('zero_sets', 0)) >= 1" 60 "the write sent"
$CTL --json status > "$D/status-inflight.json" || fail "no status while the write is in flight"
wait_for "s['writeback']['verified'] >= 1" 30 "the write verified"
wait_estimated 3 60
wait_for "$SETTLED" 30 "settled"
save_answers
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=
grep "write-back\|pass 3" "$D/log"

python3 -B - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
passes = json.load(open(d + "/passes.json"))["passes"]
corr = json.load(open(d + "/corr.json"))["corrections"]
s1 = json.load(open(d + "/status-inflight.json"))
def want(ok, what, w, g):
    print("%-58s want %-24s got %s" % (what, w, g))
    assert ok, what
want(s1["writeback"]["verified"] == 0, "status answered while the write was in flight",
     "verified 0", s1["writeback"]["verified"])
res = [c["result"] for c in corr]
want(res == ["verified"], "corrections", "['verified']", res)
c_new = corr[0]["new"] if "new" in corr[0] else corr[0]["c_new"]
want(len(passes) == 3, "passes recorded", 3, len(passes))
p3 = passes[2]
cin = p3["corrections_in_force"][:3]
# the unit holds the zeros to its frame's resolution: 1e-6 m, 1e-12 deg
# (docs/wire-protocols.md): the read-back within half of it of the written
tol = (0.5e-6 + 1e-12, 0.5e-12 * 3.14159265358979 / 180 + 1e-18, 0.5e-12 * 3.14159265358979 / 180 + 1e-18)
want(all(abs(a - b) <= t for a, b, t in zip(cin, c_new[:3], tol)), "pass 3: corrections in force",
     "the written %s" % c_new[:3], cin)
want(p3["fused_excluded"] and "not known" in p3.get("excluded_because", ""),
     "pass 3 kept out of the fusion", "corrections not known", p3.get("excluded_because"))
want(p3["estimated"], "pass 3 estimated", True, p3["estimated"])
rows = [l.split(",") for l in open(d + "/p3.csv") if l[0].isdigit()]
above = sum(1 for r in rows if float(r[3]) >= 5.0)
want(p3["samples"] == above, "pass 3: no sample lost", "%d (the file above 5 deg)" % above,
     p3["samples"])
PY
echo PASS
