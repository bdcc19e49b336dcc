#!/bin/bash
# sh_selfcald_fault_nounit - selfcald starts although its unit is not up
# (issue 16: `backend = io` used to exit "cannot read the unit's
# corrections").  The daemon is started first, its unit's port a symlink
# that does not exist yet; then the emulator is started with --link on
# that path and plays the three passes of sh_selfcald_live.sh (until the
# daemon opens the pty the emulator's frames pile up in it and some are
# sent twice: the repeats are dropped, not fed to a pass).  Checks:
#  - before the unit: the daemon runs and answers; status
#    writeback.corrections_known false, the reads tried more than once
#    (backoff), nothing written, the log says so;
#  - after: the corrections read (known, the log line), the three passes
#    estimated, none excluded, and a correction written and verified.
# Started here, waited for, stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_fault_nounit
# shellcheck source=tests/shim/fault-lib.bash
. "$(dirname "$0")/shim/fault-lib.bash"

make_passes 900
mkdir -p "$D/state"
CAMPAIGN=yes write_conf "$D/d.conf" "$D/state" frames "$D/pty"
start_daemon "$D/d.conf"
wait_for "not s['writeback']['corrections_known'] and s['writeback']['corrections_reads_tried'] >= 3" \
  20 "the corrections tried three times"
$CTL --json status > "$D/before.json"
grep -q "corrections cannot be read yet" "$D/log" || fail "no log line about the unit not up"

start_emu --serial --speed 300 --gap 1500 --link "$D/pty" "$D/p1.csv" "$D/p2.csv" "$D/p3.csv"
wait_for "s['writeback']['corrections_known']" 60 "the corrections read"
wait_estimated 3 90
wait_for "$SETTLED" 30 "the daemon settled"
save_answers
stop_pid "$PID" selfcald; PID=
stop_pid "$EPID" emulator; EPID=

python3 -B - "$D" <<'PY' || fail "checks on the daemon's answers"
import json, sys
d = sys.argv[1]
b = json.load(open(d + "/before.json"))
st = json.load(open(d + "/status.json"))
passes = json.load(open(d + "/passes.json"))["passes"]
corr = json.load(open(d + "/corr.json"))["corrections"]
def want(ok, what, w, g):
    print("%-56s want %-10s got %s" % (what, w, g))
    assert ok, what
want(not b["writeback"]["corrections_known"], "before the unit: corrections known", False,
     b["writeback"]["corrections_known"])
want(b["writeback"]["writes"] == 0, "before the unit: writes", 0, b["writeback"]["writes"])
want(st["writeback"]["corrections_known"], "after: corrections known", True,
     st["writeback"]["corrections_known"])
est = [p for p in passes if p["estimated"]]
want(len(est) == 3, "passes estimated", 3, len(est))
want(not any(p["fused_excluded"] for p in passes), "passes excluded", "none",
     [p["id"] for p in passes if p["fused_excluded"]])
want(len(corr) >= 1 and all(c["result"] == "verified" for c in corr),
     "corrections written, all verified", ">= 1", [c["result"] for c in corr])
PY
grep -q "corrections read" "$D/log" || fail "no log line: corrections read"
echo PASS
