#!/bin/bash
# sh_selfcald_live - selfcald against a live unit: the emulator
# (tools/selfcal-emu) on a pty pair plays three simulated passes with known
# biases (selfcal-sim; the set-up of sh_selfcald_replay.sh) as serial
# frames; the daemon reads the pty from its poll loop (captured before
# decoding), detects the passes, estimates and fuses them, and in auto
# write-back mode writes the zero values into the emulator (ZERO_SET) and
# verifies them (ZERO_REPORT).  Both processes are started by this script,
# waited for (the emulator's READY line, the daemon's control socket) and
# stopped by pid.  The emulator injects garbage, bad CRCs, drops and
# truncated frames.  Checks: three passes estimated; the faults seen;
# exactly one correction,
# verified; the emulator received one ZERO_SET (its own count; one more per
# read-back a fault spoilt); the
# pass after it sees b + c; the fused raw bias within 3 sigma of the truth;
# a non-empty capture under state_dir/captures.
set -u
# shellcheck source=tests/selfcald-lib.bash
. "$(dirname "$0")/selfcald-lib.bash"
test_setup sh_selfcald_live

# truth: range 12 m, azimuth 0.5 mrad, elevation -0.3 mrad
make_passes 900

# 300 times real time: a 900 s pass in 3 s; --gap 2400 s of emulated time
# between passes = 8 s of wall time, in which the daemon sees the unit go
# quiet (max_gap_s = 1 s), estimates the pass and writes back (the timing
# budget: start_emu_serial in tests/selfcald-lib.bash)
# injected faults (seeded): garbage before 1 % of the frames, a flipped CRC
# bit in 0.5 %, 0.5 % dropped, 0.5 % cut in half
start_emu_serial --seed 7 --garbage 0.01 --bad-crc 0.005 --drop 0.005 --truncate 0.005

write_serial_conf sh_selfcald_live

"$B/daemon/selfcald" --stderr --config "$D/d.conf" 2>"$D/log" &
PID=$!
# three passes of 3 s with 8 s gaps: estimated within 60 s
wait_estimated 3 60
save_answers
stop_pid $PID selfcald; PID=
stop_pid $EPID emulator; EPID=
cap=$(ls "$D"/state/captures/*.cap 2>/dev/null | head -1)
[ -n "$cap" ] && [ -s "$cap" ] || fail "no capture written"
echo "capture: $(stat -c %s "$cap") bytes"
grep zero_sets "$D/emu.stats"

python3 -B - "$D" "$(dirname "$0")" <<'PY' || fail "checks on the daemon's answers"
import sys
sys.path.insert(0, sys.argv[2])
from selfcald_answers import Answers, fused_three, one_verified, saw_b_plus_c
a = Answers(sys.argv[1])
st, emu = a.st, a.emu
ok = fused_three(a)
c = one_verified(a)
# the injected faults happened and the daemon saw them as bad frames
print("injected: garbage %s, bad CRC %s, truncated %s; daemon: %d bad frames" % (
    emu["garbage_bursts"], emu["bad_crc"], emu["truncated"], st["units"]["frames_bad"]))
assert int(emu["bad_crc"]) > 0 and int(emu["truncated"]) > 0 and int(emu["garbage_bursts"]) > 0, emu
# every flipped CRC and every cut frame is one bad frame; a garbage burst
# can at most add one more (bytes that happen to look like a frame start)
nb = int(emu["bad_crc"]) + int(emu["truncated"])
assert nb <= st["units"]["frames_bad"] <= nb + int(emu["garbage_bursts"]), (nb, st["units"])
# one ZERO_SET, plus one more for each read-back that a fault spoilt
assert 1 <= int(emu["zero_sets"]) <= 1 + st["faults"]["wb_verify"] + st["faults"]["port"], (emu, st["faults"])
saw_b_plus_c(a, c)
sys.exit(0 if ok else 1)
PY

# the reports: one archived per estimated pass (hard links into
# reports/archive), the last one's history plot holding the passes fused
# before it, each the pass's raw bias (b - c) and the fused estimate after it
python3 -B - "$D" <<'PY' || fail "the archived reports and the history plot"
import json, os, sys
d = sys.argv[1]
passes = json.load(open(d + "/passes.json"))["passes"]
est = [p for p in passes if p["estimated"]]
arch = sorted(os.listdir(d + "/state/reports/archive"))
print("estimated passes %d, archived reports %s" % (len(est), arch))
assert len(arch) == len(est), (arch, len(est))
last = json.load(open(d + "/state/reports/archive/" + arch[-1] + "/report.json"))
h = last["history"]
fused = [p for p in est[:-1] if not p["fused_excluded"] and p["agrees"] == 1]
print("history entries %d (passes fused before the last: %d)" % (len(h), len(fused)))
assert len(h) == len(fused) and len(h) >= 2, (len(h), len(fused))
for e, p in zip(h, fused):
    raw = p["bias_m_rad_rad"][0] - p["corrections_in_force"][0]
    assert abs(e["pass"]["bias"]["range_m"] - raw) < 1e-9, (e, p)
html = open(d + "/state/reports/archive/" + arch[-1] + "/report.html").read()
assert 'id="plot-history-' in html, "no history plot"
PY
echo PASS
