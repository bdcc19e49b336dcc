#!/bin/bash
# sh_selfcald_hostile_future - one future-dated frame pair must not deafen
# the daemon (issue 14, "High" 1).  The emulator (tools/selfcal-emu) plays
# the three passes of sh_selfcald_live on a pty, 300 times real time, and
# in the middle of pass 1 slips in one ANGLES + RANGE pair with valid CRCs
# tagged 30 days ahead (--future-at, --future-days).  Before the fix the
# merge took that pair as the newest sample and dropped every later one as
# out of order: one pass of three estimated, no fault counted.  Checks:
# the two frames refused and counted (faults.time_tag = 2 in selfcalctl
# --json status, a warning in the log), nothing else refused or out of
# order; every pass estimated with all its samples; the fused bias within
# 3 sigma of the truth, one correction verified, the last pass saw b + c.
# Both processes are started here, waited for and stopped by pid.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_hostile_future

make_passes 900
# pass 1 plays from 0 to ~755 s of emulated time: the pair at 400 s
start_emu_serial --future-at 400 --future-days 30

write_serial_conf sh_selfcald_hostile_future

run_daemon_to_settled
save_rows
grep -q 'samples refused for their time tag' "$D/log" || fail "no log line for the refused tags"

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
want(int(emu["future_frames"]) == 2, "future-dated frames sent", 2, emu["future_frames"])
want(f["time_tag"] == 2, "faults.time_tag (the two frames refused)", 2, f["time_tag"])
want(f["time_order"] == 0 and f["frame"] == 0, "time_order and frame faults", "0 0",
     "%d %d" % (f["time_order"], f["frame"]))
print("time_jump faults (the emulator's 300x gaps between passes): %d" % f["time_jump"])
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
