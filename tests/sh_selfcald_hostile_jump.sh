#!/bin/bash
# sh_selfcald_hostile_jump - a real jump of the unit's clock is accepted
# after a short confirmation and loses no pass (issue 14, "High" 1).  The
# emulator plays the three passes of sh_selfcald_live on a pty, 300 times
# real time, and from the gap before pass 3 on shifts every tag 2 days
# back (--tag-shift-at, --tag-shift): pass 3 then lies a day before pass
# 2.  Before the fix the merge dropped all of it as out of order (two
# passes of three).  Checks: the jump back confirmed and counted
# (faults.time_jump, a warning "jumped by -..."), no tag refused,
# nothing out of order; every pass estimated with all its samples, pass 3
# starting 2 days less than the CSV's interval after pass 2; fused within
# 3 sigma, one correction verified, the last pass saw b + c.  Started here,
# waited for, stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_hostile_jump

make_passes 900
# pass 2 ends near 2 x 755 + 2400 s of emulated time (start_emu_serial's
# gap), pass 3 starts 2400 s later: the shift in the gap
start_emu_serial --tag-shift-at 4400 --tag-shift -172800

write_serial_conf sh_selfcald_hostile_jump

run_daemon_to_settled
save_rows
grep -q 'time tags jumped by -' "$D/log" || fail "no log line for the jump back"

python3 -B - "$D" "$(dirname "$0")" <<'PY' || fail "checks on the daemon's answers"
import sys
sys.path.insert(0, sys.argv[2])
from selfcald_answers import Answers, fused_three, one_verified, saw_b_plus_c
a = Answers(sys.argv[1])
st, emu, f = a.st, a.emu, a.st["faults"]
rows = [int(x) for x in open(sys.argv[1] + "/rows")]
rows[0] -= rows[3]  # pass 1 less the samples read during start-up
def want(ok, what, w, g):
    print("%s: want %s, got %s" % (what, w, g))
    assert ok, what
want(int(emu["shifted"]) == rows[2], "samples shifted (pass 3)", rows[2], emu["shifted"])
want(f["time_tag"] == 0, "faults.time_tag", 0, f["time_tag"])
# the emulator's 300x gap before pass 2 is a jump forward (one per stream),
# the shift one back (one per stream)
want(f["time_jump"] == 4, "faults.time_jump", 4, f["time_jump"])
want(f["time_order"] == 0 and f["frame"] == 0, "time_order and frame faults", "0 0",
     "%d %d" % (f["time_order"], f["frame"]))
gap = a.passes[2]["t_start_tai_s"] - a.passes[1]["t_start_tai_s"]
want(-90000 < gap < -80000, "pass 3 start - pass 2 start (s)", "about -1 day", "%.1f" % gap)
for k, p in enumerate(a.passes):
    # every sample of the pass (2 % for the pass detector's ends)
    want(p["samples"] >= 0.98 * rows[k], "pass %d samples" % (k + 1), ">= 0.98 x %d" % rows[k],
         p["samples"])
ok = fused_three(a)
c = one_verified(a)
saw_b_plus_c(a, c)
sys.exit(0 if ok else 1)
PY
echo PASS
